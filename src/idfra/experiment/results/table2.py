"""Table II (paper §IV-C): robot builds of the feasibility targets' selected designs.

Each design is built ``trials`` times by the simulated UR5e with its own block set; a row is a
method × target (its runs' designs weigh the same), and a mean row per method closes the table.
"""

from __future__ import annotations

import csv
import io
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any

from idfra.experiment.results.designs import Design
from idfra.experiment.spec import target_key
from idfra.storage import write_bytes_atomic

if TYPE_CHECKING:
    from idfra.sim.trials import TrialsResult

CSV_FILE = "table2.csv"
MD_FILE = "table2.md"
CSV_FIELDS = ("method", "target", "blocks_correct_pct", "success_pct", "trials")
MEAN = "mean"


@dataclass(frozen=True)
class Table2:
    rows: list[dict[str, Any]]  # method, target, blocks_correct_pct, success_pct, trials
    means: list[dict[str, Any]]  # one per method, target "mean"


def feasibility(
    designs: Sequence[Design],
    targets: Sequence[str],
    *,
    trials: int,
    seed: int,
    workers: int = 1,
    say: Callable[[str], None] = lambda message: None,
) -> Table2:
    """Build every selected design of the ``targets`` ``trials`` times."""
    from idfra.blocks import load_blockset
    from idfra.plan import load_plan
    from idfra.sim.trials import run_trials

    wanted = [target_key(t) for t in targets]
    methods = list(dict.fromkeys(d.method for d in designs))
    built: list[tuple[str, str, list[TrialsResult]]] = []
    for method in methods:
        for key in wanted:
            mine = [d for d in designs if d.method == method and target_key(d.target) == key]
            if not mine:
                continue
            results = []
            for design in mine:
                say(f"table II: {method} {design.target!r} run {design.run}: {trials} builds")
                results.append(
                    run_trials(
                        load_plan(design.plan_path),
                        load_blockset(design.blocks),
                        n=trials,
                        seed=seed,
                        workers=workers,
                    )
                )
            built.append((method, mine[0].target, results))
    return table_of(built)


def table_of(built: Sequence[tuple[str, str, Sequence[TrialsResult]]]) -> Table2:
    """The rows (method, target, its runs' builds averaged) and one mean row per method."""
    rows: list[dict[str, Any]] = []
    for method, target, results in built:
        rows.append(
            {
                "method": method,
                "target": target,
                "blocks_correct_pct": round(
                    sum(r.blocks_correct_pct for r in results) / len(results), 2
                ),
                "success_pct": round(sum(r.success_pct for r in results) / len(results), 2),
                "trials": sum(r.trials for r in results),
            }
        )
    means = []
    for method in dict.fromkeys(method for method, _, _ in built):
        own = [r for r in rows if r["method"] == method]
        means.append(
            {
                "method": method,
                "target": MEAN,
                "blocks_correct_pct": round(
                    sum(r["blocks_correct_pct"] for r in own) / len(own), 2
                ),
                "success_pct": round(sum(r["success_pct"] for r in own) / len(own), 2),
                "trials": sum(r["trials"] for r in own),
            }
        )
    return Table2(rows=rows, means=means)


def write_table2(table: Table2, results: Path) -> None:
    buffer = io.StringIO()
    writer = csv.DictWriter(buffer, fieldnames=CSV_FIELDS, lineterminator="\n")
    writer.writeheader()
    for row in [*table.rows, *table.means]:
        writer.writerow(row)
    write_bytes_atomic(results / CSV_FILE, buffer.getvalue().encode("utf-8"))
    out = [
        "# Table II: physical feasibility (robot builds in simulation)",
        "",
        "| Method | Assembly Design | % Blocks Correctly Placed | % Assemblies Successful | "
        "trials |",
        "|---|---|---|---|---|",
    ]
    for row in [*table.rows, *table.means]:
        name = f"**{row['target']}**" if row["target"] == MEAN else row["target"]
        out.append(
            f"| {row['method']} | {name} | {row['blocks_correct_pct']:.2f} | "
            f"{row['success_pct']:.2f} | {row['trials']} |"
        )
    if not table.rows:
        out.append("| - | no feasibility target has a completed design | - | - | - |")
    write_bytes_atomic(results / MD_FILE, ("\n".join(out) + "\n").encode("utf-8"))
