"""Prompt templates: package data filled strictly, with the block set as planners see it."""

from __future__ import annotations

import json
from importlib.resources import files

import jinja2
import pytest

from idfra.agents.llm.prompts import available_blocks_json, render_prompt
from idfra.blocks import load_blockset
from idfra.config import BUILD_AREA_HALF_MM


def test_the_conventions_state_the_build_area_from_config() -> None:
    bound = f"|x| <= {BUILD_AREA_HALF_MM:g} and |y| <= {BUILD_AREA_HALF_MM:g}"
    assert bound in render_prompt("_conventions")
    for name in ("design_positions", "replan_position"):
        source = (files("idfra") / "prompts" / f"{name}.j2").read_text(encoding="utf-8")
        assert "build_area_half_mm" in source or "_conventions" in source, name


def test_a_missing_value_is_an_error_not_an_empty_string() -> None:
    with pytest.raises(jinja2.UndefinedError):
        render_prompt("select_user")


def test_an_unknown_template_is_not_found() -> None:
    with pytest.raises(jinja2.TemplateNotFound):
        render_prompt("no_such_prompt")


def test_available_blocks_lists_each_type_with_its_count_and_no_keys() -> None:
    blockset = load_blockset("giraffe")
    rows = json.loads(available_blocks_json(blockset))
    assert len(rows) == len(blockset.types)
    assert [row["number_available"] for row in rows] == [t.count for t in blockset.types]
    assert all(set(row) == {"shape", "dimensions", "number_available"} for row in rows)
    assert not any("key" in row for row in rows)
