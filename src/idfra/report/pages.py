"""Rendering report pages with the package's jinja2 templates and vendored JavaScript.

The page's Content-Security-Policy names the SHA-256 of each script and of the stylesheet
it embeds, all of them the package's own files: no inline event handler, ``javascript:``
link or injected element can run, and a page without the 3-D viewer gets
``script-src 'none'``.
"""

from __future__ import annotations

import base64
import hashlib
import json
from datetime import UTC, datetime
from functools import cache
from importlib import metadata, resources
from typing import Any

import jinja2
from markupsafe import Markup

from idfra.report.experiment import method_name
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
    env.globals["method_name"] = method_name
    return env


@cache
def _css() -> str:
    return _package_text(TEMPLATES, "style.css")


@cache
def _viewer_scripts() -> tuple[str, ...]:
    """The 3-D viewer's scripts, in load order: three.js, then the viewer."""
    return (_package_text(VENDOR, THREE_JS), _package_text(TEMPLATES, "viewer.js"))


def source_hash(text: str) -> str:
    """A CSP source expression for an inline element whose content is ``text``."""
    digest = hashlib.sha256(text.encode("utf-8")).digest()
    return f"'sha256-{base64.b64encode(digest).decode('ascii')}'"


def content_security_policy(scripts: tuple[str, ...], css: str) -> str:
    """The policy of a page embedding exactly ``scripts`` and the stylesheet ``css``."""
    script_src = " ".join(source_hash(s) for s in scripts) if scripts else "'none'"
    return (
        "default-src 'none'; img-src data: file: 'self'; "
        f"script-src {script_src}; style-src {source_hash(css)}; "
        "base-uri 'none'; form-action 'none'"
    )


def _version() -> str:
    try:
        return metadata.version("idfra")
    except metadata.PackageNotFoundError:
        return "dev"


def render_page(template: str, page: Any) -> str:
    """The HTML of ``page`` through ``template`` (a file in the package's templates).

    A page with scenes gets the 3-D viewer's scripts; every other page gets none.
    """
    scripts = _viewer_scripts() if getattr(page, "scenes", None) else ()
    css = _css()
    return (
        environment()
        .get_template(template)
        .render(
            page=page,
            version=_version(),
            generated=datetime.now(UTC).strftime("%Y-%m-%d %H:%M UTC"),
            # trusted package files, inlined verbatim into <style> and <script>
            css=Markup(css),
            scripts=[Markup(s) for s in scripts],
            csp=content_security_policy(scripts, css),
        )
    )
