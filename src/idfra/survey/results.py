"""What the votes say: per target and overall, the votes and win rate of each method with
its 95 % Wilson score interval (as the paper's Fig. 4)."""

from __future__ import annotations

import csv
import io
import math
from collections import Counter
from pathlib import Path
from typing import Any

from idfra.survey.database import SurveyDatabase, Vote

WILSON_Z = 1.959963984540054  # the 97.5 % normal quantile: a two-sided 95 % interval
CSV_COLUMNS = ("id", "participant", "pair", "target", "choice", "swapped", "method", "created_at")


def wilson_interval(wins: int, total: int, z: float = WILSON_Z) -> tuple[float, float]:
    """The Wilson score interval of a proportion; (0, 1) when there is no vote at all."""
    if total <= 0:
        return (0.0, 1.0)
    p = wins / total
    denominator = 1 + z * z / total
    centre = (p + z * z / (2 * total)) / denominator
    half = z * math.sqrt(p * (1 - p) / total + z * z / (4 * total * total)) / denominator
    return (max(0.0, centre - half), min(1.0, centre + half))


def _win_rates(votes: Counter[str], methods: list[str]) -> dict[str, dict[str, float]]:
    total = sum(votes[m] for m in methods)
    rates = {}
    for method in methods:
        low, high = wilson_interval(votes[method], total)
        rates[method] = {
            "rate": votes[method] / total if total else 0.0,
            "low": low,
            "high": high,
        }
    return rates


def survey_results(db: SurveyDatabase) -> dict[str, Any]:
    """The results object of ``GET /api/results`` and ``idfra survey results --json``."""
    targets: dict[str, list[str]] = {}
    for target, left, right in db.pair_methods():
        methods = targets.setdefault(target, [])
        methods.extend(m for m in (left, right) if m not in methods)
    all_methods: list[str] = []
    for methods in targets.values():
        all_methods.extend(m for m in methods if m not in all_methods)
    votes = db.votes()
    per_target: dict[str, Counter[str]] = {t: Counter() for t in targets}
    for vote in votes:
        per_target.setdefault(vote.target, Counter())[vote.method] += 1
    overall: Counter[str] = Counter()
    for counter in per_target.values():
        overall.update(counter)
    return {
        "total_votes": len(votes),
        "targets": [
            {
                "target": target,
                "votes": {m: per_target[target][m] for m in targets.get(target, [])},
                "win_rate": _win_rates(per_target[target], targets.get(target, [])),
            }
            for target in targets
        ],
        "overall": {
            "votes": {m: overall[m] for m in all_methods},
            "win_rate": _win_rates(overall, all_methods),
        },
    }


def votes_csv(votes: list[Vote]) -> str:
    """The raw votes, one row each, in the order they were cast."""
    buffer = io.StringIO()
    writer = csv.writer(buffer, lineterminator="\n")
    writer.writerow(CSV_COLUMNS)
    for v in votes:
        writer.writerow(
            [
                v.id,
                v.participant,
                v.pair,
                v.target,
                v.choice,
                int(v.swapped),
                v.method,
                v.created_at,
            ]
        )
    return buffer.getvalue()


def plot_results(results: dict[str, Any], path: Path) -> None:
    """A bar chart like the paper's Fig. 4: per target (and overall) each method's win rate
    with its Wilson interval, and the 50 % line."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    rows = [(t["target"], t["win_rate"], t["votes"]) for t in results["targets"]]
    rows.append(("overall", results["overall"]["win_rate"], results["overall"]["votes"]))
    methods = list(results["overall"]["win_rate"]) or ["-"]
    width = 0.8 / len(methods)
    fig, ax = plt.subplots(figsize=(max(6.0, 0.9 * len(rows) + 2), 4.0))
    for k, method in enumerate(methods):
        xs, heights, low_err, high_err = [], [], [], []
        for i, (_, rates, _) in enumerate(rows):
            rate = rates.get(method)
            if rate is None:
                continue
            xs.append(i + (k - (len(methods) - 1) / 2) * width)
            heights.append(100 * rate["rate"])
            low_err.append(100 * (rate["rate"] - rate["low"]))
            high_err.append(100 * (rate["high"] - rate["rate"]))
        ax.bar(xs, heights, width, yerr=[low_err, high_err], capsize=3, label=method)
    ax.axhline(50, color="black", linewidth=0.8, linestyle="--")
    ax.set_xticks(range(len(rows)))
    ax.set_xticklabels(
        [f"{name}\n(n={sum(votes.values())})" for name, _, votes in rows], rotation=45, ha="right"
    )
    ax.set_ylabel("% of votes (95 % Wilson interval)")
    ax.set_ylim(0, 100)
    ax.legend()
    fig.tight_layout()
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=120)
    plt.close(fig)
