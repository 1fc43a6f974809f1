"""Block tasks: a plan allocated to blocks, in world coordinates."""

from __future__ import annotations

import numpy as np

from idfra.blocks import load_blockset
from idfra.config import TABLE_CENTER_M
from idfra.plan import parse_plan
from idfra.sim.tasks import plan_to_world, tasks_from_plan


def _cube(px: float, py: float) -> dict:
    return {
        "shape": "cuboid",
        "dimensions": {"x": 25, "y": 25, "z": 25},
        "position": {"x": px, "y": py},
    }


def test_the_plan_origin_is_the_table_centre():
    assert np.allclose(plan_to_world(0.0, 0.0, 0.0), [*TABLE_CENTER_M, 0.0])
    assert np.allclose(plan_to_world(100.0, -50.0, 25.0), [0.1, TABLE_CENTER_M[1] - 0.05, 0.025])


def test_tasks_carry_world_targets_with_filled_heights():
    plan = parse_plan([_cube(0, 0), {**_cube(0, 0)}], source="test")  # a stack of two
    tasks, missing = tasks_from_plan(plan, load_blockset("house"))
    assert missing == []
    assert [t.index for t in tasks] == [0, 1]
    assert [t.planned_mm[2] for t in tasks] == [12.5, 37.5]
    assert tasks[1].target is not None
    assert np.allclose(tasks[1].target[:3, 3], [*TABLE_CENTER_M, 0.0375])
    assert tasks[0].spec is not None and tasks[0].spec.extents_m == (0.025, 0.025, 0.025)


def test_a_block_the_set_lacks_is_a_task_without_a_body():
    plan = parse_plan([_cube(-60 + 30 * i, 0) for i in range(5)], source="test")
    tasks, missing = tasks_from_plan(plan, load_blockset("house"))
    assert missing == ["25x25x25-cuboid_5"]
    assert tasks[4].spec is None and tasks[4].target is None and tasks[4].instance is None
    assert all(t.spec is not None for t in tasks[:4])
