"""What every command module shares: the typer app, the consoles, the common options,
`print_json`, the config-file defaults and the mapping of domain errors to exit codes
(DESIGN §6): 0 done and good, 1 done but the plan or build failed its test, 2 bad input or
configuration.

This module imports typer and rich only; a command imports its domain modules inside its body.
"""

from __future__ import annotations

import json
import sys
import warnings
from pathlib import Path
from typing import TYPE_CHECKING, Annotated, Any

import typer
from rich.console import Console
from rich.text import Text

from idfra.config import AgentKind
from idfra.errors import IdfraError, InputError

if TYPE_CHECKING:
    from idfra.agents.factory import ModelSettings

__all__ = [
    "AgentKind",
    "BaseUrlOption",
    "BlocksOption",
    "JsonOption",
    "ModelOption",
    "PlanArgument",
    "app",
    "invoke",
    "load_option_defaults",
    "model_settings",
    "print_json",
    "say_unless",
    "stderr",
    "stdout",
    "verdict",
]

app = typer.Typer(
    name="idfra",
    help="Iterative Design for Robotic Assembly: plan, build with a simulated UR5e, judge, replan.",
    add_completion=False,
    pretty_exceptions_enable=False,
    no_args_is_help=True,
)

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
PlanArgument = Annotated[Path, typer.Argument(metavar="PLAN", help="Plan file (JSON)")]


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


def model_settings(ctx: typer.Context, **options: Any) -> ModelSettings:
    """The model server settings from a command's ``--model`` / ``--base-url`` values.

    A value the config file supplied is the file layer, one from the command line (or its
    environment variable) the top layer; `ModelSettings.layered` puts the environment between.
    """
    from idfra.agents.factory import ModelSettings

    file: dict[str, Any] = {}
    command_line: dict[str, Any] = {}
    for name, value in options.items():
        source = ctx.get_parameter_source(name)
        from_file = source is not None and source.name == "DEFAULT_MAP"
        (file if from_file else command_line)[name] = value
    return ModelSettings.layered(file=file, command_line=command_line)


def say_unless(quiet: bool) -> Any:
    """A ``say(message)`` that prints to stderr, or does nothing under ``--json``."""

    def say(message: str) -> None:
        if not quiet:
            stderr.print(message, highlight=False)

    return say


def verdict(good: bool, yes: str, no: str) -> Text:
    """A bold green or red closing line."""
    return Text(yes, style="bold green") if good else Text(no, style="bold red")


def print_json(value: Any) -> None:
    """The one JSON object a ``--json`` command prints on stdout."""
    sys.stdout.write(json.dumps(value, allow_nan=False) + "\n")
    sys.stdout.flush()


def _show_warning(message: Any, category: Any, filename: str, lineno: int, *_: Any) -> None:
    stderr.print(f"warning: {message}", highlight=False)


def invoke() -> None:
    """Run the app on ``sys.argv``, turning idfra errors into one line and an exit code."""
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
