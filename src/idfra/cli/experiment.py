"""`idfra experiment`: the paper's whole evaluation (§IV) from one spec, locally or on Ray."""

from __future__ import annotations

from pathlib import Path
from typing import Annotated, Any

import typer

from idfra.cli.app import JsonOption, app, print_json, say_unless, stderr

experiment_app = typer.Typer(
    help="Experiments: targets × methods × runs from a TOML spec, then Table I, Table II, "
    "Fig. 5 and the survey pairs.",
    no_args_is_help=True,
)
app.add_typer(experiment_app, name="experiment")

DirArgument = Annotated[Path, typer.Argument(metavar="DIR", help="An experiment directory")]


@experiment_app.command("init")
def init_command(
    paper: Annotated[bool, typer.Option("--paper", help="The paper's settings")] = False,
) -> None:
    """Print a commented spec template (TOML) on stdout."""
    from idfra.experiment import spec_template

    typer.echo(spec_template(paper=paper), nl=False)


@experiment_app.command("run")
def run_command(
    spec_path: Annotated[Path, typer.Argument(metavar="SPEC", help="The spec file (TOML)")],
    out: Annotated[Path, typer.Option("--out", "-o", help="The experiment directory")],
    workers: Annotated[
        int,
        typer.Option(
            "--workers",
            "-w",
            min=1,
            max=1024,
            help="Tasks' CPUs on this machine (1: in this process; K: see --backend)",
        ),
    ] = 1,
    backend: Annotated[
        str | None,
        typer.Option(
            "--backend",
            help="--workers K on this machine: processes (the default: K worker processes "
            "forked from this one, no Ray) or ray (a local Ray of K CPUs); --address is "
            "always Ray",
        ),
    ] = None,
    address: Annotated[
        str | None,
        typer.Option("--address", help="Join a Ray cluster: auto, or ray://HOST:10001"),
    ] = None,
    dry_run: Annotated[
        bool, typer.Option("--dry-run", help="Print the tasks and the cost estimate only")
    ] = False,
    json_out: JsonOption = False,
) -> None:
    """Run every (method, target, run) task, resuming a directory's own, then evaluate."""
    from idfra.experiment import (
        RichProgress,
        check_model_access,
        describe,
        estimate,
        evaluate_experiment,
        evaluator_configured,
        load_spec,
        plan_tasks,
        run_experiment,
    )
    from idfra.experiment.limiter import FileSlots
    from idfra.experiment.runner import check_address, check_backend

    say = say_unless(json_out)
    spec = load_spec(spec_path)
    check_address(address)
    local = check_backend(backend, address)
    tasks = plan_tasks(spec)
    found = estimate(spec, evaluator=evaluator_configured(spec))
    if dry_run:
        if json_out:
            print_json(
                {
                    "tasks": [
                        {"method": t.method, "target": t.target, "blocks": t.blocks,
                         "run": t.run, "seed": t.seed,
                         "run_dir": str(t.run_dir(out).relative_to(out))}
                        for t in tasks
                    ],
                    "estimate": found.to_json(),
                }
            )  # fmt: skip
            return
        for task in tasks:
            typer.echo(
                f"{task.method:8} {task.target!r} run {task.run} (blocks {task.blocks}, "
                f"seed {task.seed}) -> {task.run_dir(out)}"
            )
        for line in describe(found):
            typer.echo(line)
        if not evaluator_configured(spec):
            typer.echo("Table I: not assessed (no model server for the evaluator)")
        return  # it starts nothing, so it needs no model server
    check_model_access(spec)
    for line in describe(found):
        say(line)
    record = run_experiment(
        spec,
        out,
        workers=workers,
        address=address,
        local=local,
        progress=None if json_out else RichProgress(),
        say=say,
    )
    say("evaluating: Table I, Table II, Fig. 5, survey pairs")
    summary = evaluate_experiment(
        out,
        workers=workers if address is None else 1,
        request_slot=FileSlots(out / ".request-slots", spec.max_concurrent_requests).slot,
        say=say,
    )
    _finish(summary, out, json_out)
    raise typer.Exit(0 if record.counts()["failed"] == 0 else 1)


AllowIdenticalOption = Annotated[
    bool,
    typer.Option(
        "--allow-identical",
        help="Keep survey pairs whose two renders are byte-identical (default: left out)",
    ),
]


@experiment_app.command("evaluate")
def evaluate_command(
    directory: DirArgument,
    json_out: JsonOption = False,
    allow_identical: AllowIdenticalOption = False,
) -> None:
    """Write DIR/results/ from an experiment directory's completed tasks."""
    from idfra.experiment import evaluate_experiment, load_record
    from idfra.experiment.limiter import FileSlots
    from idfra.experiment.spec import check_verdicts_file

    spec = load_record(directory).parsed_spec(str(directory))
    check_verdicts_file(spec)
    summary = evaluate_experiment(
        directory,
        request_slot=FileSlots(directory / ".request-slots", spec.max_concurrent_requests).slot,
        allow_identical=allow_identical,
        say=say_unless(json_out),
    )
    _finish(summary, directory, json_out)


def _finish(summary: dict[str, Any], root: Path, json_out: bool) -> None:
    if json_out:
        print_json(summary)
        return
    tasks = summary["tasks"]
    stderr.print(
        f"tasks: {tasks['completed']} of {tasks['total']} completed, {tasks['failed']} failed",
        highlight=False,
    )
    results = root / "results"
    for name in ("table1.md", "table2.md"):
        typer.echo((results / name).read_text(encoding="utf-8"))
    stderr.print(f"results: {results}", highlight=False)
