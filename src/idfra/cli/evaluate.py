"""`idfra evaluate`: the paper's experiments (§IV) on images, plans and run directories."""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING, Annotated

import typer
from rich.table import Table

from idfra.cli.app import (
    BaseUrlOption,
    JsonOption,
    ModelOption,
    RequestTimeoutOption,
    app,
    model_settings,
    print_json,
    say_unless,
    stdout,
)
from idfra.config import (
    FEASIBILITY_BUILDS,
    RECOGNITION_DISTRACTORS,
    RECOGNITION_IMAGE_DETAIL,
    RECOGNITION_TEMPERATURE,
    RECOGNITION_TRIALS,
    ImageDetail,
)

if TYPE_CHECKING:
    from idfra.evaluation.recognition import ImageRecognition
    from idfra.llm import LLMClient

evaluate_app = typer.Typer(
    help="The paper's evaluations: VLM recognition, robot feasibility, iteration by iteration.",
    no_args_is_help=True,
)
app.add_typer(evaluate_app, name="evaluate")

TargetOption = Annotated[
    str | None,
    typer.Option("--target", "-t", help="What the image should show (a run's own by default)"),
]
DistractorsOption = Annotated[
    int, typer.Option("--distractors", "-k", min=1, help="Distractor names per trial")
]
TrialsOption = Annotated[int, typer.Option("--trials", min=1, max=100, help="Trials per image")]
SeedOption = Annotated[int, typer.Option("--seed", help="Seed of the distractor samples")]
TemperatureOption = Annotated[
    float, typer.Option("--temperature", min=0.0, max=2.0, help="Sampling temperature")
]
DetailOption = Annotated[
    ImageDetail, typer.Option("--image-detail", help="Detail of the image sent")
]
OutOption = Annotated[
    Path | None, typer.Option("--out", "-o", help="Keep transcripts and the answer cache here")
]


def _client(
    ctx: typer.Context,
    model: str | None,
    base_url: str | None,
    out: Path | None,
    command: str,
    request_timeout: float | None = None,
) -> LLMClient:
    from idfra.agents.factory import llm_client

    settings = model_settings(ctx, model=model, base_url=base_url, request_timeout=request_timeout)
    return llm_client(settings, out, needs=f"idfra evaluate {command}")


@evaluate_app.command("recognition")
def recognition_command(
    ctx: typer.Context,
    sources: Annotated[
        list[Path],
        typer.Argument(metavar="IMAGE_OR_RUN...", help="PNG images or run directories"),
    ],
    target: TargetOption = None,
    distractors: DistractorsOption = RECOGNITION_DISTRACTORS,
    trials: TrialsOption = RECOGNITION_TRIALS,
    seed: SeedOption = 0,
    model: ModelOption = None,
    base_url: BaseUrlOption = None,
    request_timeout: RequestTimeoutOption = None,
    temperature: TemperatureOption = RECOGNITION_TEMPERATURE,
    image_detail: DetailOption = RECOGNITION_IMAGE_DETAIL,
    out: OutOption = None,
    json_out: JsonOption = False,
) -> None:
    """Rank each image against the target and K distractors: top-1 rate and mean rank."""
    from idfra.errors import InputError
    from idfra.evaluation.recognition import recognise, resolve_image

    resolved = []
    for source in sources:
        image, run_target = resolve_image(source)
        chosen = target or run_target
        if not chosen:
            raise InputError(f"{source}: say what the image should show with --target NAME")
        resolved.append((source, image, chosen))
    client = _client(ctx, model, base_url, out, "recognition", request_timeout)
    with client:
        results = [
            recognise(
                client,
                image,
                chosen,
                distractors=distractors,
                trials=trials,
                seed=seed,
                temperature=temperature,
                detail=image_detail,
                source=str(source),
                say=say_unless(json_out),
            )
            for source, image, chosen in resolved
        ]
    if json_out:
        print_json({"model": client.model, "images": [r.model_dump(mode="json") for r in results]})
        return
    table = Table("image", "target", "trials", "top-1", "mean rank", "relative rank")
    for result in results:
        table.add_row(
            result.source,
            result.target,
            f"{len(result.trials) - result.failed_trials}/{len(result.trials)}",
            _pct(result.top1_rate),
            _num(result.mean_rank),
            _pct(result.relative_rank),
        )
    stdout.print(table)


