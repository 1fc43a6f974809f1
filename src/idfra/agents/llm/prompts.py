"""Prompt templates (``idfra/prompts/*.j2``, package data) and the facts they are filled with."""

from __future__ import annotations

import json
from functools import cache
from importlib import resources
from typing import Any

import jinja2

from idfra.agents.llm.history import number
from idfra.blocks import BlockSet
from idfra.config import BUILD_AREA_HALF_MM

PROMPTS_PACKAGE = "idfra"
PROMPTS_DIR = "prompts"


def _load(name: str) -> str:
    source = resources.files(PROMPTS_PACKAGE).joinpath(PROMPTS_DIR, name)
    if not source.is_file():
        raise jinja2.TemplateNotFound(name)
    return source.read_text(encoding="utf-8")


@cache
def _environment() -> jinja2.Environment:
    return jinja2.Environment(
        loader=jinja2.FunctionLoader(_load),
        undefined=jinja2.StrictUndefined,
        trim_blocks=True,
        lstrip_blocks=True,
        keep_trailing_newline=True,  # an included part ends its own line
        autoescape=False,  # plain text for a model, not HTML
    )


def render_prompt(name: str, **values: Any) -> str:
    """Fill the template ``prompts/<name>.j2``; every template also knows the build area."""
    template = _environment().get_template(f"{name}.j2")
    return template.render(build_area_half_mm=f"{BUILD_AREA_HALF_MM:g}", **values).strip()


def available_blocks_json(blockset: BlockSet) -> str:
    """The block set as planners see it: shape, dimensions and count per type (no keys)."""
    rows = []
    for block_type in blockset.types:
        item = block_type.describe()
        item["dimensions"] = {k: number(v) for k, v in item["dimensions"].items()}
        rows.append("  " + json.dumps(item))
    return "[\n" + ",\n".join(rows) + "\n]"
