"""``check_plan``'s report field by field where a stability mode decides it: the prefixes
in order by statics alone, the simulations a proven stack needs, the contacts found once,
the rounding of a fall's turn, the order search without physics, the bound on prefixes
(``with_margins``' too)."""

import idfra.physics as physics
import idfra.robustness as robustness
from idfra.blocks import load_blockset
from idfra.check import check_plan, with_margins
from idfra.physics import MAX_PREFIX_CHECK_BLOCKS, check_stability
from tests.plans import cuboid, plan

PRINTED = load_blockset("printed")
CUBE = (25, 25, 25)
POST = (25, 25, 50)
STACKED = plan(cuboid(0, 0, 12.5, CUBE), cuboid(0, 0, 37.5, CUBE))
TIPS = plan(cuboid(0, 0, 25, POST), cuboid(17, 0, 62.5, CUBE))  # the cube tips off the post
# the post 150 mm tall, 40 mm beside the cube: in the wrist's way (from 147 mm up) once it stands
WRIST_IN_THE_WAY = plan(cuboid(40, 0, 75, (25, 25, 150)), cuboid(0, 0, 12.5, CUBE))


def test_the_json_object_is_plain_json():
    report = check_plan(STACKED, PRINTED, physics=False).report
    assert type(report.blocks[0].rotation_deg) is tuple
    block = report.json_object()["blocks"][0]
    assert block["rotation_deg"] == [0.0, 0.0, 0.0] and type(block["rotation_deg"]) is list


def test_statics_alone_judges_the_prefixes_in_order_and_nothing_balanced_by_the_simulation():
    assert check_plan(STACKED, PRINTED, stability="statics").report.stable_in_order is True
    tips = check_plan(TIPS, PRINTED, stability="statics").report
    assert tips.stable_in_order is False and tips.stable is None
    simulated = check_plan(STACKED, PRINTED, stability="sim").report
    assert [b.balanced for b in simulated.blocks] == [None, None]
    assert simulated.equilibrium is None and simulated.stable_in_order is True


def test_a_proven_stack_is_simulated_once_as_a_whole(monkeypatch):
    opened: list[int] = []
    world = physics.StabilityWorld

    class Counted(world):  # type: ignore[misc, valid-type]
        def __init__(self, *args, **kwargs):
            opened.append(1)
            super().__init__(*args, **kwargs)

    monkeypatch.setattr(physics, "StabilityWorld", Counted)
    report = check_plan(STACKED, PRINTED).report
    assert report.stable_in_order is True and len(opened) == 1


def test_a_falling_plan_names_its_joints_from_the_contacts_statics_found(monkeypatch):
    found: list[int] = []
    plan_contacts = robustness.plan_contacts

    def counted(blocks, *args, **kwargs):
        found.append(len(blocks.blocks))
        return plan_contacts(blocks, *args, **kwargs)

    monkeypatch.setattr(robustness, "plan_contacts", counted)
    report = check_plan(TIPS, PRINTED, settle_falls=False).report
    assert report.equilibrium is False and report.failure and found == []


def test_a_fall_reports_its_turn_to_five_places():
    report = check_plan(TIPS, PRINTED).report
    turned = report.blocks[1].rotation_change_rad
    assert turned == round(check_stability(TIPS).drifts[1].rotation_change_rad, 5)
    assert turned > 0.1 and turned != round(turned)  # it lands on a side: about pi


def test_without_physics_no_order_is_searched():
    checked = check_plan(WRIST_IN_THE_WAY, PRINTED, physics=False).report
    assert checked.unreachable == [1] and checked.suggested_order is None
    assert check_plan(WRIST_IN_THE_WAY, PRINTED, stability="statics").report.suggested_order == [
        1,
        0,
    ]


def test_statics_judges_the_prefixes_of_a_plan_at_the_bound_and_past_it_only_whole():
    # cubes 5 mm apart: each alone on the table (its placement margin the probe's 25.6 mm)
    row = [cuboid(30 * k, 0, 12.5, CUBE) for k in range(MAX_PREFIX_CHECK_BLOCKS + 1)]
    at_bound = check_plan(plan(*row[:-1]), PRINTED, stability="statics")
    assert at_bound.report.equilibrium is True and at_bound.report.equilibrium_in_order is True
    assert with_margins(at_bound, tilt=False).report.placement_margin_mm == 25.6
    past = check_plan(plan(*row), PRINTED, stability="statics")
    assert past.report.equilibrium is True and past.report.equilibrium_in_order is None
    assert with_margins(past, tilt=False).report.placement_margin_mm is None
