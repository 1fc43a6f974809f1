"""The joint that opens: least-tension equilibrium, named joints and the blocks they carry."""

import pytest

from idfra.config import PHYSICS
from idfra.geometry import resolve_heights
from idfra.joints import FailingContact, analyse_joints, describe, ranges
from idfra.statics import GROUND_BODY, plan_contacts
from tests.plans import cuboid, plan

CUBE = (25, 25, 25)
CUBE_WEIGHT_N = 0.025**3 * PHYSICS.density_kg_m3 * -PHYSICS.gravity


def _joints(*blocks):
    resolved = resolve_heights(plan(*blocks))
    return analyse_joints(*plan_contacts(resolved))


def _tower(offsets, axis="x"):
    return _joints(
        *[cuboid(o, 0, None, CUBE) if axis == "x" else cuboid(0, o, None, CUBE) for o in offsets]
    )


def test_staggered_tower_opens_between_blocks_0_and_1():
    # blocks 1-3 (centre of mass x = 13) over block 0 (edge at 12.5): the least tension
    # pulls at the contact's far edge (x = -6), 18.5 mm from the pivot: t = 3 w · 0.5 / 18.5
    analysis = _tower([0, 6.5, 13, 19.5])
    (joint,) = analysis.failing
    assert (joint.upper, joint.lower) == (1, 0)
    assert joint.tension_n == pytest.approx(3 * CUBE_WEIGHT_N * 0.5 / 18.5, rel=1e-6)
    assert analysis.moving == [1, 2, 3]
    assert analysis.unsupported == []
    assert describe(analysis) == ["blocks 1\u20133 tip off block 0 towards +x"]
    assert describe(analysis, "step", 1) == ["steps 2\u20134 tip off step 1 towards +x"]


def test_tower_that_opens_at_every_level_names_every_joint():
    analysis = _tower([0, -13, 0, 13, 26, 39])
    assert [(f.upper, f.lower) for f in analysis.failing] == [
        (1, 0),
        (2, 1),
        (3, 2),
        (4, 3),
        (5, 4),
    ]
    assert analysis.moving == [1, 2, 3, 4, 5]
    assert describe(analysis) == ["blocks 1\u20135 tip off block 0 towards +x"]


def test_tower_that_tips_off_the_table_moves_as_a_whole():
    analysis = _tower([0, 13, 26, 39])
    assert [(f.upper, f.lower) for f in analysis.failing] == [
        (0, GROUND_BODY),
        (1, 0),
        (2, 1),
        (3, 2),
    ]
    assert analysis.moving == [0, 1, 2, 3]
    assert describe(analysis) == ["blocks 0\u20133 tip off the table towards +x"]


def test_only_the_top_block_opens_when_only_it_is_past_the_edge():
    analysis = _tower([0, 0, 0, -14], axis="y")
    assert [(f.upper, f.lower) for f in analysis.failing] == [(3, 2)]
    assert analysis.moving == [3]
    assert describe(analysis) == ["block 3 tips off block 2 towards -y"]


def test_diagonal_overhang_tips_towards_both_axes():
    analysis = _joints(cuboid(0, 0, None, CUBE), cuboid(14, 14, None, CUBE))
    assert describe(analysis) == ["block 1 tips off block 0 towards +x+y"]


def test_a_stack_in_equilibrium_opens_nothing():
    analysis = _tower([0, 6, 0, -6])
    assert analysis.failing == [] and analysis.moving == [] and describe(analysis) == []


def test_a_floating_block_is_unsupported_not_a_joint():
    analysis = _joints(cuboid(0, 0, 12.5, CUBE), cuboid(80, 0, 60, CUBE))
    assert analysis.failing == [] and analysis.unsupported == [1] and analysis.moving == [1]
    assert describe(analysis) == ["block 1 has nothing that can hold it"]


def test_failing_contact_json_names_the_table():
    joint = FailingContact(0, GROUND_BODY, 0.123456)
    assert joint.to_json() == {"upper": 0, "lower": "table", "tension_n": 0.1235}


def test_ranges_join_consecutive_blocks():
    assert ranges([5, 1, 2, 3]) == "1\u20133, 5"
    assert ranges([4]) == "4"
    assert ranges([0, 2]) == "0, 2"
