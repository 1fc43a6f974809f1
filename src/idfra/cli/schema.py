"""`idfra schema ...`: JSON Schemas of idfra's file formats."""

from __future__ import annotations

import typer

from idfra.cli.app import app, print_json

schema_app = typer.Typer(help="Print JSON Schemas of idfra's file formats.", no_args_is_help=True)
app.add_typer(schema_app, name="schema")


@schema_app.command("plan")
def schema_plan_command() -> None:
    """Print the JSON Schema of the plan file format."""
    from idfra.plan import plan_json_schema

    print_json(plan_json_schema())
