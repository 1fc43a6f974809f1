"""`idfra run`: the IDfRA loop from the command line."""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING, Annotated

import typer

from idfra.cli.app import (
    AgentKind,
    BaseUrlOption,
    JsonOption,
    LessonsOption,
    ModelOption,
    RequestTimeoutOption,
    app,
    model_settings,
    print_json,
    say_unless,
    stderr,
)
from idfra.config import (
    DEFAULT_ITERATIONS,
    DEFAULT_PLACEMENT_ERROR_MM,
    JUDGE_MAX_KEYFRAMES,
    LLM_IMAGE_DETAIL,
    PLACEMENT_MARGIN_CAP_MM,
    ImageDetail,
)

if TYPE_CHECKING:
    from idfra.pipeline import RunStore


@app.command("run")
def run_command(
    ctx: typer.Context,
    target: Annotated[
        str | None, typer.Argument(help="What to build, e.g. 'giraffe' or 'Taj Mahal'")
    ] = None,
    blocks: Annotated[
        str | None, typer.Option("--blocks", "-b", help="Bundled block set name or file")
    ] = None,
    iterations: Annotated[
        int | None,
        typer.Option(
            "--iterations", "-n", min=1, max=100, envvar="IDFRA_ITERATIONS", help="Iterations (10)"
        ),
    ] = None,
    agent: Annotated[
        AgentKind | None, typer.Option("--agent", envvar="IDFRA_AGENT", help="llm or offline")
    ] = None,
    model: ModelOption = None,
    base_url: BaseUrlOption = None,
    request_timeout: RequestTimeoutOption = None,
    out: Annotated[Path | None, typer.Option("--out", "-o", help="Run directory")] = None,
    seed: Annotated[
        int, typer.Option("--seed", envvar="IDFRA_SEED", help="Seed of every random choice")
    ] = 0,
    resume: Annotated[
        Path | None, typer.Option("--resume", help="Continue the run in this directory")
    ] = None,
    initial_plan: Annotated[
        Path | None, typer.Option("--initial-plan", help="Start from this plan file")
    ] = None,
    gif: Annotated[bool, typer.Option("--gif/--no-gif", help="Record a GIF per build")] = True,
    build_facts: Annotated[
        bool,
        typer.Option("--build-facts/--no-build-facts", help="Tell the Judge what was measured"),
    ] = True,
    snap: Annotated[
        bool, typer.Option("--snap/--no-snap", help="Snap replanned z onto supports")
    ] = True,
    image_detail: Annotated[
        ImageDetail,
        typer.Option("--image-detail", envvar="IDFRA_IMAGE_DETAIL", help="Detail of images sent"),
    ] = LLM_IMAGE_DETAIL,
    max_keyframes: Annotated[
        int,
        typer.Option("--max-keyframes", min=1, max=64, help="Placement keyframes the Judge sees"),
    ] = JUDGE_MAX_KEYFRAMES,
    patience: Annotated[
        int | None,
        typer.Option(
            "--patience",
            min=0,
            envvar="IDFRA_PATIENCE",
            help="Stop after K iterations in a row change nothing (0: never; "
            "default 3 offline, off for llm)",
        ),
    ] = None,
    lessons: LessonsOption = None,
    placement_error_mm: Annotated[
        float,
        typer.Option(
            "--placement-error-mm",
            min=0.0,
            max=PLACEMENT_MARGIN_CAP_MM,
            help="How far the robot may misplace a block: designs whose placement margin is "
            "smaller rank by margin first",
        ),
    ] = DEFAULT_PLACEMENT_ERROR_MM,
    no_lessons: Annotated[
        bool, typer.Option("--no-lessons", help="Neither read nor write lessons")
    ] = False,
    json_out: JsonOption = False,
) -> None:
    """Run the IDfRA loop: design, build with the robot, judge, replan; then select."""
    from idfra.agents.factory import build_agents, choose_agent
    from idfra.errors import InputError, LLMError
    from idfra.lessons import LessonStore, default_lessons_path
    from idfra.pipeline import (
        Loop,
        Progress,
        RunConfig,
        RunStore,
        resume_records,
    )
    from idfra.pipeline.run_files import iteration_folder
    from idfra.storage import create_new_dir, default_run_dir

    say = say_unless(json_out)
    settings = model_settings(ctx, model=model, base_url=base_url, request_timeout=request_timeout)
    chosen_lessons = None if no_lessons else str((lessons or default_lessons_path()).expanduser())

    if resume is not None:
        store = RunStore(resume)
        config = store.load_config()
        if (target is not None and target != config.target) or (
            blocks is not None and blocks != config.blockset
        ):
            raise InputError(
                f"{resume}: this run builds {config.target!r} from {config.blockset!r}; "
                "resume it without TARGET and --blocks, or start a new run"
            )
        if iterations is not None:
            config = config.model_copy(update={"iterations": iterations})
        if patience is not None:
            config = config.model_copy(update={"patience": patience})
        if no_lessons or lessons is not None:
            config = config.model_copy(update={"lessons": chosen_lessons})
        records = resume_records(store)
    else:
        if target is None or blocks is None:
            raise InputError("idfra run needs a TARGET and --blocks (or --resume DIR)")
        if not target.strip():
            raise InputError("TARGET is empty: say what to build, e.g. 'giraffe'")
        kind = choose_agent(agent, settings, notice=say)
        if initial_plan is not None:
            from idfra.plan import load_plan

            load_plan(initial_plan)  # bad input fails now, before a run directory exists
        config = RunConfig(
            target=target.strip(),
            blockset=blocks,
            iterations=iterations or DEFAULT_ITERATIONS,
            agent=kind.value,
            model=settings.model if kind is AgentKind.llm else None,
            base_url=settings.base_url if kind is AgentKind.llm else None,
            seed=seed,
            gif=gif,
            build_facts=build_facts,
            snap=snap,
            image_detail=image_detail,
            max_keyframes=max_keyframes,
            initial_plan=str(initial_plan) if initial_plan else None,
            patience=patience,
            lessons=chosen_lessons,
            placement_error_mm=placement_error_mm,
        )
        if out is not None and (out / "config.json").exists():
            raise InputError(f"{out}: already holds a run; use --resume {out}")
        # a folder of its own: two runs started in the same second get two folders
        store = RunStore(out if out is not None else create_new_dir(default_run_dir(config.target)))
        records = []

    lesson_store = None
    if config.lessons:
        lesson_store = LessonStore(
            Path(config.lessons),
            warn=lambda m: stderr.print(f"warning: {m}", highlight=False),
        )
    from idfra.agents.offline import offline_agents
    from idfra.pipeline import RobotBuilder

    try:
        loop = Loop(
            config,
            build_agents(config, store.root, settings, lessons=lesson_store),
            RobotBuilder(),
            store,
            Progress(say=say),
            fallback_designer=offline_agents(seed=config.seed).designer
            if config.agent == "llm"
            else None,
            lessons=lesson_store,
        )
    except BaseException:
        if resume is None and out is None and not any(store.root.iterdir()):
            store.root.rmdir()  # bad input found before anything was written: leave no trace
        raise
    try:
        summary = loop.run(records)
    except KeyboardInterrupt:
        stderr.print(f"interrupted: resume with  idfra run --resume {store.root}")
        raise typer.Exit(130) from None
    except LLMError as exc:
        stderr.print(f"error: {exc}; resume with  idfra run --resume {store.root}")
        raise typer.Exit(1) from None
    finally:
        if lesson_store is not None:
            lesson_store.close()
    if json_out:
        print_json(summary)
    else:
        selected = summary["selected_iteration"]
        stderr.print(f"run directory: {store.root}", highlight=False)
        if summary.get("stop"):
            stderr.print(f"stopped: {summary['stop']['reason']}", highlight=False)
        chosen = iteration_folder(selected)
        stderr.print(
            f"final plan: {store.root / 'final_plan.json'} (iteration {selected}, {chosen})",
            highlight=False,
        )
        shape = _shape_score(store, selected)
        if shape is not None:
            stderr.print(f"shape score: {shape:.3f} (a rule-based proxy)", highlight=False)
        gif_path = store.iteration_dir(selected) / "execution.gif"
        if gif_path.is_file():
            stderr.print(f"build GIF: {gif_path}", highlight=False)
        if _has_command("report"):
            stderr.print(f"report: idfra report {store.root}", highlight=False)
    chosen = next(i for i in summary["iterations"] if i["index"] == summary["selected_iteration"])
    good = not chosen["missing_blocks"] and bool(chosen["stable"])
    raise typer.Exit(0 if good else 1)


def _shape_score(store: RunStore, index: int) -> float | None:
    """The shape score the Judge wrote for an iteration, when it wrote one."""
    from idfra.agents.base import Feedback
    from idfra.errors import InputError
    from idfra.pipeline.run_files import iteration_folder

    try:
        path = f"{iteration_folder(index)}/feedback.json"
        feedback = store.read_model(Feedback, path, "a Judge's feedback")
    except InputError:
        return None
    value = (feedback.model_extra or {}).get("shape_score") if feedback else None
    return float(value) if isinstance(value, int | float) else None


def _has_command(name: str) -> bool:
    """Is ``idfra <name>`` a command (or a command group) of this install?"""
    commands = {
        c.name or (c.callback.__name__ if c.callback else "") for c in app.registered_commands
    }
    groups = {g.name for g in app.registered_groups}
    return name in commands | groups
