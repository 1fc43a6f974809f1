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
    # a beam sticking out over a pillar falls until both counterweights are on it: its centre
    # of mass is 20 mm out, 13 mm with one cube, 8.3 mm (inside the 12.5 mm pillar) with two
    blocks = plan(
        cuboid(0, 0, 25, (25, 25, 50)),
        cuboid(20, 0, 62.5, (100, 25, 25)),
        cuboid(-15, 0, 87.5, (25, 25, 25)),
        cuboid(-15, 0, 112.5, (25, 25, 25)),
    )
    full = check_stability(blocks)
    assert full.stable and full.max_displacement_mm < 1.0
    assert check_stable_in_order(blocks, skip_full=False) is False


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
