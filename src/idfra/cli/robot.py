"""``idfra execute`` and ``idfra trials``: the simulated UR5e builds a plan."""

from __future__ import annotations

from pathlib import Path
from typing import Annotated, Any

import typer
from rich.table import Table

from idfra.cli.app import (
    BlocksOption,
    JsonOption,
    PlanArgument,
    app,
    print_json,
    stderr,
    stdout,
    verdict,
)

SeedOption = Annotated[int, typer.Option("--seed", help="Seed of the spawn layout")]
NoiseMmOption = Annotated[
    float,
    typer.Option(
        "--pose-noise-mm", min=0.0, help="Gaussian noise (sd, mm) on block positions it reads"
    ),
]
NoiseDegOption = Annotated[
    float,
    typer.Option(
        "--pose-noise-deg", min=0.0, help="Gaussian noise (sd, degrees) on block yaws it reads"
    ),
]
SpawnAllOption = Annotated[
    bool, typer.Option("--spawn-all", help="Spawn the unused blocks of the set too")
]


OpenLoopOption = Annotated[
    bool,
    typer.Option(
        "--open-loop",
        help="Never re-read a placed block (the paper's robot); by default a block seen off "
        "its target is re-gripped and placed again",
    ),
]


def build_options(
    noise_mm: float, noise_deg: float, spawn_all: bool, open_loop: bool = False
) -> Any:
    from idfra.sim.executor import BuildOptions

    return BuildOptions(
        pose_noise_mm=noise_mm,
        pose_noise_deg=noise_deg,
        spawn_all=spawn_all,
        open_loop=open_loop,
    )


# the keys of the `idfra execute --json` object (execution.json holds more)
EXECUTE_KEYS = (
    "success",
    "blocks_correct",
    "blocks_total",
    "missing_blocks",
    "blocks",
    "events",
    "sim_seconds",
    "wall_seconds",
    "keyframes",
    "gif",
    "peak_joint_speed_rad_s",
    "peak_tcp_speed_m_s",
    "robot_seconds",
)
BLOCK_KEYS = (
    "index",
    "name",
    "instance",
    "planned_mm",
    "final_mm",
    "error_mm",
    "orientation_error_rad",
    "ok",
)


def default_out_dir(plan_path: Path, target: str | None) -> Path:
    """``runs/<utc>-execute-<slug>``, the slug from the plan's target or its file name."""
    from idfra.storage import default_run_dir

    return default_run_dir(target or plan_path.stem, kind="execute")


def execute_json(full: dict[str, Any]) -> dict[str, Any]:
    """The ``--json`` object: ``execution.json`` cut to the documented keys."""
    out = {key: full[key] for key in EXECUTE_KEYS}
    out["blocks"] = [{key: block[key] for key in BLOCK_KEYS} for block in full["blocks"]]
    return out


@app.command("execute")
def execute_command(
    plan_path: PlanArgument,
    blocks: BlocksOption,
    seed: SeedOption = 0,
    out: Annotated[
        Path | None, typer.Option("--out", help="Run directory (default runs/<utc>-execute-<slug>)")
    ] = None,
    gif: Annotated[bool, typer.Option("--gif/--no-gif", help="Record the build as a GIF")] = False,
    pose_noise_mm: NoiseMmOption = 0.0,
    pose_noise_deg: NoiseDegOption = 0.0,
    spawn_all: SpawnAllOption = False,
    open_loop: OpenLoopOption = False,
    json_out: JsonOption = False,
) -> None:
    """Build a plan with the simulated UR5e. Exit 0 if every block is placed right, else 1."""
    from idfra.blocks import load_blockset
    from idfra.plan import load_plan
    from idfra.sim.executor import execute_plan
    from idfra.storage import write_json_atomic

    plan = load_plan(plan_path)
    block_set = load_blockset(blocks)
    if out is not None:
        out_dir = out
        _writable(out_dir)
    else:  # a folder of its own: two builds started in the same second get two
        from idfra.storage import create_new_dir

        out_dir = create_new_dir(default_out_dir(plan_path, plan.target))
    if not json_out:
        stderr.print(f"building {len(plan.blocks)} blocks from {block_set.name} (seed {seed})")
    options = build_options(pose_noise_mm, pose_noise_deg, spawn_all, open_loop)
    result = execute_plan(plan, block_set, seed=seed, out_dir=out_dir, gif=gif, options=options)
    full = result.to_json()
    write_json_atomic(out_dir / "execution.json", full)
    if json_out:
        print_json(execute_json(full))
    else:
        _print_execution(full, out_dir)
    raise typer.Exit(0 if result.success else 1)


