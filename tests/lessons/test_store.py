"""The lessons database: patterns counted once per iteration, shared by concurrent writers,
and a corrupt file set aside instead of stopping the run."""

from __future__ import annotations

import multiprocessing
import os
import sqlite3
from pathlib import Path

from idfra.blocks import load_blockset
from idfra.lessons import LessonStore, default_lessons_path, observe, placements
from idfra.lessons.patterns import TOPPLED, Evidence, Observation
from idfra.plan import AssemblyPlan
from tests.agents.builds import outcome


def _block(name: str, dims: tuple, x: float, y: float, yaw: float = 0.0) -> dict:
    return {
        "name": name,
        "shape": "cuboid",
        "dimensions": dict(zip("xyz", dims, strict=True)),
        "position": {"x": x, "y": y},
        "yaw": yaw,
    }


def _column_on_slab() -> AssemblyPlan:
    return AssemblyPlan.model_validate(
        {"blocks": [_block("body", (90, 70, 20), 0, 0), _block("neck", (25, 25, 50), 30, 0)]}
    )


def _observation(key: str, run: str, iteration: int) -> Observation:
    return Observation(
        key, TOPPLED, f"text {key}", key, ("25x25x50-cuboid",),
        Evidence("giraffe", run, iteration, 0, "neck", "toppled"),
    )  # fmt: skip


def test_toppled_column_on_a_slab_is_one_pattern_counted_per_iteration(tmp_path: Path) -> None:
    plan = _column_on_slab()
    giraffe = load_blockset("giraffe")
    fell = outcome(1, "neck", (30, 0, 45), (45, 0, 12.5), turned_rad=1.5)
    store = LessonStore(tmp_path / "l.sqlite")
    for iteration in range(3):
        seen = observe(plan, giraffe, run="r1", iteration=iteration, outcomes=[fell])
        assert [o.kind for o in seen] == [TOPPLED]
        store.record(seen)
    (lesson,) = store.lessons()
    assert lesson.count == 3
    assert "25x25x50 column standing on a 70x90x20 slab toppled" in lesson.text
    assert lesson.placement == placements(plan)[1].key
    assert lesson.placement in store.avoided_placements()
    shown = store.get(lesson.id)
    assert shown is not None and [e.iteration for e in shown.evidence] == [0, 1, 2]


def test_once_seen_pattern_is_not_yet_avoided(tmp_path: Path) -> None:
    store = LessonStore(tmp_path / "l.sqlite")
    store.record([_observation("k", "r", 0), _observation("k", "r", 0)])
    assert store.lessons()[0].count == 1
    assert store.avoided_placements() == set()


def _write_many(path: str, run: str, count: int) -> None:
    with LessonStore(Path(path)) as store:
        for i in range(count):
            store.record(
                [_observation(f"shared {i % 5}", run, i), _observation(f"{run} {i}", run, i)]
            )


def test_two_concurrent_writers_lose_nothing(tmp_path: Path) -> None:
    path = tmp_path / "shared.sqlite"
    LessonStore(path).close()
    context = multiprocessing.get_context("fork")
    writers = [context.Process(target=_write_many, args=(str(path), run, 40)) for run in "ab"]
    for w in writers:
        w.start()
    for w in writers:
        w.join(timeout=120)
        assert w.exitcode == 0
    with LessonStore(path) as store:
        lessons = {lesson.key: lesson.count for lesson in store.lessons()}
        assert sum(lessons.values()) == 160
        assert all(lessons[f"shared {k}"] == 16 for k in range(5))
        with sqlite3.connect(path) as raw:
            assert raw.execute("PRAGMA journal_mode").fetchone()[0] == "wal"
            assert raw.execute("SELECT count(*) FROM evidence").fetchone()[0] == 160


