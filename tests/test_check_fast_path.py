"""``check_plan`` (both) takes shortcuts: a closed-form proof of stacks, a brief simulation
for plans proven far from tipping. Its verdicts must be those of the full checks."""

import pytest

from idfra import statics
from idfra.blocks import load_blockset
from idfra.check import BRIEF_PHYSICS, check_plan
from idfra.config import PROVEN_MARGIN_MM, PROVEN_SETTLE_SECONDS
from idfra.geometry import resolve_heights
from idfra.physics import check_stability, check_stable_in_order
from idfra.stack_proof import prefix_statics, prove_stack
from idfra.statics import prefix_equilibria
from tests.plans import cuboid, cylinder, plan

PRINTED = load_blockset("printed")
CUBE = (25, 25, 25)


def _tower(n: int, shift_mm: float, height: float = 50.0):
    """n 25 mm wide blocks, each ``shift_mm`` further out: the joint above the first carries
    n - 1 blocks whose centre is n / 2 shifts out, 12.5 - n s / 2 from its edge."""
    return plan(
        *[cuboid(i * shift_mm, 0, height / 2 + height * i, (25, 25, height)) for i in range(n)]
    )


PLANS = {
    # far inside, just above and just below the margin of the brief simulation
    "tower5 s=1": _tower(5, 1.0),
    "tower5 margin 2.25": _tower(5, 4.1),
    "tower5 margin 1.75": _tower(5, 4.3),
    # near the boundary on both sides: the full simulation decides
    "tower5 margin 0.25": _tower(5, 4.9),
    "tower5 past it": _tower(5, 5.2),
    "tower10 margin 2.05": _tower(10, 2.09, height=25.0),
    "cylinder on cube, 2.5 from the edge": plan(
        cuboid(0, 0, 12.5, (25, 25, 25)), cylinder(10.0, 0, 45, 20, 40)
    ),
    "cylinder on cube, 0.3 from the edge": plan(
        cuboid(0, 0, 12.5, (25, 25, 25)), cylinder(12.2, 0, 45, 20, 40)
    ),
    "cantilever, stands only when complete": plan(
        cuboid(0, 0, 25, (25, 25, 50)),
        cuboid(20, 0, 62.5, (100, 25, 25)),
        cuboid(-15, 0, 87.5, (25, 25, 25)),
        cuboid(-15, 0, 112.5, (25, 25, 25)),
    ),
}


@pytest.mark.parametrize("settle_falls", [True, False])
@pytest.mark.parametrize("name", list(PLANS))
def test_the_fast_check_gives_the_full_checks_verdicts(name, settle_falls):
    blocks = resolve_heights(PLANS[name])
    report = check_plan(blocks, PRINTED, stability="both", settle_falls=settle_falls).report
    lp = prefix_equilibria(blocks)
    full = check_stability(blocks)
    assert report.equilibrium is lp[-1].equilibrium
    assert report.equilibrium_in_order is all(p.equilibrium for p in lp)
    assert report.stable is full.stable
    in_order = full.stable and check_stable_in_order(blocks, proven=[p.equilibrium for p in lp])
    assert report.stable_in_order is in_order
    assert not any(b.errors for b in report.blocks)
    allocated = not report.missing_blocks
    assert report.ok is (full.stable and lp[-1].equilibrium and allocated)


def test_the_plans_straddle_the_brief_simulations_margin():
    margins = {name: prove_stack(resolve_heights(p)).least_margin_mm for name, p in PLANS.items()}
    assert margins["tower5 margin 2.25"] == pytest.approx(2.25)
    assert margins["tower5 margin 1.75"] == pytest.approx(1.75)
    assert margins["tower5 margin 0.25"] == pytest.approx(0.25)
    assert margins["tower5 past it"] is None
    assert margins["tower10 margin 2.05"] == pytest.approx(2.05)
    assert margins["cantilever, stands only when complete"] is None  # a prefix tips
    above = [n for n, m in margins.items() if m is not None and m >= PROVEN_MARGIN_MM]
    assert len(above) == 4


def test_a_brief_run_is_what_a_proven_plan_reports():
    # a tower proven far from tipping: its drifts are the brief run's, not the full one's
    tower = resolve_heights(_tower(5, 1.0))
    report = check_plan(tower, PRINTED, stability="both").report
    brief = check_stability(tower, BRIEF_PHYSICS, max_seconds=PROVEN_SETTLE_SECONDS)
    full = check_stability(tower)
    assert report.ok and report.stable_in_order
    assert brief.sim_seconds == pytest.approx(PROVEN_SETTLE_SECONDS, abs=0.01)
    assert full.sim_seconds > 4 * brief.sim_seconds
    assert report.max_displacement_mm == round(brief.max_displacement_mm, 3)
    assert [b.displacement_mm for b in report.blocks] == [
        round(d.displacement_mm, 3) for d in brief.drifts
    ]
    # the brief run's solver stops short of the full model's convergence: a little more drift
    assert [b.displacement_mm for b in report.blocks] == [0.019, 0.042, 0.072, 0.115, 0.157]
    calibrated = check_stability(tower, max_seconds=PROVEN_SETTLE_SECONDS)
    assert [round(d.displacement_mm, 3) for d in calibrated.drifts] == [
        0.016,
        0.035,
        0.057,
        0.085,
        0.112,
    ]


