"""One home for every number with a meaning: the paper's defaults and our tolerances.

Units: plans are millimetres and degrees; the simulator works in metres and radians.
"""

from __future__ import annotations

from dataclasses import dataclass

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
# Reachable build area: the part of the table the spawn ring leaves free (DESIGN §4:
# spawns avoid the central 55 % of x in [-200, 200], y in [-200, 200] mm around the centre).
BUILD_AREA_HALF_MM = 110.0
MAX_BUILD_HEIGHT_MM = 400.0

# --- frames ------------------------------------------------------------------
TABLE_CENTER_M = (0.0, -0.5)  # plan origin in the world, on the table top (z = 0)
TABLE_HALF_EXTENT_M = 0.3
TABLE_THICKNESS_M = 0.02
TABLE_RGBA = (0.2, 0.2, 0.2, 1.0)

# --- tolerances for "it stayed where it was planned" ---------------------------
PLACE_TOL_MM = 10.0
PLACE_TOL_RAD = 0.1


@dataclass(frozen=True)
class PhysicsParams:
    """Paper defaults for the PyBullet world (DESIGN §4)."""

    dt: float = 1.0 / 480.0
    gravity: float = -9.81
    density_kg_m3: float = 1000.0
    lateral_friction: float = 0.5
    spinning_friction: float = 0.2
    settle_seconds: float = 2.0
    # early stop of settling once everything has been at rest this long (after min time)
    rest_min_seconds: float = 0.25
    rest_window_seconds: float = 0.05
    rest_linear_speed: float = 0.005  # m/s
    rest_angular_speed: float = 0.05  # rad/s


@dataclass(frozen=True)
class Temperatures:
    """Sampling temperatures per agent stage (paper §III-D)."""

    judge: float = 0.4
    replan: float = 0.5
    order: float = 0.5
    position: float = 0.25
    selector: float = 0.0
    design: float = 0.5


PHYSICS = PhysicsParams()
TEMPERATURES = Temperatures()
DEFAULT_ITERATIONS = 10
DEFAULT_MODEL = "gpt-4o"

# --- llm ---------------------------------------------------------------------
LLM_TIMEOUT_S = 120.0  # one HTTP request to the model server
LLM_MAX_RETRIES = 5  # retries of one request after 429, 5xx, a timeout or a connection error
LLM_BACKOFF_BASE_S = 1.0  # the first backoff; doubles per retry, times a jitter in [0.5, 1]
LLM_BACKOFF_MAX_S = 30.0
LLM_RETRY_AFTER_MAX_S = 60.0  # a server's Retry-After is honoured up to this wait
LLM_ANSWER_ATTEMPTS = 3  # one answer plus two re-asks carrying the validation error
LLM_IMAGE_DETAIL = "auto"  # "auto" | "low" | "high"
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
