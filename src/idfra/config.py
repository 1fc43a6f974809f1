"""One home for every number with a meaning: the paper's defaults and our tolerances.

Units: plans are millimetres and degrees; the simulator works in metres and radians.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, fields
from enum import StrEnum
from typing import ClassVar, Literal, get_args

from idfra.errors import ParameterError


class _Validated:
    """Checks every numeric field at construction: a real, finite number of the declared kind.

    Fields are positive unless named in ``NON_NEGATIVE`` (zero allowed) or ``SIGNED`` (any sign).
    """

    NON_NEGATIVE: ClassVar[frozenset[str]] = frozenset()
    SIGNED: ClassVar[frozenset[str]] = frozenset()

    def __post_init__(self) -> None:
        name = type(self).__name__
        for field in fields(self):  # type: ignore[arg-type]
            value = getattr(self, field.name)
            expects_int = field.type in ("int", int)
            if isinstance(value, bool) or not isinstance(value, int | float):
                kind = "an integer" if expects_int else "a number"
                raise ParameterError(f"{name}.{field.name}: expected {kind}, got {value!r}")
            if expects_int and not isinstance(value, int):
                raise ParameterError(f"{name}.{field.name}: expected an integer, got {value!r}")
            if not math.isfinite(value):
                raise ParameterError(f"{name}.{field.name}: expected a finite number, got {value}")
            if field.name in self.SIGNED:
                continue
            if field.name in self.NON_NEGATIVE:
                if value < 0:
                    raise ParameterError(f"{name}.{field.name}: expected >= 0, got {value}")
            elif value <= 0:
                raise ParameterError(f"{name}.{field.name}: expected > 0, got {value}")


# --- physical bounds of plans and block sets (values outside are input errors) -----
# A block extent, radius or height lies in [MIN, MAX]. Below 1 mm nothing is a block a
# suction cup can hold or a printer can make, and the statics' contact forces (areas of
# d², lever arms of d) fall below the equilibrium LP's numerical tolerances.
MIN_BLOCK_DIMENSION_MM = 1.0
MAX_BLOCK_DIMENSION_MM = 1000.0
MAX_POSITION_MM = 10000.0  # |x|, |y|, |z| of a block centre in the plan frame
MAX_BLOCKS_PER_TYPE = 10000  # number_available of one block type
# Blocks in one plan: several times any tabletop build (the bundled sets hold 6 to 20), and
# what a check answers within a minute or so (its statics and simulation grow faster than
# the block count: 300 blocks take over a minute, 2,000 several); more is refused, not run.
MAX_PLAN_BLOCKS = 200

# --- inventory ---------------------------------------------------------------
DIM_MATCH_TOL_MM = 0.5  # a requested extent matches a block type's within this

# --- geometry (plan frame, mm) -----------------------------------------------
FLOATING_GAP_MM = 2.0  # a bottom this far above the surface below is floating
CONTACT_TOL_MM = 2.0  # a top within this of a bottom counts as a support
OVERLAP_TOL_MM = 1.0  # interpenetration beyond this is an overlap error
MIN_CONTACT_AREA_MM2 = 1.0  # smaller footprint intersections are edge touches, not supports
OVERHANG_FRACTION = 0.01  # warn when more than this share of the bottom face is over nothing
COM_MARGIN_MM = 0.5  # a centre of mass this far inside the support hull's edge is still inside
DISC_SEGMENTS = 64  # polygon resolution of a cylinder's footprint
FOOTPRINT_CACHE_SIZE = 4096  # footprints kept for reuse (a few hundred bytes each)
# statics: side faces this close touch; a touching edge shorter than this is a corner
SIDE_CONTACT_TOL_MM = 0.5
MIN_SIDE_CONTACT_MM = 1.0
FRICTION_CONE_FACETS = 8  # edges of the pyramid inscribed in each Coulomb cone
STATICS_RESIDUAL_TOL = 1e-6  # a block whose normalised force + moment residual exceeds this
# --- stability margins (statics: how far from failure, and where) -------------
# Tilt margin: the table is tilted in at least this many horizontal directions (evenly spaced
# from +x; 16 keeps the worst direction within 11.25° of the true one).
TILT_DIRECTIONS = 16
# The horizontal load factor λ = tan θ is searched in [0, this]; ground friction alone bounds
# it by μ (0.25 with PHYSICS), so the bound only keeps the LP bounded.
TILT_LOAD_FACTOR_CAP = 1.0
# The directions' LPs are solved side by side (one block-diagonal LP) up to this many force
# columns in all: below it one solve saves the separate solves' overhead (3 blocks: 10 ms
# against 17 ms for 16 directions), while the simplex's cost grows faster than the LP's size,
# so wider stacks lose (12 blocks: 66 ms at once against 57 ms in stacks of 2000 columns;
# 100 blocks: 3.5 s against 1.6 s; 300 blocks past LP_TIME_LIMIT_S at once)
TILT_STACK_COLUMNS = 2000
NO_EQUILIBRIUM_TILT_DEG = -90.0  # tilt margin of a structure that no tilt can hold
# Placement margin: one block alone is displaced in these many horizontal directions, up to
# this distance, by bisection to this resolution (0.1 mm × 2^8 = 25.6 mm: 1 probe at the
# bound + 8 halvings; beyond a block's half-width more room changes no design decision).
PLACEMENT_DIRECTIONS = 8
PLACEMENT_MARGIN_CAP_MM = 25.6
PLACEMENT_MARGIN_RESOLUTION_MM = 0.1
# Margin and joint LPs leave a block unbalanced only at this cost per unit of normalised
# residual: far above what a tilt (λ <= 1) or a tension (1 per newton over the structure's
# weight) costs, so a residual remains only where no load factor or contact can hold a block.
STATICS_RESIDUAL_PENALTY = 1000.0
# The joint that opens: the equilibrium LP may pull (tension) at a contact point; a joint opens
# when its tension exceeds this share of the structure's weight (LP noise is ~1e-7 of it).
OPENING_TENSION_FRACTION = 1e-4
# The robot's placement error the Selector compares margins with (mm), unless a run says.
DEFAULT_PLACEMENT_ERROR_MM = 2.0
# No margin LP may run longer (s): the largest, 60 blocks by 16 directions, solves in well under
# a second; past this something is wrong, and the LP fails with an error instead of hanging.
LP_TIME_LIMIT_S = 30.0
# Reachable build area: the part of the table the spawn ring leaves free (DESIGN §4:
# spawns avoid the central 55 % of x in [-200, 200], y in [-200, 200] mm around the centre).
BUILD_AREA_HALF_MM = 110.0
MAX_BUILD_HEIGHT_MM = 400.0

# --- frames ------------------------------------------------------------------
TABLE_CENTER_M = (0.0, -0.5)  # plan origin in the world, on the table top (z = 0)
TABLE_HALF_EXTENT_M = 0.3
TABLE_THICKNESS_M = 0.02
TABLE_RGBA = (0.2, 0.2, 0.2, 1.0)  # the robot world's table (paper)
RENDER_TABLE_RGBA = (0.78, 0.78, 0.76, 1.0)  # plan renders: planned colours stand out on it

# --- tolerances for "it stayed where it was planned" ---------------------------
# the robot's build and Blox-Net's check (reference §2.3): a placed block within 10 mm and
# 0.1 rad of its pose
PLACE_TOL_MM = 10.0
PLACE_TOL_RAD = 0.1
# the stability check (``physics``: blocks spawned exactly at their planned poses): the
# calibrated contact model settles every plan that stands there to within 0.13 mm and
# 0.0022 rad (contacts take up the load, a tall stack compresses; benchmarks/statics_vs_sim.py,
# the offline designs of every paper target: 0.1 mm, 0.0007 rad), so a block past 1 mm or
# 0.01 rad (0.6°) has found another pose, such as a cube that turned 1-5° to wedge against a
# neighbour: it does not rest where it was planned
CHECK_TOL_MM = 1.0
CHECK_TOL_RAD = 0.01


@dataclass(frozen=True)
class PhysicsParams(_Validated):
    """Paper defaults for the PyBullet world (DESIGN §4)."""

    SIGNED: ClassVar[frozenset[str]] = frozenset({"gravity"})
    NON_NEGATIVE: ClassVar[frozenset[str]] = frozenset({"restitution"})

    dt: float = 1.0 / 480.0
    gravity: float = -9.81
    density_kg_m3: float = 1000.0
    lateral_friction: float = 0.5
    spinning_friction: float = 0.2
    settle_seconds: float = 2.0
    # settling stops early (after the min time) once every body stayed within
    # rest_drift_mm / rest_drift_rad of its pose for the last rest_drift_window_seconds
    rest_min_seconds: float = 0.25
    rest_drift_window_seconds: float = 0.25
    rest_drift_mm: float = 0.05
    rest_drift_rad: float = 0.001
    rest_check_seconds: float = 1.0 / 60.0
    sleep_speed: float = 0.001  # bodies slower than this (m/s, rad/s) may sleep
    # --- contact model, calibrated against rigid statics (benchmarks/sim_calibration.py)
    # Bullet rounds every convex shape by its collision margin (default 1 mm); a rounded
    # edge moves a resting block's outermost contact inwards and tips it before its centre
    # of mass leaves the support (a cylinder on a cube: 1.25 mm early). 0.03 mm keeps the
    # edges sharp to well within the statics' resolution; far smaller margins make the
    # cylinder's contact search noisy again (0.001 mm: 0.34 mm early)
    collision_margin_m: float = 3e-5
    # the sequential-impulse solver's passes per step: a stack of n blocks passes its load
    # down one contact per pass, and with PyBullet's 50 an off-centre 5-high tower's edge
    # contacts stay under-loaded, so it leans and tips 0.6 mm early; 200 converges
    # (the contact ERP, sub-steps and a shorter time step were tried too: within 0.05 mm of
    # this, or no better than these iterations at twice the cost, so PyBullet's are kept)
    solver_iterations: int = 200
    # the solver also ends its passes of a step once no contact's velocity error exceeds
    # this (m/s): PyBullet's default, set explicitly so that a world kept for the next
    # check (``kept_worlds``) is set back to it
    solver_residual_m_s: float = 1e-7
    # wood and PLA blocks set down gently do not bounce: perfectly inelastic impacts
    restitution: float = 0.0


@dataclass(frozen=True)
class Temperatures(_Validated):
    """Sampling temperatures per agent stage (paper §III-D)."""

    NON_NEGATIVE: ClassVar[frozenset[str]] = frozenset(
        {"judge", "replan", "order", "position", "selector", "design"}
    )

    judge: float = 0.4
    replan: float = 0.5
    order: float = 0.5
    position: float = 0.25
    selector: float = 0.0
    design: float = 0.5


PHYSICS = PhysicsParams()

# --- the fast stability check (check_plan, ``both``) ---------------------------------
# a stack proof needs every carried centre of mass this far inside its support (mm): far
# above the LP's tolerance, so a proven prefix is one the LP also finds in equilibrium
STACK_PROOF_TOL_MM = 1e-3
# a stack whose carried centre of mass lies this far outside its support (mm) tips without
# an LP: the LP's residual tolerance (STATICS_RESIDUAL_TOL of weight times size) admits a
# centre of mass at most ~1e-6 of the plan's extent (< 0.001 mm) outside; 10× beyond that
STACK_TIP_MM = 0.01
# a plan that statics proves this far from tipping as a whole (mm: every contact's resultant
# this far inside its edges, ``idfra.proven``) is simulated only briefly: the calibrated
# simulation tips stacks within 0.3 mm of the rigid boundary, so with 2 mm to spare it
# keeps them standing, and a short run measures the drift it reports (the whole plan is
# spawned at once, so its prefixes do not matter there). The mirror: a stack prefix whose
# carried centre of mass lies this far outside its support tips in the simulation too, so
# it is not simulated
PROVEN_MARGIN_MM = 2.0
PROVEN_SETTLE_SECONDS = 0.05  # the short run: long enough for contacts to take the load
# the short run's solver ends its passes of a step once no contact's velocity error exceeds
# this (m/s; ``PhysicsParams.solver_residual_m_s`` is 1e-7): it only measures the drift of a
# plan proven to stand with room to spare, whose contacts need not converge further
# (benchmarks/check_fields.py's 21 proven plans: 37 % less CPU, drift median 0.022 ->
# 0.031 mm, largest 0.57 -> 0.68 mm, all standing; 1e-5 let a 10-high tower drift past 1 mm)
PROVEN_SOLVER_RESIDUAL_M_S = 1e-6
# a fall is over (``sim.settle``, ``fallen``) once no block moved more than this (mm, rad)
# over each of the last FALL_REST_CHECKS rest checks (1/60 s each): a landed block's motion
# then dies away geometrically, so it ends where the long drift window would end it (on 41
# falling plans, benchmarks/check_fields.py's corpus and blocks tipped off posts and
# towers: within 0.00001 mm and 1e-6 rad; 1e-3 mm and 3e-6 rad would stop a little sooner
# but 0.0003 mm and 6e-6 rad off, at the report's rounding of 0.001 mm and 1e-5 rad)
FALL_REST_DRIFT_MM = 3e-4
FALL_REST_DRIFT_RAD = 1e-6
FALL_REST_CHECKS = 2


@dataclass(frozen=True)
class FallFinish(_Validated):
    """How ``check`` (``settle_falls``) finishes a fall once a block has left tolerance: the
    verdict is known, and only where the blocks come to rest still matters, to millimetres.
    ``PhysicsParams``' 1/480 s and 200 solver passes resolve the tipping boundary to 0.3 mm,
    which no longer matters then; PyBullet's default 50 passes at 1/240 s land the blocks on
    the same faces (the collision margin, frictions and restitution stay the calibrated
    ones, per body) in about half the steps, each cheaper. 1/120 s does not: a stair block
    then lands on another face (18 mm and 90° away). A landed block creeps on under either
    solver, its speed falling by a constant factor per rest check, so the fall is over once
    no block moved more than ``rest_drift_mm`` or turned more than ``rest_drift_rad`` over
    each of the last ``FALL_REST_CHECKS`` rest checks: the creep left adds up to a few times
    that. On benchmarks/check_fields.py's 31 falling plans the rest positions end within
    0.26-1.1 mm of the calibrated solver's where a block tips off and lands (2.5 mm for a
    deck), a spread like the calibrated solver's own between 190 and 200 passes; a collapsing
    tower or a rolling cylinder ends tens of mm away under either change, its pile chaotic."""

    dt: float = 1.0 / 240.0
    solver_iterations: int = 50
    rest_drift_mm: float = 0.1
    rest_drift_rad: float = 1e-3


FALL_FINISH = FallFinish()
POOLED_CLIENTS = 4  # idle PyBullet clients kept per thread for the next stability world
KEPT_SHAPES = 64  # collision shapes (block sizes) an idle stability world keeps; past it, reset
TEMPERATURES = Temperatures()
JUDGE_MAX_KEYFRAMES = 8  # placement keyframes shown to the Judge (the final views come on top)
DEFAULT_ITERATIONS = 10
DEFAULT_MODEL = "gpt-4o"


class AgentKind(StrEnum):
    """The agents of a run: a model behind an OpenAI-compatible server, or the rule-based ones."""

    llm = "llm"
    offline = "offline"


# where the model server's settings come from when the command line does not give them
OPENAI_API_KEY_ENV = "OPENAI_API_KEY"
OPENAI_BASE_URL_ENV = "OPENAI_BASE_URL"
MODEL_ENV = "IDFRA_MODEL"
REQUEST_TIMEOUT_ENV = "IDFRA_REQUEST_TIMEOUT"

# --- llm ---------------------------------------------------------------------
LLM_TIMEOUT_S = 120.0  # the longest silence of the model server (connect, or between bytes)
LLM_REQUEST_TIMEOUT_S = 180.0  # one HTTP request in all: connect, send and read the answer
LLM_MAX_RETRIES = 5  # retries of one request after 429, 5xx, a timeout or a connection error
LLM_RETRY_BUDGET_S = 600.0  # one request with all its retries and waits gives up after this
LLM_BACKOFF_BASE_S = 1.0  # the first backoff; doubles per retry, times a jitter in [0.5, 1]
LLM_BACKOFF_MAX_S = 30.0
LLM_RETRY_AFTER_MAX_S = 60.0  # a server's Retry-After is honoured up to this wait
LLM_ANSWER_ATTEMPTS = 3  # one answer plus two re-asks carrying the validation error
# an experiment task's asks that do not depend on each other (the Selector's knockout round) go
# to the server this many at once; the experiment's request slots bound them further
LLM_ASKS_AT_ONCE = 8
# how finely the model server looks at an image (the Chat Completions `detail` of an image part)
ImageDetail = Literal["auto", "low", "high"]
IMAGE_DETAILS: tuple[ImageDetail, ...] = get_args(ImageDetail)
LLM_IMAGE_DETAIL: ImageDetail = "auto"
LLM_LOCAL_API_KEY = "not-needed"  # sent to servers that need no key (vLLM, Ollama, LM Studio)
LLM_PRICE_TABLE_ENV = "IDFRA_PRICE_TABLE"  # path to a JSON file overriding LLM_PRICES
# USD per 1M tokens (input, output), list prices of the Chat Completions API.
LLM_PRICES: dict[str, tuple[float, float]] = {
    "gpt-4o": (2.50, 10.00),
    "gpt-4o-2024-05-13": (5.00, 15.00),
    "gpt-4o-mini": (0.15, 0.60),
    "gpt-4.1": (2.00, 8.00),
    "gpt-4.1-mini": (0.40, 1.60),
    "gpt-4.1-nano": (0.10, 0.40),
    "gpt-4-turbo": (10.00, 30.00),
    "o1": (15.00, 60.00),
    "o3": (2.00, 8.00),
    "o3-mini": (1.10, 4.40),
    "o4-mini": (1.10, 4.40),
    "gpt-5": (1.25, 10.00),
    "gpt-5-mini": (0.25, 2.00),
    "gpt-5-nano": (0.05, 0.40),
}

# --- robot / sim ---------------------------------------------------------------
# UR5e standard DH parameters (Universal Robots; DESIGN §4), metres and radians.
UR5E_DH_D = (0.1625, 0.0, 0.0, 0.1333, 0.0997, 0.0996)
UR5E_DH_A = (0.0, -0.425, -0.3922, 0.0, 0.0, 0.0)
UR5E_DH_ALPHA = (1.5707963267948966, 0.0, 0.0, 1.5707963267948966, -1.5707963267948966, 0.0)
UR5E_JOINT_LIMITS_RAD = (6.283185307179586,) * 2 + (3.141592653589793,) + (6.283185307179586,) * 3
UR5E_JOINT_EFFORT_NM = (150.0, 150.0, 150.0, 28.0, 28.0, 28.0)
UR5E_JOINT_SPEED_RAD_S = (3.14, 3.14, 3.14, 3.14, 3.14, 3.14)
# Joint accelerations: the arm itself limits torques, not accelerations; these are the
# values Universal Robots' MoveIt configuration (ur_moveit_config, joint_limits.yaml) uses
# to time-parameterise UR5e motions.
UR5E_JOINT_ACCEL_RAD_S2 = (5.0, 5.0, 5.0, 5.0, 5.0, 5.0)
TCP_SPEED_LIMIT_M_S = 0.5


@dataclass(frozen=True)
class MotionLimits:
    """What a real UR5e may do: joint speeds and accelerations, and the tool's speed."""

    joint_speed_rad_s: tuple[float, ...] = UR5E_JOINT_SPEED_RAD_S
    joint_accel_rad_s2: tuple[float, ...] = UR5E_JOINT_ACCEL_RAD_S2
    tcp_speed_m_s: float = TCP_SPEED_LIMIT_M_S
    min_segment_s: float = 1e-4  # a repeated waypoint still takes a moment

    def __post_init__(self) -> None:
        for name in ("joint_speed_rad_s", "joint_accel_rad_s2"):
            values = getattr(self, name)
            if len(values) != 6 or not all(
                isinstance(v, int | float) and math.isfinite(v) and v > 0 for v in values
            ):
                raise ParameterError(
                    f"MotionLimits.{name}: expected 6 positive numbers, got {values!r}"
                )
        for name in ("tcp_speed_m_s", "min_segment_s"):
            value = getattr(self, name)
            if not isinstance(value, int | float) or not math.isfinite(value) or value <= 0:
                raise ParameterError(f"MotionLimits.{name}: expected > 0, got {value!r}")


