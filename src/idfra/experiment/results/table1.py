"""Table I (paper §IV-B): VLM recognisability of each method's selected designs.

For each method × N × run: top-1 (%), mean rank and relative rank (%, mean rank / N) over
every trial of the targets' designs, then averaged over runs; also per target. Both methods'
designs of a target in a run are ranked against the same lists (the sample depends on the
seed, the run, N and the trial only). A trial with no valid answer counts as rank N and is
shown in the ``failed`` column; it is never dropped.
"""

from __future__ import annotations

import csv
import io
import json
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from idfra.experiment.results.designs import Design
from idfra.storage import write_bytes_atomic

TRIALS_FILE = "recognition_trials.jsonl"
CSV_FILE = "table1.csv"
MD_FILE = "table1.md"
CSV_FIELDS = ("method", "n", "target", "top1", "mean_rank", "relative_rank", "trials", "failed")
ALL_TARGETS = "all"


def list_seed(seed: int, run: int, n: int) -> int:
    """The seed of a run's lists of length N (shared by both methods)."""
    return int(np.random.default_rng([seed, run, n]).integers(0, 2**31 - 1))


@dataclass(frozen=True)
class TrialLine:
    """One line of recognition_trials.jsonl; ``target_rank`` is the rank counted (N when the
    answer stayed invalid, with ``error`` saying why)."""

    method: str
    target: str
    run: int
    n: int
    trial: int
    image: str
    candidates: list[str]
    ranking: list[str] | None
    target_rank: int
    error: str | None


@dataclass
class Figures:
    top1: float  # %
    mean_rank: float
    relative_rank: float  # %
    trials: int
    failed: int

    def row(self, method: str, n: int, target: str) -> dict[str, Any]:
        return {"method": method, "n": n, "target": target, **self.__dict__}


@dataclass
class Table1:
    assessed: bool
    reason: str | None  # why not assessed
    evaluator_model: str | None
    overall: list[dict[str, Any]] = field(default_factory=list)  # method, n, ... (runs averaged)
    per_target: list[dict[str, Any]] = field(default_factory=list)
    trials: list[TrialLine] = field(default_factory=list)

    def summary_rows(self) -> list[dict[str, Any]]:
        return [{k: v for k, v in row.items() if k != "target"} for row in self.overall]


def figures(lines: Sequence[TrialLine], n: int) -> Figures:
    ranks = [line.target_rank for line in lines]
    count = len(ranks)
    mean = sum(ranks) / count if count else 0.0
    return Figures(
        top1=round(100.0 * sum(r == 1 for r in ranks) / count, 2) if count else 0.0,
        mean_rank=round(mean, 2),
        relative_rank=round(100.0 * mean / n, 2),
        trials=count,
        failed=sum(line.error is not None for line in lines),
    )


def averaged(per_run: Sequence[Figures]) -> Figures:
    """The runs' figures averaged (each run weighs the same); trial counts add up."""
    k = len(per_run)
    return Figures(
        top1=round(sum(f.top1 for f in per_run) / k, 2),
        mean_rank=round(sum(f.mean_rank for f in per_run) / k, 2),
        relative_rank=round(sum(f.relative_rank for f in per_run) / k, 2),
        trials=sum(f.trials for f in per_run),
        failed=sum(f.failed for f in per_run),
    )


def aggregate(
    lines: Sequence[TrialLine], methods: Sequence[str], ns: Sequence[int], targets: Sequence[str]
) -> tuple[list[dict[str, Any]], list[dict[str, Any]]]:
    """(overall rows per method × N, per-target rows per method × N × target)."""
    overall, per_target = [], []
    for n in ns:
        for method in methods:
            mine = [line for line in lines if line.method == method and line.n == n]
            if not mine:
                continue
            runs = sorted({line.run for line in mine})
            per_run = [figures([ln for ln in mine if ln.run == run], n) for run in runs]
            overall.append(averaged(per_run).row(method, n, ALL_TARGETS))
            for target in targets:
                theirs = [line for line in mine if line.target == target]
                if theirs:
                    runs_t = sorted({line.run for line in theirs})
                    by_run = [figures([ln for ln in theirs if ln.run == r], n) for r in runs_t]
                    per_target.append(averaged(by_run).row(method, n, target))
    return overall, per_target


