"""Which lessons a planner sees, and how: the most relevant first, under a token budget.

Relevant means seen with the same block set or involving block types the set has; among
those, the ones seen most often and most recently come first. Paper §V names such a
module ("common mistakes to avoid") as the missing piece of the loop.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

from idfra.blocks import BlockSet
from idfra.lessons.patterns import type_label
from idfra.lessons.store import Lesson

# the lessons part of a prompt stays within this many tokens
LESSONS_TOKEN_BUDGET = 300
# a rough count for English text and numbers (no tokenizer is shipped)
CHARS_PER_TOKEN = 4.0
LESSONS_HEADING = (
    "Common mistakes to avoid (seen in earlier builds with these blocks; "
    "the count says in how many iterations):"
)


def estimate_tokens(text: str) -> int:
    return math.ceil(len(text) / CHARS_PER_TOKEN)


def relevance(lesson: Lesson, blockset: BlockSet) -> int:
    """2 for the same block set, 1 more when it involves a type of the set, else 0."""
    labels = {type_label(t.extents_mm, t.shape) for t in blockset.types}
    score = 2 if blockset.name in lesson.blocksets else 0
    if labels.intersection(lesson.block_types):
        score += 1
    return score


def relevant_lessons(lessons: Sequence[Lesson], blockset: BlockSet) -> list[Lesson]:
    ranked = [(relevance(lesson, blockset), lesson) for lesson in lessons]
    ranked = [(r, lesson) for r, lesson in ranked if r > 0]
    ranked.sort(key=lambda item: (-item[0], -item[1].count, -item[1].last_seen, item[1].id))
    return [lesson for _, lesson in ranked]


def lessons_text(
    lessons: Sequence[Lesson], blockset: BlockSet, budget_tokens: int = LESSONS_TOKEN_BUDGET
) -> str:
    """The prompt section: heading and one line per lesson, most relevant first, with no
    line that would take it past ``budget_tokens``; empty when none is relevant."""
    lines = [LESSONS_HEADING]
    for lesson in relevant_lessons(lessons, blockset):
        line = f"- ({lesson.count}x) {lesson.text}"
        if estimate_tokens("\n".join([*lines, line])) > budget_tokens:
            break
        lines.append(line)
    return "\n".join(lines) if len(lines) > 1 else ""
