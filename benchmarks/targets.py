"""The targets the robot benchmarks build: the paper's Table II (§IV-C), each with its own
block set, and the offline Designer's plan of each."""

from __future__ import annotations

from collections.abc import Iterator, Sequence

from idfra.agents.base import Context
from idfra.agents.offline import offline_agents
from idfra.blocks import BlockSet, load_blockset
from idfra.plan import AssemblyPlan

# (target, block set)
TABLE_II = (
    ("giraffe", "giraffe"),
    ("house", "house"),
    ("jungle", "jungle"),
    ("robot", "robot"),
    ("shark", "shark"),
    ("Taj Mahal", "tajmahal"),
)


def offline_designs(
    targets: Sequence[tuple[str, str]] = TABLE_II, only: Sequence[str] | None = None
) -> Iterator[tuple[str, str, AssemblyPlan, BlockSet]]:
    """(target, block set name, plan, block set) of each target whose set ``only`` names
    (all when None), in order."""
    designer = offline_agents().designer
    for target, setname in targets:
        if only and setname not in only:
            continue
        blockset = load_blockset(setname)
        yield target, setname, designer.design(Context(target=target, blockset=blockset)), blockset
