"""`idfra render`: a plan in its planned colours, as a PNG."""

from __future__ import annotations

from enum import StrEnum
from pathlib import Path
from typing import Annotated

import typer

from idfra.cli.app import PlanArgument, app, stderr


class View(StrEnum):
    """The cameras a plan can be rendered from."""

    iso = "iso"
    front = "front"
    side = "side"
    top = "top"


@app.command("render")
def render_command(
    plan_path: PlanArgument,
    out: Annotated[Path, typer.Option("--out", "-o", help="PNG file to write")],
    view: Annotated[View, typer.Option("--view", help="Camera")] = View.iso,
    settle: Annotated[
        bool, typer.Option("--settle/--no-settle", help="Let gravity act before rendering")
    ] = False,
) -> None:
    """Render a plan in its planned colours (headless)."""
    from idfra.plan import load_plan
    from idfra.render import render_plan, save_png

    plan = load_plan(plan_path)
    save_png(render_plan(plan, view=view.value, settle=settle), out)
    stderr.print(f"wrote {out}")
