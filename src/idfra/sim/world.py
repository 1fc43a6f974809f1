"""The table world: its own PyBullet client, a table whose top is z = 0, and the blocks.

DESIGN §3/§4: robot base at the origin, table 0.6 × 0.6 m centred at (0, −0.5); blocks are
green, 1000 kg/m³, lateral friction 0.5, spinning friction 0.2; dt 1/480 s, g = −9.81.
Spawn poses come from ``sample_spawn_layout`` (seeded, capped, with a deterministic fallback).
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass

import numpy as np
from shapely import affinity
from shapely.geometry import MultiPoint, Point, Polygon, box

from idfra.blocks import Shape, volume_m3
from idfra.bullet import BulletClient, pybullet
from idfra.config import (
    BUILD_AREA_HALF_MM,
    PHYSICS,
    SIM_BLOCK_RGBA,
    SPAWN,
    TABLE_CENTER_M,
    TABLE_HALF_EXTENT_M,
    TABLE_RGBA,
    TABLE_THICKNESS_M,
    PhysicsParams,
    SpawnParams,
)
from idfra.errors import SimulationError
from idfra.inventory import yaw_matrix
from idfra.sim.bodies import create_block_body
from idfra.sim.contact import configure_solver, configure_surface
from idfra.sim.settle import settle

BUILD_AREA_HALF_M = BUILD_AREA_HALF_MM / 1000.0


def quat_to_matrix(quat: Sequence[float]) -> np.ndarray:
    return np.asarray(pybullet.getMatrixFromQuaternion(quat)).reshape(3, 3)


def matrix_to_quat(rotation: np.ndarray) -> tuple[float, float, float, float]:
    """xyzw quaternion of a rotation matrix (Shepperd's method, no scipy in the hot path)."""
    m = np.asarray(rotation, dtype=float)
    trace = m[0, 0] + m[1, 1] + m[2, 2]
    if trace > 0:
        s = math.sqrt(trace + 1.0) * 2
        q = (
            (m[2, 1] - m[1, 2]) / s,
            (m[0, 2] - m[2, 0]) / s,
            (m[1, 0] - m[0, 1]) / s,
            0.25 * s,
        )
    elif m[0, 0] > m[1, 1] and m[0, 0] > m[2, 2]:
        s = math.sqrt(1.0 + m[0, 0] - m[1, 1] - m[2, 2]) * 2
        q = (0.25 * s, (m[0, 1] + m[1, 0]) / s, (m[0, 2] + m[2, 0]) / s, (m[2, 1] - m[1, 2]) / s)
    elif m[1, 1] > m[2, 2]:
        s = math.sqrt(1.0 + m[1, 1] - m[0, 0] - m[2, 2]) * 2
        q = ((m[0, 1] + m[1, 0]) / s, 0.25 * s, (m[1, 2] + m[2, 1]) / s, (m[0, 2] - m[2, 0]) / s)
    else:
        s = math.sqrt(1.0 + m[2, 2] - m[0, 0] - m[1, 1]) * 2
        q = ((m[0, 2] + m[2, 0]) / s, (m[1, 2] + m[2, 1]) / s, 0.25 * s, (m[1, 0] - m[0, 1]) / s)
    norm = math.sqrt(sum(v * v for v in q))
    return (q[0] / norm, q[1] / norm, q[2] / norm, q[3] / norm)


def pose_matrix(position: Sequence[float] | np.ndarray, rotation: np.ndarray) -> np.ndarray:
    out = np.eye(4)
    out[:3, :3] = rotation
    out[:3, 3] = position
    return out


@dataclass(frozen=True)
class BlockSpec:
    """A block to put in the world: its shape and own extents (m)."""

    shape: Shape
    extents_m: tuple[float, float, float]

    @property
    def volume_m3(self) -> float:
        return volume_m3(self.shape, self.extents_m)

    def upright_footprint(self, x: float, y: float, yaw: float) -> Polygon:
        if self.shape is Shape.CYLINDER:
            return Point(x, y).buffer(self.extents_m[0] / 2.0, quad_segs=8)
        ex, ey, _ = self.extents_m
        rect = box(x - ex / 2, y - ey / 2, x + ex / 2, y + ey / 2)
        return affinity.rotate(rect, yaw, origin=(x, y), use_radians=True)

    @property
    def inner_radius_m(self) -> float:
        """The radius of a disc about the centre that lies inside every upright footprint of
        the block, whatever its yaw (a cylinder's footprint is a 32-gon inside its circle)."""
        if self.shape is Shape.CYLINDER:
            return self.extents_m[0] / 2.0 * math.cos(math.pi / 32)
        return min(self.extents_m[0], self.extents_m[1]) / 2.0


def build_area() -> Polygon:
    cx, cy = TABLE_CENTER_M
    h = BUILD_AREA_HALF_M
    return box(cx - h, cy - h, cx + h, cy + h)


def _spawn_ok(
    shape: Polygon,
    centre: tuple[float, float],
    placed: list[tuple[Polygon, tuple[float, float]]],
    params: SpawnParams,
    spacing: float,
    table: Polygon,
    area: Polygon,
) -> bool:
    if not table.contains(shape) or shape.intersects(area):
        return False
    if math.hypot(*centre) > params.max_reach_m:
        return False
    for other, other_centre in placed:
        if shape.distance(other) < params.footprint_gap_m:
            return False
        if math.dist(centre, other_centre) < spacing:
            return False
    return True


_SURE_M = 1e-9  # a spot is skipped only when it fails by more than rounding


def fallback_spots(params: SpawnParams) -> list[tuple[float, float]]:
    """The fallback layout's scan: offsets from the table centre on a 10 mm grid, ring by ring
    outwards, then by angle."""
    reach = TABLE_HALF_EXTENT_M - params.table_margin_m
    grid = np.arange(-reach, reach + 1e-9, 0.01)
    spots = [(float(x), float(y)) for x in grid for y in grid]
    spots.sort(key=lambda p: (round(max(abs(p[0]), abs(p[1])), 3), math.atan2(p[1], p[0])))
    return spots


def _fallback_layout(
    specs: Sequence[BlockSpec], params: SpawnParams
) -> list[tuple[float, float, float]]:
    """Deterministic layout: largest blocks first, each at the first free spot of a fixed scan
    (grid spots ordered ring by ring outwards from the build area, then by angle)."""
    cx, cy = TABLE_CENTER_M
    table = _table_polygon(params)
    area = build_area()
    spots = fallback_spots(params)
    order = sorted(range(len(specs)), key=lambda i: -specs[i].volume_m3)
    out: list[tuple[float, float, float] | None] = [None] * len(specs)
    placed: list[tuple[Polygon, tuple[float, float]]] = []
    discs: list[tuple[float, float, float]] = []  # the placed blocks' centres, inner radii
    for i in order:
        spec = specs[i]
        inner = spec.inner_radius_m
        for dx, dy in spots:
            x, y = cx + dx, cy + dy
            # spots the full test below would refuse, known without a footprint: the centre
            # in the build area, or an inner disc closer than the gap to a placed one's
            if abs(dx) < BUILD_AREA_HALF_M and abs(dy) < BUILD_AREA_HALF_M:
                continue
            reach = inner + params.footprint_gap_m - _SURE_M
            if any(math.hypot(x - ox, y - oy) < reach + r for ox, oy, r in discs):
                continue
            # long side along the ring's tangent
            yaw = 0.0 if abs(dy) >= abs(dx) else math.pi / 2
            shape = spec.upright_footprint(x, y, yaw)
            if _spawn_ok(shape, (x, y), placed, params, 0.0, table, area):
                out[i] = (x, y, yaw)
                placed.append((shape, (x, y)))
                discs.append((x, y, inner))
                break
        else:
            raise SimulationError(f"cannot lay out {len(specs)} blocks on the table")
    return [p for p in out if p is not None]


def _table_polygon(params: SpawnParams) -> Polygon:
    cx, cy = TABLE_CENTER_M
    h = TABLE_HALF_EXTENT_M - params.table_margin_m
    return box(cx - h, cy - h, cx + h, cy + h)


def sample_spawn_layout(
    specs: Sequence[BlockSpec], rng: np.random.Generator, params: SpawnParams = SPAWN
) -> tuple[list[tuple[float, float, float]], bool]:
    """Upright resting poses ``(x, y, yaw)`` for the blocks, and whether sampling succeeded.

    Rejection sampling as the paper (centres in the table centre ± ``sample_half_m``, not in
    the build area), but with real footprints: no footprint enters the build area or leaves
    the table, any two are ``footprint_gap_m`` apart, centres ``min_centre_spacing_m`` apart
    while that is possible. Larger blocks go first. Attempts are capped; then the whole set is
    laid out deterministically (``False`` is returned).
    """
    if not specs:
        return [], True
    cx, cy = TABLE_CENTER_M
    table = _table_polygon(params)
    area = build_area()
    order = sorted(range(len(specs)), key=lambda i: -specs[i].volume_m3)
    out: list[tuple[float, float, float] | None] = [None] * len(specs)
    placed: list[tuple[Polygon, tuple[float, float]]] = []
    h = params.sample_half_m
    for i in order:
        spec = specs[i]
        for attempt in range(params.max_attempts):
            spacing = params.min_centre_spacing_m if attempt < params.max_attempts // 2 else 0.0
            x = cx + rng.uniform(-h, h)
            y = cy + rng.uniform(-h, h)
            yaw = rng.uniform(-math.pi, math.pi) if spec.shape is Shape.CUBOID else 0.0
            shape = spec.upright_footprint(x, y, yaw)
            if _spawn_ok(shape, (x, y), placed, params, spacing, table, area):
                out[i] = (x, y, yaw)
                placed.append((shape, (x, y)))
                break
        else:
            return _fallback_layout(specs, params), False
    return [p for p in out if p is not None], True


@dataclass
class BlockBody:
    """A block in the world."""

    body: int
    spec: BlockSpec

    @property
    def half_extents(self) -> np.ndarray:
        return np.asarray(self.spec.extents_m) / 2.0


StepHook = Callable[[int], None]


class World:
    """A PyBullet world of its own: table, blocks, a step counter and hooks per step."""

    def __init__(self, params: PhysicsParams = PHYSICS) -> None:
        self.params = params
        self.client = BulletClient()
        self.cid = self.client.id
        configure_solver(self.client, params)
        self.steps = 0
        self.step_hooks: list[tuple[int, StepHook]] = []
        self.blocks: dict[int, BlockBody] = {}
        self.table = self._make_table()

    def close(self) -> None:
        self.client.disconnect()

    def __enter__(self) -> World:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

    @property
    def sim_seconds(self) -> float:
        return self.steps * self.params.dt

    def _make_table(self) -> int:
        half = (TABLE_HALF_EXTENT_M, TABLE_HALF_EXTENT_M, TABLE_THICKNESS_M / 2)
        col = self.client.createCollisionShape(pybullet.GEOM_BOX, halfExtents=half)
        vis = self.client.createVisualShape(
            pybullet.GEOM_BOX, halfExtents=half, rgbaColor=TABLE_RGBA
        )
        centre = (TABLE_CENTER_M[0], TABLE_CENTER_M[1], -TABLE_THICKNESS_M / 2)
        body = self.client.createMultiBody(0.0, col, vis, centre)
        self.client.changeDynamics(body, -1, lateralFriction=self.params.lateral_friction)
        configure_surface(self.client, body, self.params)
        return int(body)

    def add_block(
        self,
        spec: BlockSpec,
        position: Sequence[float],
        rotation: np.ndarray,
        rgba: Sequence[float] = SIM_BLOCK_RGBA,
    ) -> int:
        body = create_block_body(
            self.client,
            spec.shape,
            spec.extents_m,
            position,
            matrix_to_quat(rotation),
            self.params,
            rgba=rgba,
        )
        self.blocks[body] = BlockBody(body, spec)
        return int(body)

    def spawn_upright(
        self, specs: Sequence[BlockSpec], rng: np.random.Generator, params: SpawnParams = SPAWN
    ) -> tuple[list[int], bool]:
        """Blocks resting upright on the table at sampled poses (z = half height)."""
        layout, sampled = sample_spawn_layout(specs, rng, params)
        bodies = [
            self.add_block(spec, (x, y, spec.extents_m[2] / 2), yaw_matrix(math.degrees(yaw)))
            for spec, (x, y, yaw) in zip(specs, layout, strict=True)
        ]
        return bodies, sampled

    # --- stepping -----------------------------------------------------------------------
    def add_step_hook(self, every: int, hook: StepHook) -> None:
        """Call ``hook(steps)`` after every ``every``-th physics step."""
        self.step_hooks.append((every, hook))

    def step(self, n: int = 1) -> None:
        step = pybullet.stepSimulation
        cid = self.cid
        for _ in range(n):
            step(physicsClientId=cid)
            self.steps += 1
            for every, hook in self.step_hooks:
                if self.steps % every == 0:
                    hook(self.steps)

    def settle(
        self, bodies: Sequence[int] | None = None, max_seconds: float | None = None
    ) -> float:
        """Step until the bodies rest (``sim.settle``'s drift rule, the same as the stability
        check's) or time runs out; the seconds it took. Bodies found at rest are put to sleep
        (``sleep``)."""
        bodies = list(self.blocks) if bodies is None else list(bodies)
        outcome = settle(self.client, bodies, self.params, self.step, max_seconds=max_seconds)
        if outcome.at_rest:
            self.sleep(bodies)
        return outcome.seconds

    def sleep(self, bodies: Sequence[int]) -> None:
        """Send resting bodies to sleep now: the solver skips them (and their contacts) until
        something touches them. Bullet would send them to sleep itself, but only after two
        seconds below its own threshold (``sleep_speed``, looser than the drift rule that
        found them at rest), and a structure just set down would cost the solver every one of
        its contacts through those two seconds, each step."""
        for body in bodies:
            self.client.changeDynamics(body, -1, activationState=pybullet.ACTIVATION_STATE_SLEEP)

    # --- geometry of bodies --------------------------------------------------------------
    def pose(self, body: int) -> np.ndarray:
        pos, quat = pybullet.getBasePositionAndOrientation(body, physicsClientId=self.cid)
        return pose_matrix(pos, quat_to_matrix(quat))

    def corners(self, body: int) -> np.ndarray:
        """World corners (8, 3) of the block's bounding box in its own frame."""
        pose = self.pose(body)
        half = self.blocks[body].half_extents
        signs = np.array([[sx, sy, sz] for sx in (-1, 1) for sy in (-1, 1) for sz in (-1, 1)])
        corners: np.ndarray = (signs * half) @ pose[:3, :3].T + pose[:3, 3]
        return corners

    def top_z(self, body: int) -> float:
        return float(self.corners(body)[:, 2].max())

    def footprint(self, body: int) -> Polygon:
        """The body's shadow on the table (convex hull of its box corners)."""
        return MultiPoint([tuple(c[:2]) for c in self.corners(body)]).convex_hull

    def highest_top(self, exclude: Sequence[int] = ()) -> float:
        tops = [self.top_z(b) for b in self.blocks if b not in exclude]
        return max(tops, default=0.0)
