"""One body factory for every world: a block's collision (and visual) shape, mass, friction.

The stability check and the robot world build blocks here, so both simulate the same
bodies: the paper's density and frictions (DESIGN §4), the calibrated contact surface
(``sim.contact``), anchored friction, and sleeping only below ``PhysicsParams.sleep_speed``
(far below any topple that is still going on).
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

from idfra.blocks import Shape, volume_m3
from idfra.bullet import BulletClient, pybullet
from idfra.config import PhysicsParams
from idfra.sim.contact import configure_surface


def _geometry(
    shape: Shape, extents_m: tuple[float, float, float]
) -> tuple[int, dict[str, Any], dict[str, Any]]:
    """PyBullet's geometry kind, and its collision and visual shape arguments."""
    ex, ey, ez = extents_m
    if shape is Shape.CYLINDER:
        return (
            pybullet.GEOM_CYLINDER,
            {"radius": ex / 2.0, "height": ez},
            {
                "radius": ex / 2.0,
                "length": ez,
            },
        )
    box = {"halfExtents": [ex / 2.0, ey / 2.0, ez / 2.0]}
    return pybullet.GEOM_BOX, box, box


def block_collision_shape(
    client: BulletClient, shape: Shape, extents_m: tuple[float, float, float]
) -> int:
    """A new collision shape for a block of this shape and size (x, y, z extents, m)."""
    kind, collision, _ = _geometry(shape, extents_m)
    shape_id: int = client.createCollisionShape(kind, **collision)
    return shape_id


def create_block_body(
    client: BulletClient,
    shape: Shape,
    extents_m: tuple[float, float, float],
    position: Sequence[float],
    orientation: Sequence[float],
    params: PhysicsParams,
    rgba: Sequence[float] | None = None,
    *,
    collision_shape: int | None = None,
    shape_configured: bool = False,
) -> int:
    """A block body at a pose (m, xyzw quaternion); with a visual shape when ``rgba`` is given.

    Args:
        extents_m: the block's own x, y, z extents (a cylinder's x is its diameter).
        collision_shape: a shape of ``block_collision_shape`` for this shape and size;
            None makes one.
        shape_configured: a body of ``params`` already set that shape's collision margin.
    """
    kind, _, visual = _geometry(shape, extents_m)
    collision_id = (
        block_collision_shape(client, shape, extents_m)
        if collision_shape is None
        else collision_shape
    )
    visual_id = -1
    if rgba is not None:
        visual_id = client.createVisualShape(kind, rgbaColor=list(rgba), **visual)
    mass = params.density_kg_m3 * volume_m3(shape, extents_m)
    body: int = client.createMultiBody(
        mass, collision_id, visual_id, list(position), list(orientation)
    )
    client.changeDynamics(
        body,
        -1,
        lateralFriction=params.lateral_friction,
        spinningFriction=params.spinning_friction,
        # anchored friction: without it a block pressed between two others (a post under a
        # slab) creeps about its vertical axis, ~0.02 rad/s, a solver artefact; Coulomb
        # limits (sliding, toppling) are unchanged
        frictionAnchor=1,
        # blocks at rest sleep (and cost nothing) until something touches them; the
        # threshold is low enough that a slow topple is never frozen
        activationState=pybullet.ACTIVATION_STATE_ENABLE_SLEEPING,
        sleepThreshold=params.sleep_speed,
    )
    configure_surface(client, body, params, shape_margin=not shape_configured)
    return body
