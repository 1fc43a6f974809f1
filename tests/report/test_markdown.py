"""The results files' Markdown: tables, headings, paragraphs."""

from __future__ import annotations

import pytest

from idfra.errors import InputError
from idfra.report.markdown import parse_markdown


def test_tables_headings_and_paragraphs_in_order():
    blocks = parse_markdown(
        "# Table I\n\n| Method | N |\n|:---|---:|\n| IDfRA | 5 |\n| Blox-Net | 10 |\n\n"
        "Not assessed: no model\nwas configured.\n"
    )
    assert [b.kind for b in blocks] == ["heading", "table", "paragraph"]
    assert blocks[0].text == "Table I"
    assert blocks[1].table is not None
    assert blocks[1].table.header == ["Method", "N"]
    assert blocks[1].table.rows == [["IDfRA", "5"], ["Blox-Net", "10"]]
    assert blocks[2].text == "Not assessed: no model was configured."


def test_empty_text_has_no_blocks():
    assert parse_markdown("\n\n") == []


def test_strong_cells_are_noted_by_row_and_column_and_their_markers_dropped():
    (block,) = parse_markdown(
        "| **Method** | `N` |\n| --- | --- |\n| IDfRA | **5** |\n| __Blox-Net__ | 10 |\n"
    )
    assert block.kind == "table" and block.table is not None
    assert block.table.header == ["Method", "N"]
    assert block.table.rows == [["IDfRA", "5"], ["Blox-Net", "10"]]
    assert block.table.strong == {(0, 1), (1, 0)}  # rows counted under the header


def test_headings_and_paragraphs_lose_their_markers_and_end_at_a_table_or_heading():
    blocks = parse_markdown(
        "## Fig. **5**\nfirst `line`\n  second line  \n| a |\n|:-:|\n| b |\n"
        "after the table\n# next\nlast\n"
    )
    assert [(b.kind, b.text) for b in blocks] == [
        ("heading", "Fig. 5"),
        ("paragraph", "first line second line"),
        ("table", ""),
        ("paragraph", "after the table"),
        ("heading", "next"),
        ("paragraph", "last"),
    ]
    table = blocks[2].table
    assert table is not None and (table.header, table.rows, table.strong) == (["a"], [["b"]], set())


def test_a_row_with_an_empty_cell_or_text_is_no_rule():
    (block,) = parse_markdown("| a | b |\n| - | |\n| x | -:- |\n")
    assert block.table is not None
    assert block.table.header == ["a", "b"]
    assert block.table.rows == [["-", ""], ["x", "-:-"]]


def test_a_table_of_only_rules_is_bad_input_naming_the_source_and_line():
    with pytest.raises(InputError, match=r"^table1\.md: line 3: a table with no header row$"):
        parse_markdown("# T\n\n|---|---|\n| :-: | --- |\n", source="table1.md")
    with pytest.raises(InputError, match=r"^markdown: line 1: "):
        parse_markdown("|---|\n")


def test_cells_next_to_the_pipes_and_rules_with_spaces():
    (block,) = parse_markdown("|X|Y|\n| : - : |---|\n|Xa|bX|\n| X | - |\n")
    assert block.table is not None
    assert block.table.header == ["X", "Y"]
    assert block.table.rows == [["Xa", "bX"], ["X", "-"]]


def test_a_heading_keeps_a_capital_x_after_its_hashes():
    assert [b.text for b in parse_markdown("#Xenon\n### X marks\n")] == ["Xenon", "X marks"]