def rank_designs(
    designs: Sequence[Design],
    client: Any,
    *,
    ns: Sequence[int],
    trials: int,
    seed: int,
    root: Path,
    parallel: int = 1,
    say: Callable[[str], None] = lambda message: None,
) -> list[TrialLine]:
    """Every trial of every design at every N, in order: design, N, trial.

    ``parallel`` (design, N) rankings run at once on threads sharing the client (the
    experiment's request limit bounds the calls in flight); the order of the lines does not
    depend on it.
    """
    from idfra.agents.llm.side_by_side import SideBySide

    jobs = [(design, n) for design in designs for n in ns]

    def rank(job: tuple[Design, int]) -> list[TrialLine]:
        return _rank_one(job[0], job[1], client, trials=trials, seed=seed, root=root, say=say)

    ranked = SideBySide(max(1, parallel)).map(rank, jobs)
    return [line for lines in ranked for line in lines]


def _rank_one(
    design: Design,
    n: int,
    client: Any,
    *,
    trials: int,
    seed: int,
    root: Path,
    say: Callable[[str], None],
) -> list[TrialLine]:
    from idfra.evaluation.recognition import recognise

    result = recognise(
        client,
        design.render,
        design.target,
        distractors=n - 1,
        trials=trials,
        seed=list_seed(seed, design.run, n),
    )
    lines = [
        TrialLine(
            method=design.method,
            target=design.target,
            run=design.run,
            n=n,
            trial=trial.trial,
            image=str(design.render.relative_to(root)),
            candidates=trial.candidates,
            ranking=trial.ranking,
            target_rank=trial.target_rank if trial.target_rank is not None else n,
            error=trial.error,
        )
        for trial in result.trials
    ]
    say(
        f"table I: {design.method} {design.target!r} run {design.run}, N = {n}: "
        f"ranks {[line.target_rank for line in lines]}"
    )
    return lines


def write_table1(table: Table1, results: Path) -> None:
    """table1.csv, table1.md and recognition_trials.jsonl."""
    jsonl = "".join(json.dumps(line.__dict__, ensure_ascii=False) + "\n" for line in table.trials)
    write_bytes_atomic(results / TRIALS_FILE, jsonl.encode("utf-8"))
    buffer = io.StringIO()
    writer = csv.DictWriter(buffer, fieldnames=CSV_FIELDS, lineterminator="\n")
    writer.writeheader()
    for row in [*table.overall, *table.per_target]:
        writer.writerow(row)
    write_bytes_atomic(results / CSV_FILE, buffer.getvalue().encode("utf-8"))
    write_bytes_atomic(results / MD_FILE, markdown(table).encode("utf-8"))


def markdown(table: Table1) -> str:
    """The paper's layout: N, method, top-1, average rank, relative rank (+ trials, failed)."""
    out = ["# Table I: VLM-based design recognisability", ""]
    if not table.assessed:
        out += [f"not assessed: {table.reason}", ""]
        return "\n".join(out)
    out += [
        f"Evaluator model: {table.evaluator_model}. Figures over every trial of the targets' "
        "selected designs, averaged over runs; a trial with no valid answer counts as rank N "
        "(column failed).",
        "",
        "| N | Method | Top-1 Accuracy | Average Ranking | Relative Ranking | trials | failed |",
        "|---|---|---|---|---|---|---|",
    ]
    for row in table.overall:
        out.append(
            f"| {row['n']} | {row['method']} | {row['top1']:.2f}% | {row['mean_rank']:.2f} | "
            f"{row['relative_rank']:.2f}% | {row['trials']} | {row['failed']} |"
        )
    out += [
        "",
        "## Per target",
        "",
        "| target | N | Method | Top-1 | Average Ranking | Relative Ranking | trials | failed |",
        "|---|---|---|---|---|---|---|---|",
    ]
    for row in sorted(table.per_target, key=lambda r: (r["target"], r["n"])):
        out.append(
            f"| {row['target']} | {row['n']} | {row['method']} | {row['top1']:.2f}% | "
            f"{row['mean_rank']:.2f} | {row['relative_rank']:.2f}% | {row['trials']} | "
            f"{row['failed']} |"
        )
    return "\n".join(out) + "\n"