MOTION_LIMITS = MotionLimits()


# --- URScript export: the tool's limits -------------------------------------------
# The UR5e's joints turn at most 180 °/s each (UR5e technical specifications, "joint
# ranges and speeds"; UR5E_JOINT_SPEED_RAD_S above). Its tool speed is bounded by the
# simulation's TCP_SPEED_LIMIT_M_S (half the datasheet's "typical TCP speed" of 1 m/s), and
# its tool acceleration here by twice URScript's movel default (1.2 m/s², URScript manual).
UR5E_TCP_ACCEL_LIMIT_M_S2 = 2.4


@dataclass(frozen=True)
class ExportParams(_Validated):
    """A URScript program for a real UR5e: how its moves are given and the cup switched.

    Transits are blended ``movej`` through joint waypoints; straight descents and ascents
    ``movel``; each descent that ends in a touch (a pick, a placement) a guarded ``movel``
    that stops on tool contact and goes at most ``guard_overshoot_m`` past the expected
    contact.
    """

    NON_NEGATIVE: ClassVar[frozenset[str]] = frozenset(
        {"suction_output", "settle_after_switch_s", "blend_radius_m"}
    )

    joint_accel_rad_s2: float = 1.4  # movej's a (URScript's default), within the limits
    joint_speed_rad_s: float = 1.05  # movej's v (URScript's default), within the limits
    linear_accel_m_s2: float = 1.2  # movel's a (URScript's default)
    linear_speed_m_s: float = 0.25  # movel's v (URScript's default)
    contact_speed_m_s: float = 0.05  # a guarded descent's v: slow, so a touch stops it at once
    blend_radius_m: float = 0.01  # movej's r between transit waypoints (0 at a transit's end)
    guard_overshoot_m: float = 0.015  # a guarded descent's limit below the expected contact
    suction_output: int = 0  # the tool digital output that switches the vacuum
    max_step_rad: float = 0.15  # a transit is given as movej points this close
    settle_after_switch_s: float = 0.3  # sleep after switching the vacuum


