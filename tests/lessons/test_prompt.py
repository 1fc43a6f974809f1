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
