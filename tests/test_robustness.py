"""`idfra.robustness`: the margins and the opening joints a check reports, as it stores them."""

import math

import pytest

from idfra.config import PLACEMENT_MARGIN_CAP_MM
from idfra.geometry import resolve_heights
from idfra.joints import analyse_joints
from idfra.robustness import FailingJoint, Robustness, assess, joint_failure
from idfra.statics import plan_contacts, prefix_equilibria
from tests.plans import cuboid, plan

CUBE = (25, 25, 25)


def _resolved(*blocks):
    return resolve_heights(plan(*blocks))


def _standing(resolved):
    return [r.equilibrium for r in prefix_equilibria(resolved)]


def _deg(load_factor: float) -> float:
    return round(math.degrees(math.atan(load_factor)), 3)


def test_a_standing_plan_has_its_margins_per_prefix_and_no_failure():
    # a tall top 10.05 mm past the base's centre tips at atan(2.45 / 50), rounded to 0.001°;
    # the base alone slides at atan(μ cos(π/8)); the top can be misplaced by 2.45 mm (2.4 on
    # the grid)
    resolved = _resolved(cuboid(0, 0, None, CUBE), cuboid(10.05, 0, None, (25, 25, 100)))
    found = assess(resolved, _standing(resolved), True)
    assert found.prefix_tilt_margin_deg == [_deg(0.25 * math.cos(math.pi / 8)), _deg(2.45 / 50)]
    assert found.tilt_margin_deg == _deg(2.45 / 50) == 2.805  # the whole plan's: the last prefix's
    assert found.placement_margin_mm == [PLACEMENT_MARGIN_CAP_MM, 2.4]
    assert found.least_placement_margin_mm == 2.4
    assert found.failing_contacts == [] and found.failure == [] and found.moving == []


def test_placement_margins_alone_leave_the_tilt_out():
    resolved = _resolved(cuboid(0, 0, None, CUBE), cuboid(3.05, 0.05, None, CUBE))
    found = assess(resolved, _standing(resolved), True, tilt=False)
    assert found.tilt_margin_deg is None and found.prefix_tilt_margin_deg == []
    assert found.placement_margin_mm == [PLACEMENT_MARGIN_CAP_MM, 9.4]


def test_a_plan_judged_whole_has_the_whole_tilt_margin_only():
    resolved = _resolved(cuboid(0, 0, None, (25, 25, 150)))
    found = assess(resolved, None, True)
    assert found.tilt_margin_deg == _deg(25 / 150)
    assert found.prefix_tilt_margin_deg == [] and found.placement_margin_mm == []
    assert found.least_placement_margin_mm is None
    assert assess(resolved, None, True, tilt=False) == Robustness()


def test_a_falling_plan_names_its_opening_joint_without_margins_when_not_asked():
    resolved = _resolved(cuboid(0, 0, 25, (25, 25, 50)), cuboid(17, 0, 62.5, CUBE))
    found = assess(resolved, _standing(resolved), False, margins=False)
    assert [(j.upper, j.lower) for j in found.failing_contacts] == [(1, 0)]
    assert found.failure == ["block 1 tips off block 0 towards +x"]
    assert found.moving == [1]
    assert found.tilt_margin_deg is None and found.placement_margin_mm == []
    # with margins: the falling prefix has none to place, and its tilt is negated
    margins = assess(resolved, _standing(resolved), False)
    assert margins.placement_margin_mm == [PLACEMENT_MARGIN_CAP_MM, 0.0]
    assert margins.tilt_margin_deg is not None and margins.tilt_margin_deg < 0


def test_joint_failure_names_steps_and_the_table_and_rounds_the_tension():
    # a tower 13 mm further out at every level tips off the table as a whole
    resolved = _resolved(*[cuboid(13 * k, 0, None, CUBE) for k in range(3)])
    joints, words, moving = joint_failure(resolved, "step", 1)
    assert [(j.upper, j.lower) for j in joints] == [(0, "table"), (1, 0), (2, 1)]
    least = analyse_joints(*plan_contacts(resolved)).failing
    assert [j.tension_n for j in joints] == [round(f.tension_n, 4) for f in least]
    assert all(j.tension_n > 0 for j in joints)
    assert words == ["steps 1\u20133 tip off the table towards +x"]
    assert moving == [0, 1, 2]
    given = joint_failure(resolved, statics=plan_contacts(resolved))
    assert given[0] == joints and given[1] == ["blocks 0\u20132 tip off the table towards +x"]


def test_a_failing_joint_keeps_its_fields():
    joint = FailingJoint(upper=2, lower="table", tension_n=0.5)
    assert joint.model_dump() == {"upper": 2, "lower": "table", "tension_n": 0.5}


@pytest.mark.parametrize("margins", [[], [3.0, 1.5, 2.0]])
def test_the_least_placement_margin_is_the_smallest_or_none(margins):
    found = Robustness(placement_margin_mm=margins)
    assert found.least_placement_margin_mm == (min(margins) if margins else None)


def test_the_contacts_given_are_the_ones_used(monkeypatch):
    import idfra.robustness as robustness_module

    resolved = _resolved(cuboid(0, 0, 25, (25, 25, 50)), cuboid(17, 0, 62.5, CUBE))
    given = plan_contacts(resolved)
    found: list[int] = []
    contacts = robustness_module.plan_contacts

    def counted(plan_):
        found.append(len(plan_.blocks))
        return contacts(plan_)

    monkeypatch.setattr(robustness_module, "plan_contacts", counted)
    assert joint_failure(resolved, statics=given)[2] == [1]
    assert assess(resolved, None, False, statics=given).moving == [1]
    assert found == []  # neither found them again
    assert joint_failure(resolved)[2] == [1] and found == [2]