def test_corrupt_database_is_set_aside_with_one_warning(tmp_path: Path) -> None:
    path = tmp_path / "lessons.sqlite"
    path.write_bytes(b"this is not a database at all" * 100)
    warnings: list[str] = []
    store = LessonStore(path, warn=warnings.append)
    assert len(warnings) == 1 and "moved it to lessons.sqlite.corrupt-" in warnings[0]
    assert "\n" not in warnings[0]
    store.record([_observation("k", "r", 0)])
    assert [lesson.count for lesson in store.lessons()] == [1]
    assert len(list(tmp_path.glob("lessons.sqlite.corrupt-*"))) == 1


def test_forget_removes_a_lesson_and_its_evidence(tmp_path: Path) -> None:
    store = LessonStore(tmp_path / "l.sqlite")
    store.record([_observation("a", "r", 0), _observation("b", "r", 0)])
    first = store.lessons()[0]
    assert store.forget(first.id) and not store.forget(first.id)
    assert [lesson.key for lesson in store.lessons()] != [] and store.get(first.id) is None
    assert store.export()["lessons"][0]["key"] in {"a", "b"}


def test_default_path_follows_the_environment(tmp_path: Path) -> None:
    assert default_lessons_path() == Path(os.environ["IDFRA_LESSONS"])
    assert not str(default_lessons_path()).startswith(str(Path.home() / ".idfra"))


def test_evidence_keeps_the_newest_50_and_the_count_every_iteration(tmp_path: Path) -> None:
    store = LessonStore(tmp_path / "l.sqlite")
    for i in range(53):
        assert store.record([_observation("k", "r", i)]) == 1
    (lesson,) = store.lessons()
    shown = store.get(lesson.id)
    assert lesson.count == 53 and shown is not None
    assert [e.iteration for e in shown.evidence] == list(range(3, 53))
    assert store.record([]) == 0


def test_avoided_placements_are_placement_kinds_seen_at_least_twice(tmp_path: Path) -> None:
    store = LessonStore(tmp_path / "l.sqlite")
    missing = Observation("missing|x", "missing", "t", "p-missing", (),
                          Evidence("giraffe", "r", 0, 0, "b", "missing"))  # fmt: skip
    for i in range(3):
        store.record([_observation("thrice", "r", i), missing])
    store.record([_observation("twice", "r", 0)])
    store.record([_observation("twice", "r", 1)])
    store.record([_observation("once", "r", 0)])
    assert store.avoided_placements() == {"thrice", "twice"}
    assert store.avoided_placements(min_count=3) == {"thrice"}
    assert [(x.key, x.count) for x in store.lessons()] == [
        ("thrice", 3), ("missing|x", 3), ("twice", 2), ("once", 1),
    ]  # fmt: skip


def test_export_and_forget_all_name_every_lesson(tmp_path: Path) -> None:
    store = LessonStore(tmp_path / "l.sqlite")
    store.record([_observation("a", "r", 4)])
    exported = store.export()
    assert exported["path"] == str(tmp_path / "l.sqlite") and exported["schema_version"] == 1
    (lesson,) = exported["lessons"]
    assert lesson["key"] == "a" and lesson["block_types"] == ["25x25x50-cuboid"]
    assert lesson["blocksets"] == ["giraffe"] and lesson["count"] == 1
    (proof,) = lesson["evidence"]
    assert {k: v for k, v in proof.items() if k != "seen"} == {
        "blockset": "giraffe", "run": "r", "iteration": 4, "block": 0, "block_name": "neck",
        "event": "toppled",
    }  # fmt: skip
    store.record([_observation("b", "r", 0)])
    assert store.forget_all() == 2 and store.lessons() == []


def test_a_database_of_a_newer_schema_is_set_aside(tmp_path: Path) -> None:
    path = tmp_path / "l.sqlite"
    with sqlite3.connect(path) as raw:
        raw.execute("PRAGMA user_version=7")
    warnings: list[str] = []
    LessonStore(path, warn=warnings.append).close()
    assert len(warnings) == 1 and "schema version 7, expected 1" in warnings[0]
