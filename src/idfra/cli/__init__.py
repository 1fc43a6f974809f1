"""The ``idfra`` command line: one module per command (or command group).

Layout:
    app.py        the typer ``app``, the ``stdout``/``stderr`` consoles, the shared options
                  (``BlocksOption``, ``JsonOption``, ``ModelOption``, ``BaseUrlOption``,
                  ``PlanArgument``), ``print_json``, ``model_settings``, the ``--config`` file
                  loader and ``invoke`` (domain errors -> one line and an exit code)
    <name>.py     one command or one sub-app, registered on ``app`` when imported

Adding a command:
    1. Write ``cli/<name>.py``. At module level import only ``idfra.cli.app`` (and, for option
       defaults, ``idfra.config``); import domain modules (PyBullet, openai, matplotlib, numpy
       users) inside the command body, so ``idfra --help`` stays fast::

           from idfra.cli.app import JsonOption, app, print_json

           @app.command("lessons")
           def lessons_command(json_out: JsonOption = False) -> None:
               \"\"\"One line of help.\"\"\"
               from idfra.lessons import collect   # lazily: runs only with the command
               ...

       A group of commands is a sub-app added to ``app``::

           report_app = typer.Typer(help="...", no_args_is_help=True)
           app.add_typer(report_app, name="report")

           @report_app.command("tables")
           def tables_command() -> None: ...

    2. Add ``"<name>"`` to ``COMMAND_MODULES`` below; ``idfra --help`` lists commands in this
       order (sub-apps after single commands).

Every module here imports on its own in a fresh interpreter (``python -c "import
idfra.cli.run"``): command modules depend on ``app.py`` only, never on each other.
"""

from __future__ import annotations

import importlib

# the command modules, in the order `idfra --help` lists their commands
COMMAND_MODULES: tuple[str, ...] = (
    "blocksets",
    "check",
    "render",
    "run",
    "baseline",
    "robot",
    "schema",
    "evaluate",
    "report",
    "survey",
    "experiment",
    "lessons",
)

__all__ = ["COMMAND_MODULES", "main", "register_commands"]


def register_commands() -> None:
    """Import every command module, which registers its commands on the app (idempotent)."""
    for name in COMMAND_MODULES:
        importlib.import_module(f"{__name__}.{name}")


def main() -> None:
    """Entry point of the ``idfra`` script and ``python -m idfra``."""
    register_commands()
    from idfra.cli.app import invoke

    invoke()
