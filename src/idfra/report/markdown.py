"""The little Markdown the results files use: pipe tables, headings and paragraphs."""

from __future__ import annotations

from dataclasses import dataclass, field


@dataclass
class Table:
    header: list[str]
    rows: list[list[str]] = field(default_factory=list)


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


def parse_markdown(text: str) -> list[Block]:
    """Headings, paragraphs and pipe tables, in order; anything else reads as a paragraph."""
    blocks: list[Block] = []
    lines = text.splitlines()
    i = 0
    while i < len(lines):
        line = lines[i].strip()
        if not line:
            i += 1
        elif line.startswith("#"):
            blocks.append(Block("heading", line.lstrip("#").strip()))
            i += 1
        elif line.startswith("|"):
            rows = []
            while i < len(lines) and lines[i].strip().startswith("|"):
                if not _is_rule(lines[i]):
                    rows.append(_cells(lines[i]))
                i += 1
            blocks.append(Block("table", table=Table(header=rows[0], rows=rows[1:])))
        else:
            paragraph = []
            while i < len(lines) and lines[i].strip() and lines[i].strip()[0] not in "#|":
                paragraph.append(lines[i].strip())
                i += 1
            blocks.append(Block("paragraph", " ".join(paragraph)))
    return blocks
