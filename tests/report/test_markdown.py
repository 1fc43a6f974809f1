"""The results files' Markdown: tables, headings, paragraphs."""

from __future__ import annotations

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
