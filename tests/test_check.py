"""check_plan with the stability checks it is asked for: statics, simulation, both."""

from idfra.blocks import load_blockset
from idfra.check import check_plan
from tests.plans import cuboid, plan

CUBE = (25, 25, 25)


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