def _writable(out_dir: Path) -> None:
    from idfra.storage import make_dirs

    make_dirs(out_dir)  # an InputError naming the path when a file is in the way


def _fmt(value: float | None, digits: int = 1) -> str:
    return "-" if value is None else f"{value:.{digits}f}"


def _print_execution(full: dict[str, Any], out_dir: Path) -> None:
    table = Table("#", "name", "instance", "error mm", "orient. rad", "ok")
    for block in full["blocks"]:
        table.add_row(
            str(block["index"]),
            block["name"],
            block["instance"] or "MISSING",
            _fmt(block["error_mm"]),
            _fmt(block["orientation_error_rad"], 3),
            "yes" if block["ok"] else "NO",
        )
    stdout.print(table)
    for event in full["events"]:
        stdout.print(f"event: {event['type']} (block {event['block']}) {event['detail']}")
    if full["missing_blocks"]:
        stdout.print(f"missing blocks: {', '.join(full['missing_blocks'])}")
    stdout.print(
        f"{full['blocks_correct']}/{full['blocks_total']} blocks placed correctly; "
        f"sim {full['sim_seconds']:.1f} s, wall {full['wall_seconds']:.1f} s; written to {out_dir}"
    )
    peaks = ", ".join(f"{v:.2f}" for v in full["peak_joint_speed_rad_s"])
    stdout.print(
        f"a real UR5e: {full['robot_seconds']:.1f} s of motion; peak joint speeds [{peaks}] "
        f"rad/s, peak tool speed {full['peak_tcp_speed_m_s']:.3f} m/s"
    )
    stdout.print(verdict(full["success"], "SUCCESS", "FAILED"))


@app.command("trials")
def trials_command(
    plan_path: PlanArgument,
    blocks: BlocksOption,
    n: Annotated[int, typer.Option("--n", min=1, help="Number of trials")] = 10,
    seed: SeedOption = 0,
    workers: Annotated[int, typer.Option("--workers", min=1, help="Parallel processes")] = 1,
    pose_noise_mm: NoiseMmOption = 0.0,
    pose_noise_deg: NoiseDegOption = 0.0,
    spawn_all: SpawnAllOption = False,
    open_loop: OpenLoopOption = False,
    json_out: JsonOption = False,
) -> None:
    """Build a plan N times from different spawns: % blocks correct, % assemblies successful."""
    from idfra.blocks import load_blockset
    from idfra.plan import load_plan
    from idfra.sim.trials import run_trials

    plan = load_plan(plan_path)
    block_set = load_blockset(blocks)
    if not json_out:
        stderr.print(f"{n} trials of {len(plan.blocks)} blocks, {workers} worker(s)")
    options = build_options(pose_noise_mm, pose_noise_deg, spawn_all, open_loop)
    result = run_trials(plan, block_set, n=n, seed=seed, workers=workers, options=options)
    if json_out:
        print_json(result.to_json())
    else:
        table = Table("seed", "success", "blocks correct")
        for trial in result.per_trial:
            table.add_row(
                str(trial.seed),
                "yes" if trial.success else "no",
                f"{trial.blocks_correct}/{trial.blocks_total}",
            )
        stdout.print(table)
        stdout.print(
            f"blocks correct: {result.blocks_correct_pct:.1f} %   "
            f"assemblies successful: {result.success_pct:.1f} %   ({result.wall_seconds:.1f} s)"
        )
    raise typer.Exit(0 if result.success_pct == 100.0 else 1)
