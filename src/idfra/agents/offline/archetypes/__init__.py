"""Parametric archetypes: recognisable compositions built from whatever blocks exist.

Each archetype picks block types by role and size (the biggest flat slab as a body, a
deck or a roof; tall thin blocks as legs and columns; cubes as heads and details;
cylinders as domes, layers and trunks), places the core structure first and ornaments
after it, and skips an ornament it cannot place. It raises ``Unbuildable`` only when its
core cannot be built. Coordinates: x is the long axis (an animal faces +x), y the depth,
the origin the centre of the build area.

Each module holds a family of archetypes; each archetype's sizes and ratios are a frozen
``<Name>Proportions`` dataclass beside its builder, recorded on its ``Archetype``.

Public API:
    ARCHETYPES: name -> Archetype       every archetype the keyword table can name
    FALLBACKS: [(label, Builder)]       simpler compositions, in the order they are tried
    Archetype, Builder
"""

from __future__ import annotations

from idfra.agents.offline.archetypes.animals import FISH, QUADRUPED
from idfra.agents.offline.archetypes.archetype import Archetype, Builder
from idfra.agents.offline.archetypes.buildings import (
    BRIDGE,
    DOMED,
    HOUSE,
    MONUMENT,
    TOWER,
    monument,
    tower,
)
from idfra.agents.offline.archetypes.furniture import PIANO, SEAT, TABLE
from idfra.agents.offline.archetypes.misc import (
    FAN,
    GARDEN,
    HUMANOID,
    STACK,
    ground_grid,
    single_block,
    stack,
)
from idfra.agents.offline.archetypes.vehicles import BOAT, VEHICLE

ARCHETYPES: dict[str, Archetype] = {
    a.name: a
    for a in (
        QUADRUPED,
        TOWER,
        TABLE,
        HOUSE,
        BRIDGE,
        STACK,
        BOAT,
        VEHICLE,
        HUMANOID,
        DOMED,
        SEAT,
        FAN,
        GARDEN,
        PIANO,
        FISH,
        MONUMENT,
    )
}

# simpler compositions to fall back on, in order, when an archetype cannot be built
FALLBACKS: list[tuple[str, Builder]] = [
    ("monument", monument),
    ("tower", tower),
    ("stack", stack),
    ("ground grid", ground_grid),
    ("single block", single_block),
]

__all__ = ["ARCHETYPES", "FALLBACKS", "Archetype", "Builder"]
