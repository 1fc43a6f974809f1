"""What every command module shares: the typer app, the consoles, the common options,
`print_json`, the config-file defaults and the mapping of domain errors to exit codes
(DESIGN §6): 0 done and good, 1 done but the plan or build failed its test, 2 bad input or
configuration.

This module imports typer and rich only; a command imports its domain modules inside its body.
"""

from __future__ import annotations

import json
import os
import re
import sys
import warnings
from collections.abc import Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Annotated, Any, TextIO

import typer
from rich.console import Console
from rich.text import Text
from typer._click import Context as ClickContext  # typer runs on its own copy of click
from typer._click import Parameter
from typer._click import exceptions as click_errors
from typer._click.core import ParameterSource

from idfra.config import LESSONS_ENV, AgentKind
from idfra.errors import IdfraError, InputError

if TYPE_CHECKING:
    from idfra.agents.factory import ModelSettings

__all__ = [
    "AgentKind",
    "BaseUrlOption",
    "BlocksOption",
    "JsonOption",
    "LessonsOption",
    "ModelOption",
    "PlanArgument",
    "RequestTimeoutOption",
    "app",
    "escape_control",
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

_CONTROL = re.compile(r"[\x00-\x1f\x7f-\x9f]")
CONFIG_META = "idfra.config_path"  # where the root callback leaves the --config file's path


def escape_control(text: str, keep: str = "") -> str:
    """`text` with control characters (ESC, NUL, newline, ...) written as escapes (``\\x1b``).

    Args:
        keep: control characters to leave as they are (a console keeps ``"\\n"``).
    """

    def escaped(match: re.Match[str]) -> str:
        char = match.group()
        return char if char in keep else char.encode("unicode_escape").decode("ascii")

    return _CONTROL.sub(escaped, text)


class SafeConsole(Console):
    """A console that never sends a control character of user text (names, paths) raw to the
    terminal, where an ESC could recolour or clear it; line breaks and tabs are kept."""

    def render_str(self, text: str, **options: Any) -> Text:
        return super().render_str(escape_control(text, keep="\n\t"), **options)


# user text (block names, paths, error messages) is never read as rich markup
stderr = SafeConsole(stderr=True, markup=False, highlight=False, soft_wrap=True)
stdout = SafeConsole(markup=False, highlight=False)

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
RequestTimeoutOption = Annotated[
    float | None,
    typer.Option(
        "--request-timeout",
        envvar="IDFRA_REQUEST_TIMEOUT",
        min=1.0,
        help="Seconds one model request may take in all: connect, send and read (180)",
    ),
]
PlanArgument = Annotated[Path, typer.Argument(metavar="PLAN", help="Plan file (JSON)")]
LessonsOption = Annotated[
    Path | None,
    typer.Option(
        "--lessons",
        envvar=LESSONS_ENV,
        help="Lessons database (SQLite; default ~/.idfra/lessons.sqlite)",
    ),
]


def load_option_defaults(path: Path, group: Any) -> dict[str, dict[str, Any]]:
    """Option defaults per command from a TOML file (``[run] model = "gpt-4o-mini"``).

    Precedence (DESIGN §7): built-in defaults <- this file <- environment <- command line.
    """
    from idfra.jsonfile import read_toml_file

    data = read_toml_file(path)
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
    shareable: Annotated[
        bool,
        typer.Option(
            "--shareable",
            envvar="IDFRA_SHAREABLE",
            help="Write files others may read (0644); by default run files are private (0600)",
        ),
    ] = False,
) -> None:
    """Iterative Design for Robotic Assembly: plan, build with a simulated UR5e, judge, replan."""
    from idfra.storage import set_shareable

    set_shareable(shareable)
    if config is not None:
        ctx.meta[CONFIG_META] = config
        ctx.default_map = load_option_defaults(config, ctx.command)


SETTING_OF_OPTION = {"request_timeout": "request_timeout_s"}  # option name -> settings field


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
        (file if from_file else command_line)[SETTING_OF_OPTION.get(name, name)] = value
    return ModelSettings.layered(file=file, command_line=command_line)


WARNING_PREFIX = "warning:"  # how every warning line begins


