"""The `idfra` command line. Maps domain errors to exit codes (DESIGN §6):
0 done and good, 1 done but the plan or build failed its test, 2 bad input or configuration.
"""

from __future__ import annotations

import json
import sys
import warnings
from enum import StrEnum
from pathlib import Path
from typing import Annotated, Any

import typer
from rich.console import Console
from rich.table import Table
from rich.text import Text

from idfra.errors import IdfraError, InputError

app = typer.Typer(
    name="idfra",
    help="Iterative Design for Robotic Assembly: plan, build with a simulated UR5e, judge, replan.",
    add_completion=False,
    pretty_exceptions_enable=False,
    no_args_is_help=True,
)
schema_app = typer.Typer(help="Print JSON Schemas of idfra's file formats.", no_args_is_help=True)
app.add_typer(schema_app, name="schema")

# user text (block names, paths, error messages) is never read as rich markup
stderr = Console(stderr=True, markup=False, highlight=False, soft_wrap=True)
stdout = Console(markup=False, highlight=False)

BlocksOption = Annotated[
    str, typer.Option("--blocks", "-b", help="Bundled block set name or path to a block set file")
]
JsonOption = Annotated[bool, typer.Option("--json", help="Print exactly one JSON object")]
ModelOption = Annotated[
    str | None, typer.Option("--model", envvar="IDFRA_MODEL", help="Model name (gpt-4o)")
]
BaseUrlOption = Annotated[
    str | None,
    typer.Option("--base-url", envvar="OPENAI_BASE_URL", help="OpenAI-compatible server"),
]


class View(StrEnum):
    iso = "iso"
    front = "front"
    side = "side"
    top = "top"


def load_option_defaults(path: Path, group: Any) -> dict[str, dict[str, Any]]:
    """Option defaults per command from a TOML file (``[run] model = "gpt-4o-mini"``).

    Precedence (DESIGN §7): built-in defaults <- this file <- environment <- command line.
    """
    import tomllib

    try:
        data = tomllib.loads(path.read_text(encoding="utf-8"))
    except OSError as exc:
        raise InputError(f"{path}: cannot read the config file ({exc.strerror})") from None
    except tomllib.TOMLDecodeError as exc:
        raise InputError(f"{path}: not valid TOML ({exc})") from None
    defaults: dict[str, dict[str, Any]] = {}
    for section, values in data.items():
        command = group.commands.get(section) if hasattr(group, "commands") else None
        if command is None or not isinstance(values, dict):
            raise InputError(f"{path}: [{section}] is not an idfra command with options")
        known = {param.name for param in command.params}
        for key in values:
            if key.replace("-", "_") not in known:
                raise InputError(f"{path}: [{section}] has no option {key!r}")
        defaults[section] = {k.replace("-", "_"): v for k, v in values.items()}
    return defaults


@app.callback()
def root(
    ctx: typer.Context,
    config: Annotated[
        Path | None,
        typer.Option(
            "--config",
            envvar="IDFRA_CONFIG",
            help="TOML file of option defaults, one table per command (e.g. a run table)",
        ),
    ] = None,
) -> None:
    """Iterative Design for Robotic Assembly: plan, build with a simulated UR5e, judge, replan."""
    if config is not None:
        ctx.default_map = load_option_defaults(config, ctx.command)


def verdict(good: bool, yes: str, no: str) -> Text:
    """A bold green or red closing line."""
    return Text(yes, style="bold green") if good else Text(no, style="bold red")


def print_json(value: Any) -> None:
    """The one JSON object a ``--json`` command prints on stdout."""
    sys.stdout.write(json.dumps(value, allow_nan=False) + "\n")
    sys.stdout.flush()


@app.command("blocksets")
def blocksets_command(json_out: JsonOption = False) -> None:
    """List the bundled block sets with their contents."""
    from idfra.blocks import bundled_names, load_blockset

    sets = [load_blockset(name) for name in bundled_names()]
    if json_out:
        print_json({s.name: s.to_json() for s in sets})
        return
    table = Table("block set", "blocks", "contents")
    for block_set in sets:
        contents = ", ".join(f"{t.count}× {t.label}" for t in block_set.types)
        table.add_row(block_set.name, str(block_set.total_blocks), contents)
    stdout.print(table)


@schema_app.command("plan")
def schema_plan_command() -> None:
    """Print the JSON Schema of the plan file format."""
    from idfra.plan import plan_json_schema

    print_json(plan_json_schema())


@app.command("check")
def check_command(
    plan_path: Annotated[Path, typer.Argument(metavar="PLAN", help="Plan file (JSON)")],
    blocks: BlocksOption,
    json_out: JsonOption = False,
) -> None:
    """Check a plan: inventory, geometry and physical stability. Exit 0 if ok, 1 if not."""
    from idfra.blocks import load_blockset
    from idfra.check import check_plan
    from idfra.plan import load_plan

    plan = load_plan(plan_path)
    block_set = load_blockset(blocks)
    result = check_plan(plan, block_set)
    report = result.report
    if json_out:
        print_json(report.json_object())
    else:
        _print_check(result)
    raise typer.Exit(0 if report.ok else 1)


def _print_check(result: Any) -> None:
    report = result.report
    table = Table("#", "name", "instance", "supports", "moved mm", "problems")
    for block in report.blocks:
        problems = "; ".join(result.details.get(block.index, [])) or "-"
        supports = ", ".join(str(s) for s in block.supports) or "-"
        moved = "-" if block.displacement_mm is None else f"{block.displacement_mm:.1f}"
        table.add_row(
            str(block.index), block.name, block.instance or "MISSING", supports, moved, problems
        )
    stdout.print(table)
    if report.missing_blocks:
        stdout.print(f"missing blocks: {', '.join(report.missing_blocks)}")
    stdout.print(
        f"stable: {report.stable}   stable in build order: {report.stable_in_order}   "
        f"max displacement: {report.max_displacement_mm} mm"
    )
    stdout.print(verdict(report.ok, "OK", "NOT OK"))


@app.command("render")
def render_command(
    plan_path: Annotated[Path, typer.Argument(metavar="PLAN", help="Plan file (JSON)")],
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


def _show_warning(message: Any, category: Any, filename: str, lineno: int, *_: Any) -> None:
    stderr.print(f"warning: {message}", highlight=False)


def main() -> None:
    """Entry point: run the app, turning idfra errors into one line and an exit code."""
    warnings.showwarning = _show_warning
    try:
        app()
    except InputError as exc:
        stderr.print(f"error: {exc}", highlight=False, soft_wrap=True)
        sys.exit(2)
    except IdfraError as exc:
        stderr.print(f"error: {exc}", highlight=False, soft_wrap=True)
        sys.exit(1)
    except KeyboardInterrupt:
        stderr.print("interrupted")
        sys.exit(130)


# command modules register themselves here
from idfra import cli_baseline, cli_evaluate, cli_lessons, cli_robot, cli_run  # noqa: E402,F401
