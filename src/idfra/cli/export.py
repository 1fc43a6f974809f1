"""``idfra export urscript``: a program for a real UR5e that builds a plan."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Annotated

import typer

from idfra.cli.app import BlocksOption, JsonOption, PlanArgument, app, print_json, stderr

export_app = typer.Typer(
    help="Programs for a real UR5e: URScript, and its waypoints as JSON.", no_args_is_help=True
)
app.add_typer(export_app, name="export")


@export_app.command("urscript")
def urscript_command(
    plan_path: PlanArgument,
    blocks: BlocksOption,
    out: Annotated[Path, typer.Option("--out", help="The URScript file to write")],
    seed: Annotated[int, typer.Option("--seed", help="Seed of the spawn layout")] = 0,
    layout: Annotated[
        Path | None,
        typer.Option("--layout", help="Measured block poses (JSON) to build from, not a seed"),
    ] = None,
    suction_output: Annotated[
        int, typer.Option("--suction-output", min=0, help="Tool digital output of the vacuum")
    ] = 0,
    verify: Annotated[
        bool,
        typer.Option(
            "--verify",
            help="Parse the written program and replay it on the simulated UR5e and cup "
            "from the same layout; exit 1 if a block ends off its planned pose",
        ),
    ] = False,
    json_out: JsonOption = False,
) -> None:
    """Simulate the build, then write the same motion plan as a URScript program.

    Exit 0 when written (and, with --verify, replayed with every block in place); 1 when the
    simulated build failed (no program is written) or the replay left a block off its pose.
    """
    from dataclasses import replace

    from idfra.blocks import load_blockset
    from idfra.config import EXPORT
    from idfra.errors import InputError
    from idfra.export.build import record_build
    from idfra.export.urscript import program_json, urscript
    from idfra.plan import load_plan
    from idfra.sim.layout import load_layout
    from idfra.storage import write_bytes_atomic

    plan = load_plan(plan_path)
    block_set = load_blockset(blocks)
    poses = load_layout(layout) if layout is not None else None
    params = replace(EXPORT, suction_output=suction_output)
    if not json_out:
        stderr.print(f"simulating the build of {len(plan.blocks)} blocks from {block_set.name}")
    program, result = record_build(plan, block_set, seed=seed, layout=poses, params=params)
    try:
        write_bytes_atomic(out, urscript(program).encode())
    except OSError as exc:
        raise InputError(f"--out {out}: cannot write it ({exc.strerror})") from None
    waypoints = program_json(program)
    waypoints_path = out.with_suffix(".json")
    write_bytes_atomic(waypoints_path, (json.dumps(waypoints, indent=1) + "\n").encode())
    counts = {
        kind: sum(1 for s in waypoints["steps"] if s["type"] == kind)
        for kind in ("movej", "movel", "guarded")
    }
    summary = f"{counts['movej']} movej, {counts['movel']} movel, {counts['guarded']} guarded"
    replayed = None
    if verify:
        from idfra.export.replay import verify_script

        if not json_out:
            stderr.print(f"wrote {out} ({summary}); replaying it in simulation")
        replayed = verify_script(
            out, plan, block_set, seed=seed, layout=poses, suction_output=suction_output
        )
    if json_out:
        print_json(
            {
                "script": str(out),
                "waypoints": str(waypoints_path),
                **counts,
                "blocks": waypoints["blocks"],
                "steps": waypoints["steps"],
                "robot_seconds": result.robot_seconds,
                **({} if replayed is None else {"verify": replayed.to_json()}),
            }
        )
    elif replayed is None:
        stderr.print(f"wrote {out} ({summary}) and {waypoints_path}")
    else:
        for line in replayed.lines():
            typer.echo(line)
    if replayed is not None and not replayed.success:
        raise typer.Exit(1)
