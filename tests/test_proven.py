"""The margin proof for any plan (``idfra.proven``), and what the fast check does with it and
with stacks that tip clearly: no simulation of a prefix that statics shows falls."""

import numpy as np
import pytest

import idfra.physics as physics
from idfra.blocks import load_blockset
from idfra.check import BRIEF_PHYSICS, check_plan
from idfra.config import PROVEN_MARGIN_MM, PROVEN_SETTLE_SECONDS
from idfra.geometry import resolve_heights
from idfra.physics import check_stability, check_stable_in_order
from idfra.proven import far_from_tipping, shrunk_contact, stands_with_margin
from idfra.stack_proof import plan_statics, prove_stack
from idfra.statics import Contact, plan_contacts
from tests.plans import cuboid, plan

PRINTED = load_blockset("printed")
CUBE = (25, 25, 25)
POST = (25, 25, 50)


def _bridge(out_mm: float):
    """A cube on a cube, moved ``out_mm`` towards the cube of the next column (36 mm on),
    placed last: it rests on both once that one is there."""
    return resolve_heights(
        plan(cuboid(0, 0, 12.5, CUBE), cuboid(out_mm, 0, 37.5, CUBE), cuboid(36, 0, 12.5, CUBE))
    )


def _corners_mm(contact: Contact) -> list[tuple[float, float]]:
    return sorted((round(x * 1000, 6), round(y * 1000, 6)) for x, y, _ in contact.points_m)


def _table_contact(half_x_mm: float, half_y_mm: float) -> Contact:
    """Block 0's bottom on the table: a rectangle centred on the origin."""
    x, y = half_x_mm / 1000.0, half_y_mm / 1000.0
    corners = np.array([[-x, -y, 0.0], [x, -y, 0.0], [x, y, 0.0], [-x, y, 0.0]])
    return Contact(0, -1, corners, np.array([0.0, 0.0, 1.0]), 0.25)


def test_a_contact_is_shrunk_inward_and_a_side_or_thin_one_is_left_out():
    square = _table_contact(12.5, 12.5)
    inner = shrunk_contact(square, 2.0)
    assert inner is not None
    assert _corners_mm(inner) == [(-10.5, -10.5), (-10.5, 10.5), (10.5, -10.5), (10.5, 10.5)]
    assert np.all(inner.points_m[:, 2] == 0.0) and inner.body == 0 and inner.other == -1
    strip = Contact(0, -1, square.points_m * [0.14, 1.0, 1.0], square.normal, 0.25)  # 3.5 wide
    assert shrunk_contact(strip, 2.0) is None
    assert shrunk_contact(strip, 1.0) is not None
    side = Contact(1, 0, square.points_m[:, [2, 0, 1]], np.array([1.0, 0.0, 0.0]), 0.25)
    assert shrunk_contact(side, 2.0) is None


@pytest.mark.parametrize("out_mm", [5.0, 9.0, 10.4, 10.6])
def test_on_a_stack_the_proof_is_the_stack_margin(out_mm):
    # a cube out_mm off-centre on a post: 12.5 - out_mm from the edge
    blocks, contacts = plan_contacts(
        resolve_heights(plan(cuboid(0, 0, 25, POST), cuboid(out_mm, 0, 62.5, CUBE)))
    )
    stack = 12.5 - out_mm
    assert prove_stack(plan(cuboid(0, 0, 25, POST), cuboid(out_mm, 0, 62.5, CUBE))).margins_mm[
        1
    ] == pytest.approx(stack)
    assert stands_with_margin(blocks, contacts, 2.0) is (stack >= 2.0)
    assert stands_with_margin(blocks, contacts, stack - 0.05) is True
    assert stands_with_margin(blocks, contacts, stack + 0.05) is False


def test_a_bridge_whose_prefix_tips_is_proven_as_a_whole():
    # 17 mm out: the cube's centre 4.5 mm past its first support's edge (the 2-block prefix
    # tips), 6 mm of it on the second support: resultants 2 mm inside both hold it
    found = plan_statics(_bridge(17.0))
    assert found.proof.margins_mm == [pytest.approx(12.5), None, None]
    assert found.proof.signed_mm[1] == pytest.approx(-4.5)
    assert found.proof.signed_mm[2] is None  # a bridge: no stack margin
    assert found.prefixes[2].equilibrium
    assert far_from_tipping(found) is True
    # 13.5 mm out: 1 mm past the first edge, only 2.5 mm on the second support: it stands,
    # but not with its resultants 2 mm inside both
    near = plan_statics(_bridge(13.5))
    assert near.prefixes[2].equilibrium
    assert far_from_tipping(near) is False
    # a stack goes by its own margin; a plan out of equilibrium is never far from tipping
    assert far_from_tipping(plan_statics(resolve_heights(plan(cuboid(0, 0, 12.5, CUBE))))) is True
    tipping = plan_statics(resolve_heights(plan(cuboid(0, 0, 25, POST), cuboid(13, 0, 62.5, CUBE))))
    assert far_from_tipping(tipping) is False


def test_a_proven_bridge_reports_the_brief_run_and_a_near_one_the_full_run():
    proven = _bridge(17.0)
    report = check_plan(proven, PRINTED, stability="both").report
    brief = check_stability(proven, BRIEF_PHYSICS, max_seconds=PROVEN_SETTLE_SECONDS)
    assert brief.sim_seconds == pytest.approx(PROVEN_SETTLE_SECONDS, abs=0.01)
    assert report.stable is True and report.equilibrium is True
    assert report.stable_in_order is False
    assert [b.displacement_mm for b in report.blocks] == [
        round(d.displacement_mm, 3) for d in brief.drifts
    ]
    near = _bridge(13.5)
    report = check_plan(near, PRINTED, stability="both").report
    full = check_stability(near)
    assert full.sim_seconds > 4 * PROVEN_SETTLE_SECONDS
    assert [b.displacement_mm for b in report.blocks] == [
        round(d.displacement_mm, 3) for d in full.drifts
    ]