EXPORT = ExportParams()
SUCTION_TOOL_LENGTH_M = 0.12  # tool0 (flange) to suction_tip (the cup's face), along tool z
SUCTION_CUP_RADIUS_M = 0.008
IK_POSITION_TOL_M = 0.001  # an IK answer must put the tip this close...
IK_ORIENTATION_TOL_RAD = 0.017453292519943295  # ...and this well turned (1°)


@dataclass(frozen=True)
class MotionParams(_Validated):
    """How the arm moves: Cartesian speeds, control gains and step budgets."""

    transit_speed_m_s: float = 0.6
    approach_speed_m_s: float = 0.12  # last centimetres before touching or releasing
    # a move that ends when it meets something (the cup onto a block, a held block onto its
    # support): the rigid cup on the calibrated contacts meets a block at 0.12 m/s with a
    # one-step impulse of up to 960 N, 175 N over the protective stop's window (measured:
    # the first pick of 10 jungle builds at 4 mm of noise), above its 150 N; at 0.06 m/s
    # the peak is under 3 N, as a real cup's bellows would give
    touch_speed_m_s: float = 0.06
    turn_speed_rad_s: float = 2.5
    min_segment_s: float = 0.08
    control_every_steps: int = 2  # IK waypoints every this many physics steps
    position_gain: float = 0.3
    velocity_gain: float = 1.0
    converge_tol_m: float = 0.0005
    converge_tol_rad: float = 0.005
    converge_budget_s: float = 1.0  # after a segment's end, this long to arrive, else timeout
    hover_m: float = 0.04  # hover this far above a grasp or a placement before approaching
    approach_overshoot_m: float = 0.015  # descend this far past the expected touch
    clearance_m: float = 0.04  # carried block's bottom above anything during transit
    min_transit_z_m: float = 0.12
    lift_check_m: float = 0.02  # grasp check: the block rose with the tip
    release_gap_m: float = 0.001  # release when the block's bottom is this close to target
    settle_after_place_s: float = 0.6
    settle_budget_s: float = 3.0
    max_pick_attempts: int = 2
    max_turn_attempts: int = 2
    # lowest cup height with the tool horizontal, so the wrist clears the table: the wrist-2
    # housing reaches 40 mm below the tool axis (its 38 mm radius, 80 mm length; a real UR5e's
    # is no smaller), plus 15 mm. A block turned in staging is therefore released with its
    # side-face centre at this height, and drops 55 mm minus half its new height (42 mm for
    # a 25 mm block, 30 mm for 50 mm); lowering it further would put the wrist on the table.
    horizontal_tool_min_z_m: float = 0.055
    retreat_m: float = 0.06
    # staging spots for turning a block: reachable with the cup horizontal, and a free
    # corridor towards the base for the wrist
    staging_min_reach_m: float = 0.5
    staging_max_reach_m: float = 0.70
    staging_corridor_m: float = 0.25
    staging_corridor_half_width_m: float = 0.05
    staging_candidates: int = 6
    staging_joint_clearance_m: float = 0.08  # elbow and wrist joints this high, cup sideways


