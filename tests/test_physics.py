from idfra.blocks import load_blockset
from idfra.check import check_plan
from idfra.physics import check_stability, check_stable_in_order
from tests.plans import cuboid, plan

CUBE = (25, 25, 25)


def test_resting_cube_is_stable():
    result = check_stability(plan(cuboid(0, 0, 12.5, CUBE)))
    assert result.stable and result.max_displacement_mm < 1.0


def test_cube_past_its_supports_edge_falls():
    result = check_stability(plan(cuboid(0, 0, 12.5, CUBE), cuboid(17, 0, 37.5, CUBE)))
    assert not result.stable
    assert result.drifts[1].displacement_mm > 10


def test_counterweighted_cantilever_is_stable_but_not_in_order():
    # a beam sticking out over a pillar falls until its counterweight arrives
    blocks = plan(
        cuboid(0, 0, 25, (25, 25, 50)),
        cuboid(30, 0, 62.5, (100, 25, 25)),
        cuboid(-10, 0, 87.5, (25, 25, 25)),
        cuboid(-10, 0, 112.5, (25, 25, 25)),
    )
    assert not check_stable_in_order(blocks, skip_full=False)


def test_check_report_flags_missing_and_unstable():
    giraffe = load_blockset("giraffe")
    result = check_plan(
        plan(cuboid(0, 0, 12.5, CUBE), cuboid(17, 0, 37.5, CUBE), cuboid(60, 60, 5, (33, 33, 10))),
        giraffe,
    ).report
    assert result.missing_blocks == ["33x33x10-cuboid_1"]
    assert result.stable is False and result.stable_in_order is False and not result.ok
    assert result.blocks[2].instance is None
    assert result.blocks[0].instance == "25x25x25-cuboid_1"


def _offset_tower(shift_mm: float):
    return plan(*[cuboid(i * shift_mm, 0, 25 + 50 * i, (25, 25, 50)) for i in range(5)])


def test_statics_alone_reports_the_unbalanced_block():
    giraffe = load_blockset("giraffe")
    report = check_plan(
        plan(cuboid(0, 0, 12.5, CUBE), cuboid(17, 0, 37.5, CUBE)), giraffe, stability="statics"
    ).report
    assert report.equilibrium is False and report.unbalanced_blocks == [1]
    assert report.stable is None and not report.ok
    assert [b.balanced for b in report.blocks] == [True, False]


def test_ok_needs_both_checks_when_they_disagree():
    # statics: forces exist (each shift inside the edge); simulation: the tower creeps over
    tower = _offset_tower(4.4)
    printed = load_blockset("printed")
    statics = check_plan(tower, printed, stability="statics").report
    both = check_plan(tower, printed, stability="both").report
    assert statics.equilibrium is True and statics.ok is True
    assert both.equilibrium is True and both.stable is False and both.ok is False


def test_prefixes_proven_by_statics_are_not_simulated():
    blocks = plan(
        cuboid(0, 0, 25, (25, 25, 50)),
        cuboid(30, 0, 62.5, (100, 25, 25)),
        cuboid(-10, 0, 87.5, (25, 25, 25)),
        cuboid(-10, 0, 112.5, (25, 25, 25)),
    )
    assert check_stable_in_order(blocks, skip_full=False) is False
    assert check_stable_in_order(blocks, skip_full=False, proven=[True] * 4) is True
    assert check_stable_in_order(blocks, skip_full=False, proven=[True, False, True, True]) is False
