"""Do lessons help? The offline loop twice on the same paper targets, with the robot.

Pass 1 starts from an empty lessons database and writes to it; pass 2 runs the same
targets with what pass 1 learned (``--passes 3`` adds a third with what both learned: a
pattern is ruled out once it was seen twice). For each pass: the failing iterations (missing blocks,
unstable in the check, or a failed robot build), the iterations run, moves the lessons
ruled out, and the selected design's shape score. Runs of one pass go in parallel and
share the database (WAL), as workers of an experiment would.

    .venv/bin/python benchmarks/lessons_benchmark.py [--iterations 6] [--workers 2]
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import tempfile
import time
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

from idfra.blocks import PAPER_TARGETS
from idfra.lessons import LessonStore

DEFAULT_TARGETS = ["giraffe", "Eiffel Tower", "robot", "ship", "jungle"]
RUN_TIMEOUT_S = 3600


def run_target(target: str, blockset: str, lessons: Path, out: Path, iterations: int) -> dict:
    env = {k: v for k, v in os.environ.items() if k not in ("OPENAI_API_KEY", "OPENAI_BASE_URL")}
    command = [
        sys.executable, "-m", "idfra", "run", target, "--blocks", blockset, "--agent", "offline",
        "--iterations", str(iterations), "--lessons", str(lessons), "--out", str(out),
        "--no-gif", "--json",
    ]  # fmt: skip
    started = time.perf_counter()
    done = subprocess.run(command, capture_output=True, text=True, timeout=RUN_TIMEOUT_S, env=env)
    if done.returncode not in (0, 1):
        raise SystemExit(f"{target}: idfra run failed ({done.returncode}): {done.stderr[-500:]}")
    summary = json.loads(done.stdout)
    failing = 0
    skipped = 0
    rejected = 0
    for it in summary["iterations"]:
        execution = it["execution"] or {}
        if it["missing_blocks"] or it["stable"] is not True or not execution.get("success"):
            failing += 1
        meta = json.loads(
            (out / "iterations" / f"{it['index']:02d}" / "iteration.json").read_text()
        )
        skipped += int(meta.get("extras", {}).get("skipped_by_lessons") or 0)
        rejected += int(meta.get("extras", {}).get("candidates_rejected") or 0)
    chosen = summary["selected_iteration"]
    feedback = json.loads((out / "iterations" / f"{chosen:02d}" / "feedback.json").read_text())
    return {
        "target": target,
        "iterations": len(summary["iterations"]),
        "failing": failing,
        "skipped_by_lessons": skipped,
        "rejected_by_check": rejected,
        "shape_score": feedback.get("shape_score"),
        "stop": summary.get("stop", {}).get("reason", ""),
        "seconds": round(time.perf_counter() - started, 1),
    }


def run_pass(
    name: str, targets: list[tuple[str, str]], lessons: Path, root: Path, iterations: int,
    workers: int,
) -> list[dict]:  # fmt: skip
    with ThreadPoolExecutor(max_workers=workers) as pool:
        futures = [
            pool.submit(run_target, t, b, lessons, root / name / f"{k:02d}", iterations)
            for k, (t, b) in enumerate(targets)
        ]
        results = []
        for future in futures:
            results.append(future.result())
            print(f"  {name}: {results[-1]['target']} done", file=sys.stderr, flush=True)
    return results


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--iterations", type=int, default=6)
    parser.add_argument("--workers", type=int, default=2)
    parser.add_argument("--targets", nargs="*", default=DEFAULT_TARGETS)
    parser.add_argument("--passes", type=int, default=2)
    args = parser.parse_args()
    sets = dict(PAPER_TARGETS)
    unknown = [t for t in args.targets if t not in sets]
    if unknown:
        raise SystemExit(f"not a paper target: {', '.join(unknown)}")
    targets = [(t, sets[t]) for t in args.targets]
    with tempfile.TemporaryDirectory() as tmp:
        root = Path(tmp)
        lessons = root / "lessons.sqlite"
        passes = {}
        names = ["pass 1 (empty database)"]
        names += [f"pass {k} (learned database)" for k in range(2, max(2, args.passes) + 1)]
        for name in names:
            print(f"{name} ...", file=sys.stderr, flush=True)
            passes[name] = run_pass(name, targets, lessons, root, args.iterations, args.workers)
            with LessonStore(lessons) as store:
                learned = store.lessons()
            print(f"  lessons after it: {len(learned)} patterns, "
                  f"{sum(x.count for x in learned)} sightings", file=sys.stderr)  # fmt: skip
    print(f"offline loop, {args.iterations} iterations max (patience 3), robot builds")
    print(
        f"{'pass':26} {'target':13} {'iters':>5} {'failing':>7} {'rejected':>8} "
        f"{'skipped':>7} {'shape':>6} {'s':>6}"
    )
    for name, results in passes.items():
        for r in results:
            print(
                f"{name:26} {r['target']:13} {r['iterations']:5d} {r['failing']:7d} "
                f"{r['rejected_by_check']:8d} {r['skipped_by_lessons']:7d} "
                f"{r['shape_score'] or 0:6.3f} {r['seconds']:6.0f}"
            )
    print("failing: iterations with missing blocks, unstable in the check or a failed robot build")
    print("rejected: design candidates the check found unbuildable; skipped: ruled out by lessons")
    print()
    for name, results in passes.items():
        failing = sum(r["failing"] for r in results)
        total = sum(r["iterations"] for r in results)
        rejected = sum(r["rejected_by_check"] for r in results)
        skipped = sum(r["skipped_by_lessons"] for r in results)
        print(
            f"{name}: {failing} failing iterations of {total}; {rejected} candidates rejected "
            f"by the check, {skipped} skipped by lessons"
        )


if __name__ == "__main__":
    main()
