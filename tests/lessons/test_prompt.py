"""The lessons a planner's prompt carries: the most relevant first, under a token budget."""

from __future__ import annotations

from pathlib import Path

from idfra.blocks import load_blockset
from idfra.lessons import LessonStore, lessons_text
from tests.lessons.test_store import _observation


def test_prompt_text_keeps_most_relevant_lessons_under_budget(tmp_path: Path) -> None:
    giraffe = load_blockset("giraffe")
    store = LessonStore(tmp_path / "l.sqlite")
    for i in range(40):
        store.record([_observation(f"lesson number {i} " + "x" * 40, "r", i)] * 1)
    store.record([_observation("lesson number 7 " + "x" * 40, "r", 99)])
    text = lessons_text(store.lessons(), giraffe, budget_tokens=60)
    assert 0 < len(text) / 4 <= 60
    assert text.splitlines()[1].startswith("- (2x) text lesson number 7 ")
    assert lessons_text(store.lessons(), load_blockset("burger")) == ""


def _lesson(key: str, *, count: int, last_seen: float, sets: tuple, types: tuple, id: int = 1):
    from idfra.lessons.store import Lesson

    return Lesson(id=id, key=key, kind="toppled", text=f"text {key}", placement=key,
                  block_types=types, count=count, first_seen=0.0, last_seen=last_seen,
                  blocksets=sets)  # fmt: skip


GIRAFFE_CUBE = "25x25x25-cuboid"


def test_relevance_is_2_for_the_same_set_and_1_more_for_a_type_it_has() -> None:
    from idfra.lessons.prompt import relevance

    giraffe = load_blockset("giraffe")
    cases = [
        (("giraffe",), (GIRAFFE_CUBE,), 3),
        (("giraffe",), ("1x2x3-cuboid",), 2),
        (("house",), (GIRAFFE_CUBE,), 1),
        (("house",), ("1x2x3-cuboid",), 0),
    ]
    got = [relevance(_lesson("k", count=1, last_seen=0, sets=s, types=t), giraffe)
           for s, t, _ in cases]  # fmt: skip
    assert got == [expected for _, _, expected in cases]


def test_the_most_relevant_then_most_often_then_most_recently_seen_come_first() -> None:
    from idfra.lessons.prompt import relevant_lessons

    giraffe = load_blockset("giraffe")
    lessons = [
        _lesson("other set, often", count=9, last_seen=5, sets=("house",), types=(GIRAFFE_CUBE,),
                id=1),
        _lesson("same set, once", count=1, last_seen=9, sets=("giraffe",), types=(), id=2),
        _lesson("same set, twice, old", count=2, last_seen=1, sets=("giraffe",), types=(), id=3),
        _lesson("same set, twice, new", count=2, last_seen=2, sets=("giraffe",), types=(), id=4),
        _lesson("same set and type", count=1, last_seen=0, sets=("giraffe",),
                types=(GIRAFFE_CUBE,), id=5),
        _lesson("unrelated", count=50, last_seen=50, sets=("house",), types=(), id=6),
        _lesson("same set, twice, new, later id", count=2, last_seen=2, sets=("giraffe",),
                types=(), id=7),
    ]  # fmt: skip
    assert [lesson.key for lesson in relevant_lessons(lessons, giraffe)] == [
        "same set and type",
        "same set, twice, new",
        "same set, twice, new, later id",
        "same set, twice, old",
        "same set, once",
        "other set, often",
    ]


def test_the_text_is_the_heading_and_one_counted_line_per_lesson_within_the_budget() -> None:
    from idfra.lessons.prompt import LESSONS_HEADING, estimate_tokens

    giraffe = load_blockset("giraffe")
    a = _lesson("a", count=3, last_seen=2, sets=("giraffe",), types=(), id=1)
    b = _lesson("b", count=1, last_seen=1, sets=("giraffe",), types=(), id=2)
    full = "\n".join([LESSONS_HEADING, "- (3x) text a", "- (1x) text b"])
    assert lessons_text([b, a], giraffe) == full
    assert estimate_tokens("abcd") == 1 and estimate_tokens("abcde") == 2
    assert lessons_text([b, a], giraffe, budget_tokens=estimate_tokens(full)) == full
    one_line = "\n".join([LESSONS_HEADING, "- (3x) text a"])
    assert lessons_text([b, a], giraffe, budget_tokens=estimate_tokens(full) - 1) == one_line
    assert lessons_text([b, a], giraffe, budget_tokens=estimate_tokens(LESSONS_HEADING)) == ""