@dataclass(frozen=True)
class StagingGrid(_Validated):
    """Where a block may be set down to be turned: grid points over the table (world x, y, m).

    Only points within the staging reach of ``MotionParams`` are used.
    """

    SIGNED: ClassVar[frozenset[str]] = frozenset({"x_min_m", "x_max_m", "y_min_m", "y_max_m"})

    x_min_m: float = -0.26
    x_max_m: float = 0.26
    y_min_m: float = -0.76
    y_max_m: float = -0.24
    step_m: float = 0.02
    # spots tried per turn (IK and clearance first: a rejection is cheap)
    max_candidates: int = 120


@dataclass(frozen=True)
class SpawnParams(_Validated):
    """Where unused-yet blocks wait (DESIGN §4): paper sampling area minus the build area."""

    sample_half_m: float = 0.2  # centres in the table centre ± this (x and y)
    table_margin_m: float = 0.02  # footprints stay this far inside the table edge
    footprint_gap_m: float = 0.03  # free space between any two footprints
    min_centre_spacing_m: float = 0.1  # the paper's spacing, relaxed when blocks are large
    max_attempts: int = 400  # per block, before the deterministic layout takes over
    max_reach_m: float = 0.72  # from the robot base, so every spawn can be picked


@dataclass(frozen=True)
class RecordingParams(_Validated):
    """How builds are recorded: GIF frame rate and keyframe sizes."""

    gif_frame_period_s: float = 0.125  # paper: one diagonal frame per 60 steps at 1/480 s (8 fps)
    gif_fps: int = 8
    keyframe_size_px: int = 240
    view_size_px: int = 320


