"""The design search: a move that repeats a twice-seen failure is not tried."""

from __future__ import annotations

from pathlib import Path

from idfra.agents.offline import OfflineReplanner
from idfra.lessons import LessonStore
from tests.pipeline.test_offline_search import PerfectRobot


def test_a_move_repeating_a_twice_seen_failure_is_not_tried(tmp_path: Path) -> None:
    from idfra.agents.base import Context, IterationRecord
    from idfra.agents.offline.moves import add_part
    from idfra.agents.offline.shapes import shape_spec_for
    from idfra.blocks import load_blockset
    from idfra.check import check_plan
    from idfra.lessons import Evidence, Observation, placements
    from idfra.lessons.patterns import TOPPLED
    from tests.agents.offline.test_moves import minimal

    giraffe = load_blockset("giraffe")
    spec = shape_spec_for("giraffe")
    assert spec is not None
    ears = spec.part("ears")
    assert ears is not None
    plan = minimal()
    ear_moves = add_part(plan, giraffe, spec, ears)
    keys = {placements(m.plan)[i].key for m in ear_moves for i in m.changed}
    store = LessonStore(tmp_path / "l.sqlite")
    for iteration in range(2):
        store.record(
            Observation(f"toppled|{k}", TOPPLED, "an ear toppled", k, (),
                        Evidence("giraffe", "earlier", iteration, 7, "ear", "toppled"))
            for k in keys
        )  # fmt: skip
    record = IterationRecord(
        0, plan, check_plan(plan, giraffe).report, PerfectRobot().build(
            plan, giraffe, seed=0, out_dir=tmp_path / "b", gif=False)
    )  # fmt: skip
    ctx = Context("giraffe", giraffe, tmp_path)
    learned = OfflineReplanner(lessons=store)
    learned.replan(ctx, [record])
    extras = learned.extras_for(1)
    assert extras["skipped_by_lessons"] == len(ear_moves)
    assert extras["move"] is None or not str(extras["move"]["label"]).startswith("add the ears")
    fresh = OfflineReplanner(lessons=LessonStore(tmp_path / "empty.sqlite"))
    fresh.replan(ctx, [record])
    assert fresh.extras_for(1)["skipped_by_lessons"] == 0


def test_a_buildable_move_whose_margin_is_below_the_error_waits_for_a_sturdier_one(
    tmp_path: Path,
) -> None:
    from idfra.agents.base import Context, IterationRecord
    from idfra.agents.offline.search import DesignSearch
    from idfra.agents.offline.shapes import shape_spec_for
    from idfra.blocks import load_blockset
    from idfra.check import check_plan
    from tests.agents.offline.test_moves import minimal

    giraffe = load_blockset("giraffe")
    spec = shape_spec_for("giraffe")
    assert spec is not None
    plan = minimal()
    record = IterationRecord(
        0, plan, check_plan(plan, giraffe).report, PerfectRobot().build(
            plan, giraffe, seed=0, out_dir=tmp_path / "b", gif=False)
    )  # fmt: skip
    strict = DesignSearch()
    error = 25.6  # no block of a giraffe can be misplaced that far: every move is fragile
    found = strict.run(
        Context("giraffe", giraffe, tmp_path, placement_error_mm=error), [record], spec
    )
    fragile = [line for line in strict.log if line.startswith("fragile")]
    assert found.move is not None and len(fragile) == found.checked - found.rejected
    best = max(float(line.split("(")[1].split(" mm")[0]) for line in fragile)
    assert strict.log[-1].endswith(f"placement margin {best:.1f} mm")
    taken = [line.split("margin): ")[1] for line in fragile if f"({best:.1f} mm" in line]
    assert found.move.label in taken
