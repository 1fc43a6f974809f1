"""Lessons that persist across runs: failure patterns in one shared SQLite file.

Public API:
    LessonStore(path)                       open (or create) the database; record, read, forget
    default_lessons_path()                  $IDFRA_LESSONS, else ~/.idfra/lessons.sqlite
    observe(plan, blockset, run=, iteration=, ...) -> [Observation]   one iteration's patterns
    placements(plan) -> [Placement]         each block's placement pattern (what moves repeat)
    lessons_text(lessons, blockset)         the prompt section, under a token budget
"""

from __future__ import annotations

from idfra.config import LESSONS_ENV
from idfra.lessons.patterns import Evidence, Observation, Placement, observe, placements
from idfra.lessons.prompt import LESSONS_TOKEN_BUDGET, lessons_text, relevant_lessons
from idfra.lessons.store import (
    AVOID_MIN_COUNT,
    Lesson,
    LessonStore,
    default_lessons_path,
)

__all__ = [
    "AVOID_MIN_COUNT",
    "LESSONS_ENV",
    "LESSONS_TOKEN_BUDGET",
    "Evidence",
    "Lesson",
    "LessonStore",
    "Observation",
    "Placement",
    "default_lessons_path",
    "lessons_text",
    "observe",
    "placements",
    "relevant_lessons",
]