def say_unless(quiet: bool) -> Any:
    """A ``say(message)`` that prints to stderr; under ``--json`` only warnings are printed
    (stdout stays one JSON object either way, and what was left out is still said)."""

    def say(message: str) -> None:
        if not quiet or message.startswith(WARNING_PREFIX):
            stderr.print(message, highlight=False)

    return say


def verdict(good: bool, yes: str, no: str) -> Text:
    """A bold green or red closing line."""
    return Text(yes, style="bold green") if good else Text(no, style="bold red")


def print_json(value: Any) -> None:
    """The one JSON object a ``--json`` command prints on stdout."""
    sys.stdout.write(json.dumps(value, allow_nan=False) + "\n")
    sys.stdout.flush()


def _show_warning(
    message: Warning | str,
    category: type[Warning],
    filename: str,
    lineno: int,
    file: TextIO | None = None,
    line: str | None = None,
) -> None:
    stderr.print(f"warning: {message}", highlight=False)


def _error_line(message: str) -> None:
    stderr.print(f"error: {escape_control(message)}", highlight=False, soft_wrap=True)


def _is_option(param: Parameter) -> bool:
    return param.param_type_name == "option"


def _option_name(param: Parameter) -> str:
    if _is_option(param) and param.opts:
        return max(param.opts, key=len)  # the long form
    return (param.name or "argument").upper()


def _value_source(ctx: ClickContext | None, param: Parameter) -> str:
    """Where a parameter's value came from, as a user would look for it."""
    if ctx is None or param.name is None:
        return ""
    source = ctx.get_parameter_source(param.name)
    if source is ParameterSource.DEFAULT_MAP:
        path = ctx.find_root().meta.get(CONFIG_META, "the config file")
        return f" (from [{ctx.info_name}] in {path})"
    if source is ParameterSource.ENVIRONMENT:
        names = [param.envvar] if isinstance(param.envvar, str) else list(param.envvar or [])
        name = next((n for n in names if os.environ.get(n)), names[0] if names else "")
        return f" (from the environment variable {name})"
    if source is ParameterSource.COMMANDLINE:
        return " (on the command line)"
    return ""


def usage_message(exc: click_errors.UsageError) -> str:
    """A usage error as one line naming the command, the option and where its value came from."""
    ctx = exc.ctx
    where = ctx.command_path if ctx is not None else "idfra"
    if isinstance(exc, click_errors.MissingParameter) and exc.param is not None:
        kind = "option" if _is_option(exc.param) else "argument"
        return f"{where}: missing {kind} {_option_name(exc.param)}"
    if isinstance(exc, click_errors.BadParameter) and exc.param is not None:
        name = _option_name(exc.param)
        message = exc.message.removeprefix("Value error, ")
        return f"{where}: {name}{_value_source(ctx, exc.param)}: {message}"
    return f"{where}: {exc.format_message()}"


_COMMANDS: list[Any] = []  # the click command built from `app`, once per process


def _command() -> Any:
    """The click command of `app` (building it reads every command's signature: ~0.1 s)."""
    if not _COMMANDS:
        _COMMANDS.append(typer.main.get_command(app))
    return _COMMANDS[0]


def invoke(args: Sequence[str] | None = None) -> None:
    """Run the app on ``args`` (default ``sys.argv``): idfra errors and usage errors become one
    line on stderr and an exit code (2 bad input, 1 a failed domain step)."""
    warnings.showwarning = _show_warning
    try:
        code = _command().main(args=args, prog_name="idfra", standalone_mode=False)
    except click_errors.NoArgsIsHelpError as exc:
        typer.echo(exc.ctx.get_help(), err=True)
        sys.exit(2)
    except click_errors.UsageError as exc:
        _error_line(usage_message(exc))
        sys.exit(2)
    except click_errors.ClickException as exc:
        _error_line(exc.format_message())
        sys.exit(exc.exit_code)
    except typer.Abort:
        stderr.print("aborted")
        sys.exit(1)
    except InputError as exc:
        _error_line(str(exc))
        sys.exit(2)
    except IdfraError as exc:
        _error_line(str(exc))
        sys.exit(1)
    except KeyboardInterrupt:
        stderr.print("interrupted")
        sys.exit(130)
    sys.exit(code if isinstance(code, int) else 0)
