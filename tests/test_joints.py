"""The joint that opens: least-tension equilibrium, named joints and the blocks they carry."""

import math

import numpy as np
import pytest

from idfra.config import PHYSICS
from idfra.geometry import resolve_heights
from idfra.joints import FailingContact, JointAnalysis, Opening, analyse_joints, describe, ranges
from idfra.statics import GROUND_BODY, Contact, RigidBlock, plan_contacts
from tests.plans import cuboid, plan

CUBE = (25, 25, 25)
CUBE_WEIGHT_N = 0.025**3 * PHYSICS.density_kg_m3 * -PHYSICS.gravity
MU = PHYSICS.lateral_friction**2  # block–block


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


def test_failing_contact_json_names_a_block_below_by_its_index():
    assert FailingContact(2, 1, 0.5).to_json() == {"upper": 2, "lower": 1, "tension_n": 0.5}


def test_a_cube_barely_past_its_posts_edge_still_opens_its_joint():
    # 0.01 mm past the edge: the least tension at the contact's far edge, 12.49 mm from the
    # pivot, balances the overhang's moment: t = w · 0.01 / 12.49, about 2.7e-4 of the
    # structure's weight (a post of two cubes' weight and the cube): above the 1e-4 share
    analysis = _joints(cuboid(0, 0, 25, (25, 25, 50)), cuboid(12.51, 0, 62.5, CUBE))
    (joint,) = analysis.failing
    assert (joint.upper, joint.lower) == (1, 0)
    assert joint.tension_n == pytest.approx(CUBE_WEIGHT_N * 0.01 / 12.49, rel=1e-4)
    assert describe(analysis) == ["block 1 tips off block 0 towards +x"]


def test_a_cube_held_only_by_the_side_of_a_wall_slides_down_it():
    # nothing under the cube: only the wall's face, a line in plan (no area), can hold it,
    # with a pull as large as its weight over μ (friction μ times the squeeze); away from the
    # plan's origin (y = 100), so that the direction is the cube's from the face, not from 0
    analysis = _joints(cuboid(25, 100, 60, CUBE), cuboid(0, 100, 50, (25, 25, 100)))
    (joint,) = analysis.failing
    assert (joint.upper, joint.lower) == (0, 1)
    assert joint.tension_n == pytest.approx(CUBE_WEIGHT_N / MU, rel=1e-6)
    (opening,) = analysis.openings
    assert opening.tips is False and opening.direction == "+x"  # away from the wall's face
    assert analysis.moving == [0] and analysis.unsupported == []
    assert describe(analysis) == ["block 0 slides on block 1 towards +x"]


def test_the_cube_hung_on_a_wall_placed_before_it_is_the_block_that_slides():
    # the wall first: the side contact's body is the wall (the lower index), yet the wall
    # still stands on the table once the joint lets go, and the cube has nothing else
    analysis = _joints(cuboid(0, 100, 50, (25, 25, 100)), cuboid(25, 100, 60, CUBE))
    (joint,) = analysis.failing
    assert (joint.upper, joint.lower) == (1, 0)
    assert joint.tension_n == pytest.approx(CUBE_WEIGHT_N / MU, rel=1e-6)
    assert analysis.moving == [1] and analysis.unsupported == []
    assert describe(analysis) == ["block 1 slides on block 0 towards +x"]


def test_a_cube_held_under_a_slab_drops_from_under_it():
    # a post, a slab balanced on it, a cube touching the slab's bottom 1 mm beside the post:
    # only a pull at the slab's underside holds the cube; the slab and the post stay
    analysis = _joints(
        cuboid(0, 0, 25, (25, 25, 50)),
        cuboid(0, 0, 55, (100, 25, 10)),
        cuboid(26, 0, 37.5, CUBE),
    )
    (joint,) = analysis.failing
    assert (joint.upper, joint.lower) == (2, 1)
    assert joint.tension_n == pytest.approx(CUBE_WEIGHT_N, rel=1e-6)
    (opening,) = analysis.openings
    assert opening.hangs is True and opening.carried == [2] and opening.lowers == [1]
    assert analysis.moving == [2] and analysis.unsupported == []
    assert describe(analysis) == ["block 2 drops from under block 1"]


def test_a_single_floating_block_is_unsupported():
    analysis = _joints(cuboid(0, 0, 60, CUBE))
    assert analysis.unsupported == [0] and analysis.moving == [0] and analysis.failing == []


def test_every_block_that_moves_is_named_when_several_fail_apart():
    two_towers = _joints(
        cuboid(0, 0, None, CUBE),
        cuboid(17, 0, None, CUBE),
        cuboid(100, 0, None, CUBE),
        cuboid(83, 0, None, CUBE),
    )
    assert two_towers.moving == [1, 3]
    assert describe(two_towers) == [
        "block 1 tips off block 0 towards +x",
        "block 3 tips off block 2 towards -x",
    ]
    two_floating = _joints(
        cuboid(0, 0, 12.5, CUBE), cuboid(60, 0, 60, CUBE), cuboid(-60, 0, 60, CUBE)
    )
    assert two_floating.unsupported == [1, 2] and two_floating.moving == [1, 2]


def test_describe_names_slides_two_supports_and_only_the_unsupported_blocks_no_joint_carries():
    analysis = JointAnalysis(
        failing=[],
        openings=[
            Opening(upper=3, lowers=[GROUND_BODY, 2], carried=[3, 4], tips=False, direction=""),
            Opening(upper=6, lowers=[5], carried=[6], tips=True, direction="-y"),
        ],
        unsupported=[4, 8],
        moving=[3, 4, 6, 8],
    )
    assert describe(analysis) == [
        "blocks 3\u20134 slide on block 2 and the table",
        "block 6 tips off block 5 towards -y",
        "block 8 has nothing that can hold it",
    ]
    assert describe(analysis, "step", 1)[0] == "steps 4\u20135 slide on step 3 and the table"


def test_a_block_on_a_slope_steeper_than_its_friction_slides_down_it():
    # a 30° slope (tan 30° > μ = 0.25), the centre of mass over the middle of the contact: a
    # squeeze C with friction μ C holds the weight's share along the slope, w sin θ, and the
    # pull takes back what the normal does not need: t = C − w cos θ = w (sin θ / μ − cos θ)
    theta = math.radians(30)
    normal = np.array([math.sin(theta), 0.0, math.cos(theta)])
    down_slope = np.array([math.cos(theta), 0.0, -math.sin(theta)])
    across = np.array([0.0, 1.0, 0.0])
    corners = [a * down_slope + b * across for a in (-0.0125, 0.0125) for b in (-0.0125, 0.0125)]
    block = RigidBlock(mass_kg=0.1, com_m=np.array([0.0, 0.0, 0.02]), size_m=0.025)
    weight_n = 0.1 * -PHYSICS.gravity

    def on_slope(friction: float):
        contact = Contact(0, GROUND_BODY, np.array(corners), normal, friction)
        return analyse_joints([block], [contact])

    sliding = on_slope(0.25)
    (joint,) = sliding.failing
    expected = weight_n * (math.sin(theta) / 0.25 - math.cos(theta))
    assert joint.tension_n == pytest.approx(expected, rel=1e-6)
    (opening,) = sliding.openings
    assert opening.tips is False and opening.direction == ""  # over the contact's middle
    assert describe(sliding) == ["block 0 slides on the table"]
    assert on_slope(0.8).failing == []  # tan 30° < 0.8 cos(π/8): friction holds it