SIM_BLOCK_RGBA = (89 / 255, 169 / 255, 79 / 255, 1.0)  # paper: every simulated block is green
MOTION = MotionParams()
STAGING_GRID = StagingGrid()
SPAWN = SpawnParams()
RECORDING = RecordingParams()
SUCTION_MAX_FORCE_N = 1000.0  # the solver's cap on the grip constraint; the cup model decides


@dataclass(frozen=True)
class SuctionParams(_Validated):
    """The cup's rating: a 16 mm cup at ~75 kPa of vacuum holds about
    75e3 Pa * pi * (8 mm)^2 = 15 N; a moment peels it off from one edge, at about the rated
    force times a quarter of the diameter. The load is the grip's force and moment, at the cup
    face, averaged over ``load_window_s`` (the cup's compliance filters the solver's jitter)."""

    rated_force_n: float = 15.0  # pull along the cup's axis
    rated_shear_n: float = 7.5  # across the face: the lip's friction, about half the pull
    rated_moment_nm: float = 0.06
    cup_radius_m: float = SUCTION_CUP_RADIUS_M
    load_window_s: float = 0.05
    check_every_steps: int = 3  # odd: the samples alternate between the control phases


SUCTION = SuctionParams()
SUCTION_TOUCH_DISTANCE_M = 0.0005  # a contact point this close (or penetrating) is a touch

