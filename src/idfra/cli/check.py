"""`idfra check`: inventory, geometry and physical stability of a plan."""

from __future__ import annotations

from enum import StrEnum
from typing import Annotated, Any

import typer
from rich.table import Table

from idfra.cli.app import BlocksOption, JsonOption, PlanArgument, app, print_json, stdout, verdict


class StabilityChoice(StrEnum):
    sim = "sim"
    statics = "statics"
    both = "both"


@app.command("check")
def check_command(
    plan_path: PlanArgument,
    blocks: BlocksOption,
    stability: Annotated[
        StabilityChoice,
        typer.Option(
            "--stability",
            help="Judge stability by simulation, exact static equilibrium, or both (ok needs all)",
        ),
    ] = StabilityChoice.both,
    json_out: JsonOption = False,
) -> None:
    """Check a plan: inventory, geometry and physical stability. Exit 0 if ok, 1 if not."""
    from idfra.blocks import load_blockset
    from idfra.check import check_plan
    from idfra.plan import load_plan

    plan = load_plan(plan_path)
    block_set = load_blockset(blocks)
    result = check_plan(plan, block_set, stability=stability.value, margins=True)
    report = result.report
    if json_out:
        print_json(report.json_object())
    else:
        _print_check(result)
    raise typer.Exit(0 if report.ok else 1)


def _print_check(result: Any) -> None:
    report = result.report
    table = Table(
        "#",
        "name",
        "instance",
        "supports",
        "moved mm",
        "balanced",
        "tilt °",
        "margin mm",
        "problems",
    )
    for block in report.blocks:
        problems = "; ".join(result.details.get(block.index, [])) or "-"
        supports = ", ".join(str(s) for s in block.supports) or "-"
        moved = "-" if block.displacement_mm is None else f"{block.displacement_mm:.1f}"
        balanced = {None: "-", True: "yes", False: "NO"}[block.balanced]
        table.add_row(
            str(block.index),
            block.name,
            block.instance or "MISSING",
            supports,
            moved,
            balanced,
            _number(block.tilt_margin_deg, ""),
            _number(block.placement_margin_mm, ""),
            problems,
        )
    stdout.print(table)
    if report.missing_blocks:
        stdout.print(f"missing blocks: {', '.join(report.missing_blocks)}")
    stdout.print(
        f"stable: {report.stable}   stable in build order: {report.stable_in_order}   "
        f"max displacement: {report.max_displacement_mm} mm"
    )
    stdout.print(
        f"static equilibrium: {report.equilibrium}   in build order: "
        f"{report.equilibrium_in_order}   unbalanced blocks: "
        f"{', '.join(map(str, report.unbalanced_blocks)) or '-'}"
    )
    if report.unreachable:
        order = report.suggested_order
        stdout.print(
            f"unreachable blocks: {', '.join(map(str, report.unreachable))}   "
            "suggested order: " + ("none found" if order is None else ", ".join(map(str, order)))
        )
    if report.tilt_margin_deg is not None:
        stdout.print(
            f"tilt margin: {_number(report.tilt_margin_deg, '°')}   least placement margin: "
            f"{_number(report.placement_margin_mm, ' mm')}"
        )
    for line in report.failure:
        stdout.print(f"fails: {line}")
    stdout.print(verdict(report.ok, "OK", "NOT OK"))


def _number(value: float | None, unit: str) -> str:
    """One decimal and its unit; "-" where there is no value (no unit then)."""
    return "-" if value is None else f"{value:.1f}{unit}"
