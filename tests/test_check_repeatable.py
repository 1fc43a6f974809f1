"""``idfra check`` reports the same plan byte for byte, whatever was checked before it in
the process (the stability worlds come from a pool of reset clients)."""

import json

from idfra.blocks import load_blockset
from idfra.check import check_plan
from idfra.geometry import resolve_heights
from tests.plans import cuboid, plan

PRINTED = load_blockset("printed")
CUBE = (25, 25, 25)

STANDS = plan(cuboid(0, 0, 12.5, CUBE), cuboid(3, 0, 37.5, CUBE), cuboid(50, 0, 12.5, CUBE))
FALLS = plan(cuboid(0, 0, 25, (25, 25, 50)), cuboid(17, 0, 62.5, CUBE))
BRIDGE = plan(cuboid(0, 0, 12.5, CUBE), cuboid(17, 0, 37.5, CUBE), cuboid(36, 0, 12.5, CUBE))


def _json(blocks, **options) -> str:
    report = check_plan(resolve_heights(blocks), PRINTED, stability="both", **options).report
    return json.dumps(report.json_object(), sort_keys=True)


def test_a_plan_checked_again_after_others_reports_the_same_bytes():
    first = {
        name: _json(p) for name, p in (("stands", STANDS), ("falls", FALLS), ("bridge", BRIDGE))
    }
    # each again, after the others, after a verdict-only check and after itself
    for name, blocks in (("bridge", BRIDGE), ("falls", FALLS), ("stands", STANDS)):
        _json(FALLS, settle_falls=False)
        assert _json(blocks) == first[name]
        assert _json(blocks) == first[name]
    assert len(set(first.values())) == 3