# --- closed-loop placement ------------------------------------------------------------
# after each release the robot reads the placed block's pose (with the same perception noise
# as its picks); seen this far off its target it re-grips the block and places it again
PLACE_CORRECT_TOL_MM = 6.0
PLACE_CORRECT_TOL_RAD = 0.08
PLACE_CORRECT_MAX_TRIES = 3  # corrections per block
# a cup that does not seal is lifted, the block read again, and the pick tried again: with
# 4 mm of noise a 16 mm cup misses a 25 mm face's 4.5 mm of margin nearly half the time, so
# the closed-loop robot tries this many times (the open-loop one MotionParams' two)
PICK_ATTEMPTS_CLOSED_LOOP = 8
# the closed-loop robot fuses its reads of a block (``sim.belief``): a read's noise is drawn
# anew each time, so the mean of n reads is sqrt(n) times closer; a few more than a pick and
# a check take, so that a block's estimate still follows the shifts no read can single out
PERCEPTION_FUSE_MAX_READS = 8
# a read this many standard deviations (of read minus estimate) away says the block moved
# (three: a still block is taken for moved in about 1 read of 100)
PERCEPTION_GATE_SIGMAS = 3.0
# plus what a block shifts and turns as it settles after a release (measured: under 1 mm)
PERCEPTION_GATE_FLOOR_M = 0.001
PERCEPTION_GATE_FLOOR_RAD = 0.02

