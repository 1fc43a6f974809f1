"""`idfra survey serve|invite|results|export`: the human pairwise survey (paper §IV-D)."""

from __future__ import annotations

from pathlib import Path
from typing import Annotated

import typer

from idfra.cli.app import JsonOption, app, print_json, stderr, stdout
from idfra.config import (
    SURVEY_MAX_INVITES,
    SURVEY_PARTICIPANTS_PER_MINUTE,
    SURVEY_VOTES_PER_MINUTE,
)

survey_app = typer.Typer(
    help="The human pairwise survey: serve it, invite to it, read its results, export its votes.",
    no_args_is_help=True,
)
app.add_typer(survey_app, name="survey")

DbOption = Annotated[Path, typer.Option("--db", metavar="FILE.sqlite", help="Survey database")]
DEFAULT_HOST = "127.0.0.1"  # the same as idfra.survey.server's, without importing uvicorn here
DEFAULT_PORT = 8000


@survey_app.command("serve")
def serve_command(
    pairs: Annotated[
        Path, typer.Argument(metavar="PAIRS.json", help="Pairs file (results/survey/pairs.json)")
    ],
    db: DbOption,
    host: Annotated[str, typer.Option("--host", help="Address to listen on")] = DEFAULT_HOST,
    port: Annotated[
        int, typer.Option("--port", min=0, max=65535, help="Port (0: any free one)")
    ] = DEFAULT_PORT,
    admin_token: Annotated[
        str | None,
        typer.Option(
            "--admin-token",
            envvar="IDFRA_SURVEY_ADMIN_TOKEN",
            help="Bearer token for /api/results, at least 16 characters "
            "(default: a new random one, printed)",
        ),
    ] = None,
    keep_sides: Annotated[
        bool,
        typer.Option(
            "--keep-sides",
            help="Show left/right as in the pairs file (default: mirrored per participant)",
        ),
    ] = False,
    invites: Annotated[
        bool,
        typer.Option(
            "--invites", help="Joining needs a single-use code from `idfra survey invite`"
        ),
    ] = False,
    participants_per_minute: Annotated[
        int,
        typer.Option(
            "--participants-per-minute",
            min=1,
            help="New participants allowed per client address and minute (429 beyond)",
        ),
    ] = SURVEY_PARTICIPANTS_PER_MINUTE,
    votes_per_minute: Annotated[
        int,
        typer.Option(
            "--votes-per-minute",
            min=1,
            help="Votes allowed per client address and minute (429 beyond)",
        ),
    ] = SURVEY_VOTES_PER_MINUTE,
    proxy_headers: Annotated[
        bool,
        typer.Option(
            "--proxy-headers",
            help="Behind a reverse proxy: the client address is the last X-Forwarded-For entry",
        ),
    ] = False,
    allowed_host: Annotated[
        list[str] | None,
        typer.Option(
            "--allowed-host",
            metavar="HOST",
            help="A Host header to answer (repeatable; others get 400). Default: any",
        ),
    ] = None,
    allow_identical: Annotated[
        bool,
        typer.Option(
            "--allow-identical",
            help="Serve pairs whose two images are byte-identical (default: left out)",
        ),
    ] = False,
) -> None:
    """Serve the survey until Ctrl-C: consent page, one pair at a time, votes in SQLite."""
    from idfra.survey import serve
    from idfra.survey.settings import ServeSettings

    serve(
        pairs,
        db,
        host=host,
        port=port,
        admin_token=admin_token,
        settings=ServeSettings(
            swap=not keep_sides,
            invites=invites,
            participants_per_minute=participants_per_minute,
            votes_per_minute=votes_per_minute,
            proxy_headers=proxy_headers,
            allowed_hosts=tuple(allowed_host or ()),
            allow_identical=allow_identical,
        ),
        say=lambda line: stderr.print(line, highlight=False, soft_wrap=True),
    )


@survey_app.command("invite")
def invite_command(
    db: DbOption,
    n: Annotated[
        int, typer.Option("--n", min=1, max=SURVEY_MAX_INVITES, help="How many codes")
    ] = 1,
    csv_format: Annotated[
        bool, typer.Option("--csv", help="CSV with a header `code` (default: one code a line)")
    ] = False,
    out: Annotated[
        Path | None, typer.Option("--out", "-o", help="File to write (default: stdout)")
    ] = None,
) -> None:
    """Make single-use invitation codes for `serve --invites`, one per participant."""
    import sys

    from idfra.storage import write_bytes_atomic
    from idfra.survey import SurveyDatabase

    database = SurveyDatabase(db)
    try:
        codes = database.add_invites(n)
    finally:
        database.close()
    text = "".join(f"{code}\n" for code in (["code", *codes] if csv_format else codes))
    if out is None:
        sys.stdout.write(text)
    else:
        write_bytes_atomic(out, text.encode("utf-8"))
        stderr.print(f"wrote {n} codes to {out}", highlight=False)


@survey_app.command("results")
def results_command(
    db: DbOption,
    json_out: JsonOption = False,
    plot: Annotated[
        Path | None, typer.Option("--plot", metavar="FILE.png", help="Bar chart as Fig. 4")
    ] = None,
) -> None:
    """Votes and win rates (95 % Wilson interval) per target and overall."""
    from rich.table import Table

    from idfra.survey import open_existing, plot_results, survey_results

    database = open_existing(db)
    try:
        results = survey_results(database)
    finally:
        database.close()
    if plot is not None:
        plot_results(results, plot)
        if not json_out:
            stderr.print(f"wrote {plot}")
    if json_out:
        print_json(results)
        return
    rows = [(t["target"], t["votes"], t["win_rate"]) for t in results["targets"]]
    rows.append(("overall", results["overall"]["votes"], results["overall"]["win_rate"]))
    table = Table(title=f"{results['total_votes']} votes")
    for column in ("target", "method", "votes", "win rate", "95 % interval"):
        table.add_column(column)
    for target, votes, rates in rows:
        for method, rate in rates.items():
            table.add_row(
                target,
                method,
                str(votes[method]),
                f"{100 * rate['rate']:.1f} %",
                f"{100 * rate['low']:.1f}-{100 * rate['high']:.1f} %",
            )
    stdout.print(table)


@survey_app.command("export")
def export_command(
    db: DbOption,
    csv_format: Annotated[bool, typer.Option("--csv", help="CSV (the one format)")] = False,
    out: Annotated[
        Path | None, typer.Option("--out", "-o", help="File to write (default: stdout)")
    ] = None,
) -> None:
    """The raw votes, one row each, in the order they were cast."""
    import sys

    from idfra.storage import write_bytes_atomic
    from idfra.survey import open_existing, votes_csv

    database = open_existing(db)
    try:
        text = votes_csv(database.votes())
    finally:
        database.close()
    if out is None:
        sys.stdout.write(text)
    else:
        write_bytes_atomic(out, text.encode("utf-8"))
        stderr.print(f"wrote {out}")
