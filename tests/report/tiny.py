"""Small run directories written by the run directory's own writers (`RunStore`,
`save_execution`), with tiny images: fast inputs for the report, with known counts.

A tiny IDfRA run has two iterations of two blocks; each iteration has a render, a build
GIF, three keyframes (two placements and the final frame) and two final views.
"""

from __future__ import annotations

import json
from pathlib import Path

from PIL import Image

from idfra.agents.base import Feedback, IterationRecord, Selection
from idfra.check import BlockCheck, CheckReport
from idfra.outcome import BlockOutcome, ExecutionResult, Keyframe
from idfra.pipeline import RunConfig, RunStore, load_build
from idfra.pipeline.run_files import UsageTotals, save_execution
from idfra.plan import parse_plan

ITERATIONS = 2
BLOCKS = 2
KEYFRAMES = BLOCKS + 1  # a placement per block, then the final frame
VIEWS = ("front", "side")
IMAGES_PER_ITERATION = 1 + 1 + KEYFRAMES + len(VIEWS)  # render, GIF, keyframes, views
SELECTED = 1


def png(path: Path, colour: tuple[int, int, int] = (200, 60, 40)) -> Path:
    path.parent.mkdir(parents=True, exist_ok=True)
    Image.new("RGB", (8, 8), colour).save(path)
    return path


def gif(path: Path) -> Path:
    path.parent.mkdir(parents=True, exist_ok=True)
    frames = [Image.new("RGB", (8, 8), c) for c in ((255, 0, 0), (0, 0, 255))]
    frames[0].save(path, save_all=True, append_images=frames[1:], duration=100)
    return path


def plan_blocks(index: int) -> list[dict[str, object]]:
    return [
        {"name": f"leg {k}", "shape": "cuboid", "dimensions": {"x": 25, "y": 25, "z": 25},
         "color": [0.9, 0.7, 0.1, 1], "position": {"x": -40 + 80 * k + 10 * index, "y": 0}}
        for k in range(BLOCKS)
    ]  # fmt: skip


def _check() -> CheckReport:
    checks = [
        BlockCheck(index=k, name=f"leg {k}", instance=f"25x25x25-cuboid_{k}",
                   rotation_deg=(0, 0, 0), supports=["table"], errors=[], warnings=[],
                   displacement_mm=0.1, rotation_change_rad=0.0)
        for k in range(BLOCKS)
    ]  # fmt: skip
    return CheckReport(
        ok=True,
        schema_ok=True,
        stable=True,
        stable_in_order=True,
        max_displacement_mm=0.1,
        missing_blocks=[],
        blocks=checks,
    )


def _execution(folder: Path) -> ExecutionResult:
    blocks = [
        BlockOutcome(index=k, name=f"leg {k}", instance=f"b{k}", planned_mm=(0, 0, 12.5),
                     final_mm=(0, 0, 12.5), error_mm=0.0, orientation_error_rad=0.0, ok=True,
                     placed=True)
        for k in range(BLOCKS)
    ]  # fmt: skip
    frames = [png(folder / "keyframes" / f"{k:02d}_block{k:02d}.png") for k in range(BLOCKS)]
    final = png(folder / "keyframes" / f"{BLOCKS:02d}_final.png")
    return ExecutionResult(
        success=True,
        blocks_correct=BLOCKS,
        blocks_total=BLOCKS,
        missing_blocks=[],
        blocks=blocks,
        events=[],
        sim_seconds=1.0,
        wall_seconds=1.0,
        keyframes=[
            *(Keyframe(path=p, kind="placement", block_index=k) for k, p in enumerate(frames)),
            Keyframe(path=final, kind="final"),
        ],
        gif=str(gif(folder / "execution.gif")),
        views={name: str(png(folder / f"final_{name}.png")) for name in VIEWS},
    )


def tiny_run(root: Path) -> Path:
    """A finished two-iteration IDfRA run directory at ``root``; iteration 1 is selected."""
    store = RunStore(root)
    config = RunConfig(target="giraffe", blockset="giraffe", iterations=ITERATIONS, seed=3)
    store.save_config(config)
    records = []
    for index in range(ITERATIONS):
        folder = store.iteration_dir(index)
        save_execution(_execution(folder), folder)
        record = IterationRecord(
            index=index,
            plan=parse_plan({"target": "giraffe", "blocks": plan_blocks(index)}, source="tiny"),
            check=_check(),
            build=load_build(folder),
            feedback=Feedback(resemblance=f"resemblance of iteration {index}"),
            render=png(folder / "render.png", (40, 80 * index, 200)),
            extras={"figures": {"cost_usd": 0.0, "seconds": {"total": 1.5}}},
        )
        store.save_iteration(record)
        records.append(record)
    store.write_summary(
        config,
        records,
        Selection(SELECTED, "the later one", [{"a": 0, "b": 1, "winner": 1}]),
        UsageTotals(),
    )
    return root


def write_json(path: Path, value: object) -> None:
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(json.dumps(value))


FIG5 = "results/fig5.png"
TARGETS = ("giraffe", "zebra")


def tiny_experiment(root: Path, *, agent: str = "offline") -> Path:
    """An experiment of both methods on two targets, one run each, with its results: Table I
    and II (Markdown), Fig. 5 and the fitted renders of evaluation.json."""
    from tests.experiment.helpers import bloxnet_run

    tasks, renders = [], []
    for t, target in enumerate(TARGETS):
        for method in ("idfra", "bloxnet"):
            run_dir = f"runs/{method}/{target}/0"
            if method == "idfra":
                tiny_run(root / run_dir)
            else:
                bloxnet_run(root / run_dir, target, "giraffe")
                png(root / run_dir / "candidates" / "00" / "render.png")
            image = f"results/renders/{method}/{target}/0.png"
            png(root / image, (60 * t, 200 if method == "idfra" else 20, 90))
            renders.append({"method": method, "target": target, "run": 0, "image": image})
            tasks.append(
                {"method": method, "target": target, "blocks": "giraffe", "run": 0, "seed": t,
                 "status": "completed", "seconds": 1.0, "cost_usd": 0.0, "run_dir": run_dir}
            )  # fmt: skip
    spec = {"name": "tiny", "targets": [{"target": t, "blocks": "giraffe"} for t in TARGETS],
            "methods": ["idfra", "bloxnet"], "runs": 1, "seed": 0, "agent": agent,
            "model": "gpt-4o"}  # fmt: skip
    write_json(root / "experiment.json", {"spec": spec, "tasks": tasks})
    results = root / "results"
    (results / "table1.md").write_text(
        "# Table I\n\n| N | Method | Top-1 |\n|---|---|---|\n| 5 | idfra | 40.00% |\n"
    )
    (results / "table2.md").write_text(
        "# Table II\n\n| Method | Assembly Design | trials |\n|---|---|---|\n"
        "| idfra | giraffe | 4 |\n| idfra | **mean** | 4 |\n"
    )
    png(root / FIG5, (10, 10, 10))
    write_json(results / "summary.json", {"spec": spec, "fig5": {"iterations": [1], "mean": [0.5],
                                                                   "std": [0.0]}})  # fmt: skip
    write_json(results / "evaluation.json", {"evaluator_model": None, "renders": renders})
    return root
