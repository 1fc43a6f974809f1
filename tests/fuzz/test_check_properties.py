"""Property: every plan the parser accepts can be checked; `check_plan` returns, never raises.

Plans come from the fuzz strategies with, now and then, a dimension drawn from below the
physical bound (1e-300 mm, 1e-4 mm, ...): the parser refuses those, and whatever it keeps
goes through the statics (many examples) and through the full default check (a few, as it
simulates).
"""

from __future__ import annotations

import copy
from typing import Any

from hypothesis import assume, given, settings
from hypothesis import strategies as st

from idfra.blocks import load_blockset
from idfra.check import PlanCheck, check_plan
from idfra.errors import PlanError
from idfra.plan import AssemblyPlan, parse_plan
from tests.fuzz import strategies as fz

STATICS_FUZZ = settings(fz.FUZZ, max_examples=max(1, fz.FUZZ.max_examples // 5))
FULL_FUZZ = settings(fz.FUZZ, max_examples=max(1, fz.FUZZ.max_examples // 30))
TINY = st.sampled_from([5e-324, 1e-300, 1e-4, 0.5, 0.999])
BLOCKS = load_blockset("giraffe")


@st.composite
def accepted_plan(draw: st.DrawFn) -> AssemblyPlan:
    data: Any = copy.deepcopy(draw(fz.plan_data(max_blocks=4)))
    blocks = data if isinstance(data, list) else data["blocks"]
    for block in blocks:
        if draw(st.integers(min_value=0, max_value=3)) == 0:
            field = draw(st.sampled_from(sorted(block["dimensions"])))
            block["dimensions"][field] = draw(TINY)
    try:
        return parse_plan(data, source="p.json")
    except PlanError:
        assume(False)  # not a plan the parser accepts
        raise


def _assert_checked(plan: AssemblyPlan, result: PlanCheck) -> None:
    report = result.report
    assert isinstance(report.ok, bool)
    assert len(report.blocks) == len(plan.blocks)
    assert [b.index for b in report.blocks] == list(range(len(plan.blocks)))
    if not plan.blocks:
        assert report.equilibrium is None
    if plan.blocks:  # the statics ran on every plan that has blocks
        assert isinstance(report.equilibrium, bool)


@STATICS_FUZZ
@given(accepted_plan())
def test_every_accepted_plan_is_checked_by_the_statics(plan):
    _assert_checked(plan, check_plan(plan, BLOCKS, stability="statics"))


@FULL_FUZZ
@given(accepted_plan())
def test_every_accepted_plan_is_checked_by_the_default_check(plan):
    _assert_checked(plan, check_plan(plan, BLOCKS))


MARGIN_FUZZ = settings(fz.FUZZ, max_examples=max(1, fz.FUZZ.max_examples // 20))


@MARGIN_FUZZ
@given(accepted_plan())
def test_every_accepted_plan_gets_its_margins_and_failing_joints(plan):
    result = check_plan(plan, BLOCKS, stability="statics", margins=True)
    _assert_checked(plan, result)
    report = result.report
    if plan.blocks:
        assert report.tilt_margin_deg is not None
        assert (report.tilt_margin_deg > 0) <= bool(report.equilibrium)  # > 0 only if it stands
        margins = [b.placement_margin_mm for b in report.blocks]
        assert all(m is not None and m >= 0 for m in margins)
        assert report.equilibrium or report.failing_contacts or report.unbalanced_blocks
