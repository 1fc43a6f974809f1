"""`idfra report DIR`: one self-contained HTML file for a run (IDfRA or Blox-Net) or an
experiment."""

from __future__ import annotations

from pathlib import Path
from typing import Annotated

import typer

from idfra.cli.app import JsonOption, app, print_json, stderr


@app.command("report")
def report_command(
    directory: Annotated[
        Path,
        typer.Argument(
            metavar="DIR", help="A run directory (idfra run or idfra bloxnet) or an experiment"
        ),
    ],
    out: Annotated[
        Path | None,
        typer.Option("--out", "-o", help="HTML file to write (default: DIR/report.html)"),
    ] = None,
    open_report: Annotated[
        bool, typer.Option("--open", help="Open the report in the default browser")
    ] = False,
    json_out: JsonOption = False,
) -> None:
    """Write one self-contained HTML report of a run or an experiment.

    A run's report has a timeline, the Selector's bracket, a 3-D viewer and plots; an
    experiment's has its tables and figures and a report per task.
    """
    import webbrowser

    from idfra.report import write_report

    result = write_report(directory, out)
    if json_out:
        print_json(
            {
                "kind": result.kind,
                "report": str(result.path),
                "run_reports": [str(p) for p in result.run_reports],
            }
        )
    else:
        stderr.print(f"wrote {result.path} ({result.kind} report)")
        if result.run_reports:
            stderr.print(
                f"and {len(result.run_reports)} run reports, one in each task's run directory"
            )
    if open_report:
        webbrowser.open(result.path.resolve().as_uri())
