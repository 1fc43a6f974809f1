"""idfra: Iterative Design for Robotic Assembly.

Public API: block sets (`load_blockset`), plans (`AssemblyPlan`, `load_plan`),
inventory allocation (`allocate`), geometry and physics checks (`check_plan`).
"""

__version__ = "0.1.0"