def test_a_check_that_needs_only_the_verdict_stops_a_fall_where_it_starts():
    tower = resolve_heights(_tower(5, 5.2))
    settled = check_plan(tower, PRINTED, stability="both").report
    verdict = check_plan(tower, PRINTED, stability="both", settle_falls=False).report
    assert settled.stable is verdict.stable is False
    assert settled.stable_in_order is verdict.stable_in_order is False
    # the fall finished: the top block came to rest far from its place
    assert settled.max_displacement_mm is not None and settled.max_displacement_mm > 50.0
    # stopped as the first blocks left tolerance: moved or turned just past it
    moved = [b for b in verdict.blocks if b.left_its_place]
    assert moved and all(b.displacement_mm is not None for b in verdict.blocks)
    assert verdict.max_displacement_mm is not None and verdict.max_displacement_mm < 10.0


def test_the_lp_runs_only_on_the_prefixes_the_stack_proof_misses(equilibrium_solves):
    solved = equilibrium_solves
    # a cube 0.5 mm past its post's edge (prefix 2 shown to tip), then a cube on the table
    # (prefix 3 tips too, but the whole plan goes to the LP, which names the blocks it cannot
    # balance); a proven plan solves no LP at all
    falling = resolve_heights(
        plan(cuboid(0, 0, 25, (25, 25, 50)), cuboid(13, 0, 62.5, CUBE), cuboid(60, 0, 12.5, CUBE))
    )
    prefixes, proof = prefix_statics(falling)
    assert proof.margins_mm[0] is not None and proof.margins_mm[1:] == [None, None]
    assert proof.tips == [False, True, True]
    assert solved == [3]
    assert prefixes[1].unbalanced == [] and prefixes[2].unbalanced == [1]
    assert [p.equilibrium for p in prefixes] == [True, False, False]
    assert [p.equilibrium for p in prefixes] == [p.equilibrium for p in prefix_equilibria(falling)]
    solved.clear()
    prefixes, _ = prefix_statics(resolve_heights(_tower(5, 1.0)))
    assert solved == [] and all(p.equilibrium for p in prefixes)


def test_a_falling_plan_finds_its_contacts_once_and_its_order_search_reuses_the_prefixes(
    monkeypatch,
):
    import idfra.reach as reach_module
    import idfra.stack_proof as proof_module

    found: list[int] = []
    searched: list[list[int]] = []
    plan_contacts = proof_module.plan_contacts
    stands = reach_module._stands

    def counted_contacts(blocks, params=statics.PHYSICS):
        found.append(len(blocks.blocks))
        return plan_contacts(blocks, params)

    def counted_stands(plan_, members):
        searched.append(sorted(members))
        return stands(plan_, members)

    monkeypatch.setattr(proof_module, "plan_contacts", counted_contacts)
    monkeypatch.setattr(statics, "plan_contacts", counted_contacts)
    monkeypatch.setattr(reach_module, "_stands", counted_stands)
    # a cube 17 mm out on its post, then the post it bridges to under it: the first two
    # prefixes stand, the third tips, the whole stands; the last post is unreachable
    bridged = resolve_heights(
        plan(
            cuboid(0, 0, 12.5, CUBE),
            cuboid(0, 0, 37.5, CUBE),
            cuboid(17, 0, 62.5, CUBE),
            cuboid(36, 0, 25, (25, 25, 50)),
        )
    )
    report = check_plan(bridged, PRINTED, stability="both").report
    assert report.unreachable == [3] and report.suggested_order == [0, 1, 3, 2]
    assert report.equilibrium is True and report.equilibrium_in_order is False
    # the statics' contacts of the plan, then of the one set that is not a prefix, the only
    # set the order search had to solve
    assert found == [4, 3]
    assert searched == [[0, 1, 3]]
    found.clear()
    # a falling plan: the joints that open are found on the same contacts
    falling = resolve_heights(plan(cuboid(0, 0, 25, (25, 25, 50)), cuboid(13, 0, 62.5, CUBE)))
    report = check_plan(falling, PRINTED, stability="both").report
    assert report.equilibrium is False and report.failing_contacts
    assert found == [2]


def test_a_stack_that_tips_as_a_whole_is_judged_without_an_equilibrium_lp(equilibrium_solves):
    solved = equilibrium_solves
    # the top cube 4.5 mm past its post's edge: the proof shows the stack tips, the joint
    # analysis names what moves, so no equilibrium LP is solved at all
    tipping = resolve_heights(plan(cuboid(0, 0, 25, (25, 25, 50)), cuboid(17, 0, 62.5, CUBE)))
    report = check_plan(tipping, PRINTED, stability="both", settle_falls=False).report
    assert solved == []
    assert report.equilibrium is False and report.equilibrium_in_order is False
    assert report.unbalanced_blocks == [1]
    assert [(j.upper, j.lower) for j in report.failing_contacts] == [(1, 0)]
    assert [b.balanced for b in report.blocks] == [True, False]
    # the statics of the plan alone still put the whole plan to the LP
    prefixes, proof = prefix_statics(tipping)
    assert proof.tips == [False, True] and solved == [2]
    assert prefixes[1].unbalanced == [1]