@evaluate_app.command("feasibility")
def feasibility_command(
    sources: Annotated[
        list[Path], typer.Argument(metavar="PLAN_OR_RUN...", help="Plan files or run directories")
    ],
    blocks: Annotated[
        str | None,
        typer.Option("--blocks", "-b", help="Block set of the plans (a run names its own)"),
    ] = None,
    n: Annotated[
        int, typer.Option("--n", min=1, max=1000, help="Builds per plan")
    ] = FEASIBILITY_BUILDS,
    workers: Annotated[int, typer.Option("--workers", min=1, help="Parallel processes")] = 1,
    seed: Annotated[int, typer.Option("--seed", help="Seed of the first spawn layout")] = 0,
    json_out: JsonOption = False,
) -> None:
    """The paper's Table II: % blocks correctly placed and % assemblies successful per plan."""
    from idfra.evaluation.feasibility import feasibility_table, resolve_plan

    entries = [resolve_plan(source, blocks) for source in sources]
    result = feasibility_table(entries, n=n, seed=seed, workers=workers, say=say_unless(json_out))
    if json_out:
        print_json(result.model_dump(mode="json"))
        return
    table = Table("assembly design", "block set", "trials", "% blocks correct", "% successful")
    for row in result.rows:
        table.add_row(
            row.name,
            row.blockset,
            str(row.trials),
            f"{row.blocks_correct_pct:.2f}",
            f"{row.success_pct:.2f}",
        )
    table.add_row(
        "mean",
        "",
        "",
        f"{result.mean['blocks_correct_pct']:.2f}",
        f"{result.mean['success_pct']:.2f}",
        style="bold",
    )
    stdout.print(table)


@evaluate_app.command("iterations")
def iterations_command(
    ctx: typer.Context,
    run_dir: Annotated[Path, typer.Argument(metavar="RUN_DIR", help="A run directory")],
    recognition: Annotated[
        bool,
        typer.Option("--recognition", help="Also rank each iteration's render (needs a model)"),
    ] = False,
    target: TargetOption = None,
    distractors: DistractorsOption = RECOGNITION_DISTRACTORS,
    trials: TrialsOption = RECOGNITION_TRIALS,
    seed: SeedOption = 0,
    model: ModelOption = None,
    base_url: BaseUrlOption = None,
    request_timeout: RequestTimeoutOption = None,
    temperature: TemperatureOption = RECOGNITION_TEMPERATURE,
    image_detail: DetailOption = RECOGNITION_IMAGE_DETAIL,
    out: OutOption = None,
    json_out: JsonOption = False,
) -> None:
    """Iteration by iteration: blocks, missing blocks, stability, robot build, resemblance."""
    from idfra.errors import InputError
    from idfra.evaluation.iterations import iteration_render, iteration_rows, truncate
    from idfra.evaluation.recognition import recognise

    if not run_dir.is_dir():
        raise InputError(f"{run_dir}: no such run directory")
    report = iteration_rows(run_dir)
    if recognition:
        chosen = target or report.target
        if not chosen:
            raise InputError(f"{run_dir}: the run names no target; pass --target NAME")
        images = [iteration_render(run_dir, row.index) for row in report.iterations]
        with _client(
            ctx, model, base_url, out, "iterations --recognition", request_timeout
        ) as client:
            for row, image in zip(report.iterations, images, strict=True):
                result: ImageRecognition = recognise(
                    client,
                    image,
                    chosen,
                    distractors=distractors,
                    trials=trials,
                    seed=seed,
                    temperature=temperature,
                    detail=image_detail,
                    say=say_unless(json_out),
                )
                row.recognition = {
                    "top1_rate": result.top1_rate,
                    "mean_rank": result.mean_rank,
                    "failed_trials": result.failed_trials,
                }
    if json_out:
        print_json(report.model_dump(mode="json"))
        return
    columns = ["#", "blocks", "missing", "stable", "robot", "success"]
    if recognition:
        columns += ["top-1", "mean rank"]
    table = Table(*columns, "resemblance (Judge)")
    for row in report.iterations:
        cells = [
            f"{row.index}{' *' if row.selected else ''}",
            _num(row.blocks_used),
            str(row.missing_blocks),
            _yes(row.stable),
            "-" if row.blocks_total is None else f"{row.blocks_correct}/{row.blocks_total}",
            _yes(row.success),
        ]
        if recognition:
            figures = row.recognition or {}
            cells += [_pct(figures.get("top1_rate")), _num(figures.get("mean_rank"))]
        table.add_row(*cells, truncate(row.resemblance))
    stdout.print(table)
    if report.selected_iteration is not None:
        stdout.print(f"* selected iteration: {report.selected_iteration}")


def _pct(value: float | None) -> str:
    return "-" if value is None else f"{100 * value:.1f} %"


def _num(value: float | None) -> str:
    return "-" if value is None else f"{value:g}"


def _yes(value: bool | None) -> str:
    return "-" if value is None else ("yes" if value else "no")