# --- reachability, clear paths and the protective stop (the robot as a real cell) ------
# What comes down with a held block (plan frame, mm): the suction rod (the URDF's 12 mm
# radius) above its top face, and the wrist above the flange: the wrist-2 drum (38 mm radius,
# 80 mm long) turned any way about the tool axis sweeps sqrt(38^2 + 40^2) = 55 mm.
REACH_ROD_RADIUS_MM = 12.0
REACH_WRIST_RADIUS_MM = 55.0
# a rod's or wrist's disc is first tested by its bounding box, taken this much (mm) too large
# so that no rounding of the disc's vertices lets a box test miss an overlap
DISC_BOX_SLACK_MM = 1e-6
REACH_ORDER_MAX_SOLVES = 64  # equilibrium solves the search for a reachable order may use
PATH_CLEARANCE_M = 0.005  # the arm and the held block keep this far from what stands
# a descent straight down onto a target may graze a neighbour beside its column this deep
# (blocks planned flush side by side), no deeper
PATH_DESCENT_TOL_M = 0.002
PATH_CHECK_STEP_M = 0.01  # a planned path is checked at waypoints this far apart (tip)
PATH_RAISE_STEP_M = 0.05  # a blocked transit is tried again this much higher...
PATH_MAX_RAISES = 4  # ...at most this many times
# Protective stop. Universal Robots, UR5e User Manual (e-Series), Safety Configuration,
# Robot Limits: the factory-default (Normal mode) limit on the force the robot exerts is
# 150 N; a contact force above it on the tool, the held block or any link of the arm stops
# it. (The joint motors are capped at the rated torques, UR5E_JOINT_EFFORT_NM; the simulated
# shoulder reaches its cap in ordinary motions, so a saturated joint is no sign of a
# collision here and only contact forces trip the stop.)
PROTECTIVE_STOP_FORCE_N = 150.0
PROTECTIVE_STOP_CHECK_STEPS = 2  # contact forces are read every this many physics steps
# the safety system's force is an estimate filtered over a few milliseconds: the contact
# force is averaged over this window, so the impulse of a touch is not a collision
PROTECTIVE_STOP_WINDOW_S = 0.02

