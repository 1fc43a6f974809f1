"""idfra: Iterative Design for Robotic Assembly.

Public API (imported on first use, so ``import idfra`` stays cheap):

    load_blockset(name_or_path) -> BlockSet       a bundled block set or a JSON file
    parse_plan(data, source=) -> AssemblyPlan     a plan from parsed JSON
    load_plan(path) -> AssemblyPlan               a plan from a JSON file
    allocate(plan, blockset) -> Allocation        plan blocks onto real block instances
    check_plan(plan, blockset) -> PlanCheck       geometry and physics checks
    execute_plan(plan, blockset, seed=) -> ExecutionResult   the simulated UR5e builds it

Types: ``BlockSet``, ``BlockType``, ``AssemblyPlan``, ``PlacedBlock``, ``Allocation``,
``PlanCheck``, ``ExecutionResult``; errors: ``IdfraError`` and its ``InputError``.
"""

from __future__ import annotations

import importlib
from typing import TYPE_CHECKING, Any

__version__ = "0.1.0"

# public name -> the module that defines it
_EXPORTS: dict[str, str] = {
    "load_blockset": "idfra.blocks",
    "BlockSet": "idfra.blocks",
    "BlockType": "idfra.blocks",
    "parse_plan": "idfra.plan",
    "load_plan": "idfra.plan",
    "AssemblyPlan": "idfra.plan",
    "PlacedBlock": "idfra.plan",
    "allocate": "idfra.inventory",
    "Allocation": "idfra.inventory",
    "check_plan": "idfra.check",
    "PlanCheck": "idfra.check",
    "execute_plan": "idfra.sim.executor",
    "ExecutionResult": "idfra.outcome",
    "IdfraError": "idfra.errors",
    "InputError": "idfra.errors",
}

__all__ = [
    "Allocation",
    "AssemblyPlan",
    "BlockSet",
    "BlockType",
    "ExecutionResult",
    "IdfraError",
    "InputError",
    "PlacedBlock",
    "PlanCheck",
    "__version__",
    "allocate",
    "check_plan",
    "execute_plan",
    "load_blockset",
    "load_plan",
    "parse_plan",
]

if TYPE_CHECKING:
    from idfra.blocks import BlockSet, BlockType, load_blockset
    from idfra.check import PlanCheck, check_plan
    from idfra.errors import IdfraError, InputError
    from idfra.inventory import Allocation, allocate
    from idfra.outcome import ExecutionResult
    from idfra.plan import AssemblyPlan, PlacedBlock, load_plan, parse_plan
    from idfra.sim.executor import execute_plan


def __getattr__(name: str) -> Any:
    module = _EXPORTS.get(name)
    if module is None:
        raise AttributeError(f"module 'idfra' has no attribute {name!r}")
    value = getattr(importlib.import_module(module), name)
    globals()[name] = value
    return value


def __dir__() -> list[str]:
    return sorted(__all__)
