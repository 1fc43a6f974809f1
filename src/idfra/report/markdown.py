"""The little Markdown the results files use: pipe tables, headings and paragraphs.

What reaches the page is plain text: ``**strong**`` (or ``__strong__``) cells are kept as
text with their emphasis noted, and the markers themselves, with backticks, are dropped.
"""

from __future__ import annotations

import re
from dataclasses import dataclass, field

from idfra.errors import InputError

_STRONG = re.compile(r"^(\*\*|__)(.+)\1$")
_MARKERS = re.compile(r"\*\*|__|`")


@dataclass
class Table:
    header: list[str]
    rows: list[list[str]] = field(default_factory=list)
    strong: set[tuple[int, int]] = field(default_factory=set)  # (row, column) in bold


def plain(text: str) -> str:
    """``text`` without Markdown's emphasis and code markers."""
    return _MARKERS.sub("", text).strip()


def _table(rows: list[list[str]]) -> Table:
    strong = {
        (r, c)
        for r, row in enumerate(rows[1:])
        for c, cell in enumerate(row)
        if _STRONG.match(cell)
    }
    clean = [[plain(cell) for cell in row] for row in rows]
    return Table(header=clean[0], rows=clean[1:], strong=strong)


@dataclass
class Block:
    """One piece of a Markdown document: a heading, a paragraph or a table."""

    kind: str  # "heading" | "paragraph" | "table"
    text: str = ""
    table: Table | None = None


def _cells(line: str) -> list[str]:
    return [cell.strip() for cell in line.strip().strip("|").split("|")]


def _is_rule(line: str) -> bool:
    cells = _cells(line)
    return bool(cells) and all(c and set(c) <= set(":- ") for c in cells)


def parse_markdown(text: str, *, source: str = "markdown") -> list[Block]:
    """Headings, paragraphs and pipe tables, in order; anything else reads as a paragraph.

    Raises:
        InputError: a table with no header row (only rules), naming ``source`` and the line.
    """
    blocks: list[Block] = []
    lines = text.splitlines()
    i = 0
    while i < len(lines):
        line = lines[i].strip()
        if not line:
            i += 1
        elif line.startswith("#"):
            blocks.append(Block("heading", plain(line.lstrip("#"))))
            i += 1
        elif line.startswith("|"):
            first = i + 1
            rows = []
            while i < len(lines) and lines[i].strip().startswith("|"):
                if not _is_rule(lines[i]):
                    rows.append(_cells(lines[i]))
                i += 1
            if not rows:
                raise InputError(f"{source}: line {first}: a table with no header row")
            blocks.append(Block("table", table=_table(rows)))
        else:
            paragraph = []
            while i < len(lines) and lines[i].strip() and lines[i].strip()[0] not in "#|":
                paragraph.append(lines[i].strip())
                i += 1
            blocks.append(Block("paragraph", plain(" ".join(paragraph))))
    return blocks
