"""Simulate a build and keep its motion plan: the program a real UR5e would run."""

from __future__ import annotations

import numpy as np

from idfra.blocks import BlockSet
from idfra.config import EXPORT, ExportParams
from idfra.errors import SimulationError
from idfra.export.program import BlockFaces, BuildProgram, program_from_log
from idfra.outcome import ExecutionResult
from idfra.plan import AssemblyPlan
from idfra.sim.executor import Build, BuildOptions
from idfra.sim.layout import SpawnPose
from idfra.sim.tasks import BlockTask, tasks_from_plan


def _top_centre(pose: np.ndarray, extents: tuple[float, float, float]) -> np.ndarray:
    """Centre of the face that looks up, for a block at ``pose`` with its own extents."""
    rotation = pose[:3, :3]
    axis = int(np.argmax(np.abs(rotation[2, :])))
    sign = 1.0 if rotation[2, axis] > 0 else -1.0
    return pose[:3, 3] + sign * rotation[:, axis] * extents[axis] / 2.0


def _faces(build: Build, tasks: list[BlockTask]) -> list[BlockFaces]:
    faces = []
    for task in tasks:
        if task.spec is None or task.target is None or task.instance is None:
            continue
        body = build.bodies[task.index]
        start = _top_centre(build.world.pose(body), task.spec.extents_m)
        faces.append(
            BlockFaces(
                task.index,
                task.name,
                task.instance,
                body,
                start,
                _top_centre(task.target, task.spec.extents_m),
            )
        )
    return faces


def record_build(
    plan: AssemblyPlan,
    blockset: BlockSet,
    *,
    seed: int = 0,
    layout: dict[str, SpawnPose] | None = None,
    params: ExportParams = EXPORT,
) -> tuple[BuildProgram, ExecutionResult]:
    """Build ``plan`` in simulation and return its program, with the simulated result.

    Args:
        seed: the spawn layout's seed (unless ``layout`` gives every block's pose).
        layout: measured spawn poses by instance name (``sim.layout.load_layout``).

    Raises:
        SimulationError: the simulated build failed, so there is no program to trust.
    """
    tasks, missing = tasks_from_plan(plan, blockset)
    if missing:
        raise SimulationError(f"the plan needs blocks the set lacks: {', '.join(missing)}")
    build = Build(tasks, seed, options=BuildOptions(layout=layout))
    try:
        faces = _faces(build, tasks)
        result = build.run(missing)
        if not result.success:
            wrong = [b.instance or b.name for b in result.blocks if not b.ok]
            raise SimulationError(
                f"the simulated build failed ({', '.join(wrong)} not where planned): no program"
            )
        program = program_from_log(build.arm.robot.log, faces, params)
    finally:
        build.close()
    return program, result
