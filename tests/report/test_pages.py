"""Rendering pages: package templates, escaping, and the table-cell filter."""

from __future__ import annotations

import re
from dataclasses import dataclass

import pytest

from idfra.report.pages import _cell, environment


def test_every_template_and_the_vendored_script_ship_with_the_package():
    env = environment()
    assert env.loader is not None
    for name in ("run.html.j2", "bloxnet.html.j2", "experiment.html.j2"):
        source = env.loader.get_source(env, name)[0]
        assert source.startswith('{% extends "base.html.j2" %}\n{% import "macros.html.j2" as m %}')
    macros = env.loader.get_source(env, "macros.html.j2")[0]
    names = re.findall(r"{% macro (\w+)\(", macros)
    assert names == ["yesno", "header", "md_blocks", "table", "viewer"]
    base = env.loader.get_source(env, "base.html.j2")[0]
    assert '<meta http-equiv="Content-Security-Policy" content="{{ csp }}">' in base
    from importlib import resources

    vendor = resources.files("idfra.report").joinpath("vendor")
    assert "OrbitControls" in vendor.joinpath("three-orbit.min.js").read_text(encoding="utf-8")
    assert "MIT License" in vendor.joinpath("LICENSE").read_text(encoding="utf-8")


@pytest.mark.parametrize(
    ("value", "text"),
    [(None, ""), (True, "yes"), (0.123456, "0.1235"), ([1, "a"], "1, a"), ({"a": 1}, '{"a": 1}')],
)
def test_cells_read_as_a_person_would(value, text):
    assert _cell(value) == text


def test_text_from_files_is_escaped():
    @dataclass
    class Page:
        title: str

    html = (
        environment()
        .from_string("<h1>{{ page.title }}</h1>")
        .render(page=Page("<script>alert(1)</script>"))
    )
    assert "<script>" not in html and "&lt;script&gt;" in html


def test_the_package_s_own_files_are_read_as_utf8_text():
    from pathlib import Path

    import idfra.report
    from idfra.report.pages import _package_text

    folder = Path(idfra.report.__file__).parent
    for where, name in (("templates", "style.css"), ("templates", "viewer.js"),
                        ("vendor", "three-orbit.min.js")):  # fmt: skip
        assert _package_text(where, name) == (folder / where / name).read_text(encoding="utf-8")
