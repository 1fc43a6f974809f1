"""Hand-made experiment directories: run directories of both methods with known outcomes."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

from idfra.experiment.record import ExperimentRecord, TaskRecord, save_record, spec_json
from idfra.experiment.spec import parse_spec
from idfra.experiment.tasks import plan_tasks

ROOT = Path(__file__).resolve().parents[2]
GIRAFFE_PLAN = ROOT / "examples" / "giraffe_plan.json"
CUBE = {
    "name": "body",
    "shape": "cuboid",
    "dimensions": {"x": 25, "y": 25, "z": 25},
    "color": [0.8, 0.2, 0.2, 1],
    "position": {"x": 0, "y": 0, "z": 12.5},
    "yaw": 0,
}


def write(path: Path, value: Any) -> None:
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(json.dumps(value))


def plan_blocks(kind: str) -> list[dict[str, Any]]:
    """The giraffe example, or two stacked cubes (designs that look different)."""
    if kind == "giraffe":
        data = json.loads(GIRAFFE_PLAN.read_text())
        return data["blocks"] if isinstance(data, dict) else data
    top = {**CUBE, "name": "top", "position": {"x": 0, "y": 0, "z": 37.5}}
    return [CUBE, top]


def idfra_run(
    folder: Path,
    target: str,
    blocks: str,
    iterations: list[tuple[int, bool, bool]],
    *,
    selected: int = 0,
    plan: str = "giraffe",
) -> Path:
    """An ``idfra run`` directory; each iteration is (missing blocks, check stable, robot ok)."""
    entries = []
    for index, (missing, stable, built) in enumerate(iterations):
        sub = folder / "iterations" / f"{index:02d}"
        write(sub / "plan.json", {"target": target, "blocks": plan_blocks(plan)})
        write(sub / "iteration.json", {"index": index, "failed": None, "render": None})
        entries.append(
            {
                "index": index,
                "plan": f"iterations/{index:02d}/plan.json",
                "missing_blocks": [f"25x25x25-cuboid_{7 + k}" for k in range(missing)],
                "stable": stable,
                "execution": {"success": built, "blocks_correct": 2, "blocks_total": 2},
                "feedback": None,
            }
        )
    write(folder / "final_plan.json", {"target": target, "blocks": plan_blocks(plan)})
    write(
        folder / "run.json",
        {
            "target": target,
            "blockset": blocks,
            "agent": "offline",
            "model": None,
            "seed": 0,
            "iterations": entries,
            "selected_iteration": selected,
            "final_plan": "final_plan.json",
            "usage": {"calls": 0, "input_tokens": 0, "output_tokens": 0, "cost_usd": 0.0},
        },
    )
    return folder


def bloxnet_run(folder: Path, target: str, blocks: str, *, plan: str = "cubes") -> Path:
    """An ``idfra bloxnet`` directory with one selected candidate."""
    write(
        folder / "candidates" / "00" / "plan.json", {"target": target, "blocks": plan_blocks(plan)}
    )
    write(folder / "final_plan.json", {"target": target, "blocks": plan_blocks(plan)})
    write(
        folder / "bloxnet.json",
        {
            "target": target,
            "blockset": blocks,
            "agent": "offline",
            "candidates": [{"index": 0, "plan": "candidates/00/plan.json", "stable": True}],
            "selected_candidate": 0,
            "final_plan": "final_plan.json",
            "good": True,
        },
    )
    return folder


def experiment_dir(
    root: Path, spec: dict[str, Any], iterations: list[tuple[int, bool, bool]]
) -> Path:
    """An experiment directory whose every task completed, with hand-made run directories."""
    parsed = parse_spec(spec)
    tasks = plan_tasks(parsed)
    records = []
    for task in tasks:
        folder = task.run_dir(root)
        if task.method == "idfra":
            idfra_run(folder, task.target, task.blocks, iterations)
        else:
            bloxnet_run(folder, task.target, task.blocks)
        record = TaskRecord.of(task, root)
        record.status = "completed"
        records.append(record)
    save_record(root, ExperimentRecord(spec=spec_json(parsed), tasks=records))
    return root


FIRST, LAST = "Aardvark den", "Zzyzx tower"  # sort before and after every pool name


def two_target_spec(base_url: str | None, runs: int = 2) -> dict[str, Any]:
    """Two targets that sort before and after every pool name, ranked at N = 5 and 10."""
    value: dict[str, Any] = {
        "name": "t1",
        "targets": [{"target": FIRST, "blocks": "giraffe"}, {"target": LAST, "blocks": "house"}],
        "runs": runs,
        "agent": "offline",
        "model": "designer-model",
        "max_concurrent_requests": 1,  # rankings in order: the scripted invalid one is known
        "idfra": {"iterations": 2},
        "recognition": {"n": [5, 10], "trials": 2, "model": "judge-model"},
        "feasibility": {"targets": []},
    }
    if base_url:
        value["recognition"]["base_url"] = base_url
    return value
