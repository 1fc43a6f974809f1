"""Rendering report pages with the package's jinja2 templates and vendored JavaScript."""

from __future__ import annotations

import json
from datetime import UTC, datetime
from functools import cache
from importlib import metadata, resources
from typing import Any

import jinja2
from markupsafe import Markup

from idfra.report.run import money

TEMPLATES = "templates"
VENDOR = "vendor"
THREE_JS = "three-orbit.min.js"


def _cell(value: Any) -> str:
    """A table cell: numbers rounded, lists joined, nested values as compact JSON."""
    if value is None:
        return ""
    if isinstance(value, bool):
        return "yes" if value else "no"
    if isinstance(value, float):
        return f"{value:.4g}"
    if isinstance(value, list) and all(isinstance(v, str | int | float) for v in value):
        return ", ".join(_cell(v) for v in value)
    if isinstance(value, dict | list):
        return json.dumps(value, ensure_ascii=False)
    return str(value)


def _package_text(folder: str, name: str) -> str:
    return resources.files("idfra.report").joinpath(folder, name).read_text(encoding="utf-8")


@cache
def environment() -> jinja2.Environment:
    env = jinja2.Environment(
        loader=jinja2.PackageLoader("idfra.report", TEMPLATES),
        autoescape=True,
        undefined=jinja2.StrictUndefined,
        trim_blocks=False,
        lstrip_blocks=False,
    )
    env.filters["cell"] = _cell
    env.filters["money"] = money
    return env


@cache
def _assets() -> dict[str, Markup]:
    # trusted package files, inlined verbatim into <style> and <script>
    return {
        "css": Markup(_package_text(TEMPLATES, "style.css")),
        "viewer_js": Markup(_package_text(TEMPLATES, "viewer.js")),
        "three_js": Markup(_package_text(VENDOR, THREE_JS)),
    }


def _version() -> str:
    try:
        return metadata.version("idfra")
    except metadata.PackageNotFoundError:
        return "dev"


def render_page(template: str, page: Any) -> str:
    """The HTML of ``page`` through ``template`` (a file in the package's templates)."""
    return (
        environment()
        .get_template(template)
        .render(
            page=page,
            version=_version(),
            generated=datetime.now(UTC).strftime("%Y-%m-%d %H:%M UTC"),
            **_assets(),
        )
    )