# --- Blox-Net baseline -----------------------------------------------------------
BLOXNET_CANDIDATES = 10  # independent designs: the release's num_structures, its Fig. 3b
BLOXNET_CORRECTIONS = 2  # correction rounds per design
BLOXNET_MAX_CANDIDATES = 20
BLOXNET_MAX_CORRECTIONS = 5
BLOXNET_CORRECTION_TEMPERATURE = 0.0  # the release asks everything but the design at 0

# --- evaluation (paper §IV) --------------------------------------------------------
RECOGNITION_DISTRACTORS = 9  # the paper's best list length, N = 10
RECOGNITION_TRIALS = 5
RECOGNITION_TEMPERATURE = 0.0
RECOGNITION_IMAGE_DETAIL: ImageDetail = "high"  # as the authors' script asked
FEASIBILITY_BUILDS = 10  # builds per plan, the paper's Table II

# --- experiment spec ---------------------------------------------------------------
SPEC_SEED_LIMIT = 2**32  # 0 <= seed < this: the 32-bit seeds numpy and PyBullet take

# --- lessons -------------------------------------------------------------------
LESSONS_ENV = "IDFRA_LESSONS"  # the lessons database, when set
DEFAULT_LESSONS_PATH = "~/.idfra/lessons.sqlite"

# --- survey server (what strangers on the internet may send it) -------------------
SURVEY_MAX_BODY_BYTES = 4096  # a vote or an invitation is a few dozen bytes of JSON
SURVEY_BODY_TIMEOUT_S = 10.0  # a body of a few KB that takes longer is a slow-read attack
SURVEY_MAX_CONNECTIONS = 1000  # open connections at once; more get 503 (bounds coroutines)
SURVEY_PARTICIPANTS_PER_MINUTE = 30  # per client address: a room of people joins in a minute,
#   a script stuffing a target with new participants cannot
SURVEY_VOTES_PER_MINUTE = 240  # per client address: a person looks at a pair for seconds
SURVEY_RATE_TRACKED_CLIENTS = 100_000  # addresses whose budget is remembered (bounds memory)
SURVEY_IPV6_PREFIX = 64  # one IPv6 client holds a whole /64: it is limited as one address
SURVEY_MIN_ADMIN_TOKEN_CHARS = 16  # ~96 bits as URL-safe text: not guessable online
SURVEY_ADMIN_TOKEN_BYTES = 24  # a generated token: 32 characters
SURVEY_INVITE_BYTES = 9  # 72 bits (12 characters): not guessable at the participant rate
SURVEY_MAX_INVITES = 100_000  # codes written by one `idfra survey invite`
SURVEY_MAX_ID_CHARS = 200  # a participant token, a pair id or an invitation code in a request