def test_the_proof_tells_how_far_a_stack_prefix_tips():
    tower = resolve_heights(
        plan(cuboid(0, 0, 25, POST), cuboid(13.5, 0, 62.5, CUBE), cuboid(60, 0, 12.5, CUBE))
    )
    proof = prove_stack(tower)
    assert proof.signed_mm == [pytest.approx(12.5), pytest.approx(-1.0), pytest.approx(-1.0)]
    assert proof.tips_by(PROVEN_MARGIN_MM) == [False, False, False]
    assert proof.tips_by(0.5) == [False, True, True]


class _CountedWorlds:
    def __init__(self, monkeypatch):
        self.opened = 0
        world = physics.StabilityWorld
        counter = self

        class Counted(world):  # type: ignore[misc, valid-type]
            def __init__(self, *args, **kwargs):
                counter.opened += 1
                super().__init__(*args, **kwargs)

        monkeypatch.setattr(physics, "StabilityWorld", Counted)


def test_a_prefix_statics_shows_tipping_clearly_is_not_simulated(monkeypatch):
    worlds = _CountedWorlds(monkeypatch)
    proven = _bridge(17.0)
    assert check_stable_in_order(proven, falls=[False, True, False]) is False
    assert worlds.opened == 0
    # the whole plan in one world; its 2-block prefix tips 4.5 mm past the edge: not run
    report = check_plan(proven, PRINTED, stability="both").report
    assert report.stable_in_order is False and worlds.opened == 1
    # 1 mm past the edge is within reach of the simulation's error: it is simulated (and
    # falls there too)
    worlds.opened = 0
    near = check_plan(_bridge(13.5), PRINTED, stability="both").report
    assert near.stable is True and near.stable_in_order is False
    assert worlds.opened == 2
    assert check_stable_in_order(_bridge(13.5), proven=[True, False, True]) is False


def test_blocks_that_interpenetrate_get_the_full_run():
    # two cubes on the table 2 mm into each other: each proven 12.5 mm inside its footprint,
    # but the simulation pushes them apart, past tolerance only after the brief run
    overlapping = resolve_heights(plan(cuboid(0, 0, 12.5, CUBE), cuboid(23, 0, 12.5, CUBE)))
    assert far_from_tipping(plan_statics(overlapping)) is True
    assert check_stability(overlapping, max_seconds=PROVEN_SETTLE_SECONDS).stable is True
    full = check_stability(overlapping)
    report = check_plan(overlapping, PRINTED, stability="both").report
    assert full.stable is False and report.stable is False
    assert [b.errors for b in report.blocks] == [["overlap"], ["overlap"]]
    assert report.max_displacement_mm == round(full.max_displacement_mm, 3)


def test_where_the_margin_proof_holds_the_whole_plan_needs_no_plain_lp(equilibrium_solves):
    solved = equilibrium_solves
    # the whole bridge: the margin LP alone; then the order search's set {0, 2}
    report = check_plan(_bridge(17.0), PRINTED, stability="both").report
    assert solved == [3, 2] and report.equilibrium is True
    assert report.suggested_order == [0, 2, 1]
    # not proven by margin: the plain LP follows it
    solved.clear()
    assert check_plan(_bridge(13.5), PRINTED, stability="both").report.equilibrium is True
    assert solved == [3, 3, 2]
    # statics alone needs no margin: the plain LP only
    solved.clear()
    assert check_plan(_bridge(17.0), PRINTED, stability="statics").report.equilibrium is True
    assert solved == [3, 2]


def test_a_contact_whose_shrunk_part_is_a_sliver_still_counts():
    # 4.04 mm wide: 0.04 × 21 mm = 0.84 mm² left inside 2 mm of every edge
    strip = _table_contact(2.02, 12.5)
    inner = shrunk_contact(strip, 2.0)
    assert inner is not None
    assert _corners_mm(inner) == [(-0.02, -10.5), (-0.02, 10.5), (0.02, -10.5), (0.02, 10.5)]


def test_an_empty_plan_or_one_out_of_equilibrium_is_not_far_from_tipping():
    assert far_from_tipping(plan_statics(resolve_heights(plan()))) is False
    # a slab on two cubes whose centre of mass lies 11.5 mm beyond the outer one's far edge:
    # not a stack (two supports), and no equilibrium, asked without the margin LP
    slab = plan_statics(
        resolve_heights(
            plan(
                cuboid(0, 0, 12.5, CUBE),
                cuboid(36, 0, 12.5, CUBE),
                cuboid(60, 0, 30, (100, 25, 10)),
            )
        )
    )
    assert slab.far is None and slab.proof.signed_mm[-1] is None
    assert slab.prefixes[-1].equilibrium is False
    assert far_from_tipping(slab) is False


def test_a_stack_exactly_its_margin_inside_is_far_from_tipping_by_that_margin():
    found = plan_statics(resolve_heights(plan(cuboid(0, 0, 25, POST), cuboid(9.0, 0, 62.5, CUBE))))
    margin = found.proof.margins_mm[-1]
    assert margin == pytest.approx(3.5)
    assert far_from_tipping(found, margin) is True
    assert far_from_tipping(found, margin + 1e-9) is False


def test_statics_alone_asks_no_margin_proof(equilibrium_solves):
    # the near bridge stands, not proven by margin: the plain LP and the order search only
    assert check_plan(_bridge(13.5), PRINTED, stability="statics").report.equilibrium is True
    assert equilibrium_solves == [3, 2]
