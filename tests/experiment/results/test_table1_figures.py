"""Table I's figures from trial lines: rounding, runs averaged, rows per method, N and target,
and the files written (no server, no render)."""

from __future__ import annotations

import json
from pathlib import Path

from idfra.experiment.results.table1 import (
    Figures,
    Table1,
    TrialLine,
    aggregate,
    averaged,
    figures,
    list_seed,
    markdown,
    write_table1,
)


def line(
    method: str, target: str, run: int, n: int, rank: int, error: str | None = None
) -> TrialLine:
    return TrialLine(
        method=method,
        target=target,
        run=run,
        n=n,
        trial=0,
        image=f"renders/{method}/{target}/{run}.png",
        candidates=[target, "other"],
        ranking=None if error else [target, "other"],
        target_rank=rank,
        error=error,
    )


def test_figures_count_top1_mean_and_relative_rank_rounded_to_two_places():
    lines = [line("idfra", "cat", 0, 3, 1), line("idfra", "cat", 0, 3, 1)]
    lines.append(line("idfra", "cat", 0, 3, 2, error="no valid ranking"))
    assert figures(lines, 3) == Figures(
        top1=66.67, mean_rank=1.33, relative_rank=44.44, trials=3, failed=1
    )


def test_figures_of_no_trials_are_zero():
    assert figures([], 5) == Figures(top1=0.0, mean_rank=0.0, relative_rank=0.0, trials=0, failed=0)


def test_runs_weigh_the_same_and_their_trials_and_failures_add_up():
    one = Figures(top1=100.0, mean_rank=1.0, relative_rank=20.0, trials=1, failed=0)
    three = Figures(top1=0.0, mean_rank=4.0, relative_rank=80.0, trials=3, failed=2)
    third = Figures(top1=0.0, mean_rank=2.0, relative_rank=40.0, trials=2, failed=1)
    assert averaged([one, three]) == Figures(
        top1=50.0, mean_rank=2.5, relative_rank=50.0, trials=4, failed=2
    )
    assert averaged([one, three, third]) == Figures(
        top1=33.33, mean_rank=2.33, relative_rank=46.67, trials=6, failed=3
    )


def test_rows_per_n_then_method_average_the_runs_and_split_by_target():
    lines = [
        line("idfra", "cat", 0, 5, 1),
        line("idfra", "dog", 0, 5, 3),
        line("idfra", "cat", 1, 5, 5, error="bad"),
        line("bloxnet", "cat", 0, 5, 2),
        line("idfra", "cat", 0, 10, 4),
    ]
    overall, per_target = aggregate(lines, ["idfra", "bloxnet"], [5, 10], ["cat", "dog", "owl"])
    row = {"top1": 0.0, "mean_rank": 0.0, "relative_rank": 0.0, "trials": 0, "failed": 0}
    # idfra, N = 5: run 0 ranks 1 and 3 (top1 50, mean 2), run 1 rank 5: averaged per run
    assert overall == [
        {**row, "method": "idfra", "n": 5, "target": "all", "top1": 25.0, "mean_rank": 3.5,
         "relative_rank": 70.0, "trials": 3, "failed": 1},
        {**row, "method": "bloxnet", "n": 5, "target": "all", "top1": 0.0, "mean_rank": 2.0,
         "relative_rank": 40.0, "trials": 1},
        {**row, "method": "idfra", "n": 10, "target": "all", "mean_rank": 4.0,
         "relative_rank": 40.0, "trials": 1},
    ]  # fmt: skip
    # a target without lines has no row; cat's runs: rank 1, then rank 5
    assert per_target == [
        {**row, "method": "idfra", "n": 5, "target": "cat", "top1": 50.0, "mean_rank": 3.0,
         "relative_rank": 60.0, "trials": 2, "failed": 1},
        {**row, "method": "idfra", "n": 5, "target": "dog", "mean_rank": 3.0,
         "relative_rank": 60.0, "trials": 1},
        {**row, "method": "bloxnet", "n": 5, "target": "cat", "mean_rank": 2.0,
         "relative_rank": 40.0, "trials": 1},
        {**row, "method": "idfra", "n": 10, "target": "cat", "mean_rank": 4.0,
         "relative_rank": 40.0, "trials": 1},
    ]  # fmt: skip


def test_a_runs_lists_are_drawn_from_the_seed_the_run_and_n_only():
    assert list_seed(0, 0, 5) == 1856012800
    assert list_seed(0, 1, 5) == 1776822991
    assert list_seed(0, 0, 10) == 654007953
    assert list_seed(7, 0, 5) == 1046276872


def _table() -> Table1:
    rows = [
        {"method": "idfra", "n": 5, "target": "all", "top1": 25.0, "mean_rank": 3.5,
         "relative_rank": 70.0, "trials": 3, "failed": 1},
    ]  # fmt: skip
    per_target = [
        {**rows[0], "target": "dog", "n": 10, "top1": 100.0, "mean_rank": 1.0,
         "relative_rank": 10.0, "trials": 1, "failed": 0},
        {**rows[0], "target": "cat", "n": 5, "top1": 1 / 3 * 100},
        {**rows[0], "target": "cat", "n": 10, "mean_rank": 2.345},
    ]  # fmt: skip
    trials = [line("idfra", "cät", 0, 5, 1)]
    return Table1(True, None, "judge", overall=rows, per_target=per_target, trials=trials)


def test_markdown_lists_the_overall_rows_then_the_targets_sorted_by_target_and_n():
    assert markdown(_table()).splitlines() == [
        "# Table I: VLM-based design recognisability",
        "",
        "Evaluator model: judge. Figures over every trial of the targets' selected designs, "
        "averaged over runs; a trial with no valid answer counts as rank N (column failed).",
        "",
        "| N | Method | Top-1 Accuracy | Average Ranking | Relative Ranking | trials | failed |",
        "|---|---|---|---|---|---|---|",
        "| 5 | idfra | 25.00% | 3.50 | 70.00% | 3 | 1 |",
        "",
        "## Per target",
        "",
        "| target | N | Method | Top-1 | Average Ranking | Relative Ranking | trials | failed |",
        "|---|---|---|---|---|---|---|---|",
        "| cat | 5 | idfra | 33.33% | 3.50 | 70.00% | 3 | 1 |",
        "| cat | 10 | idfra | 25.00% | 2.35 | 70.00% | 3 | 1 |",
        "| dog | 10 | idfra | 100.00% | 1.00 | 10.00% | 1 | 0 |",
    ]
    assert markdown(_table()).endswith("| 1 | 0 |\n")


def test_a_table_not_assessed_says_why_and_nothing_else():
    table = Table1(False, "no model server", None)
    assert (
        markdown(table)
        == "# Table I: VLM-based design recognisability\n\nnot assessed: no model server\n"
    )
    assert table.summary_rows() == []


def test_the_files_hold_every_trial_line_and_row(tmp_path: Path):
    table = _table()
    write_table1(table, tmp_path)
    assert (tmp_path / "recognition_trials.jsonl").read_text(encoding="utf-8") == (
        '{"method": "idfra", "target": "cät", "run": 0, "n": 5, "trial": 0, '
        '"image": "renders/idfra/cät/0.png", "candidates": ["cät", "other"], '
        '"ranking": ["cät", "other"], "target_rank": 1, "error": null}\n'
    )
    assert json.loads((tmp_path / "recognition_trials.jsonl").read_text())["target"] == "cät"
    assert (tmp_path / "table1.csv").read_text().splitlines() == [
        "method,n,target,top1,mean_rank,relative_rank,trials,failed",
        "idfra,5,all,25.0,3.5,70.0,3,1",
        "idfra,10,dog,100.0,1.0,10.0,1,0",
        "idfra,5,cat,33.33333333333333,3.5,70.0,3,1",
        "idfra,10,cat,25.0,2.345,70.0,3,1",
    ]
    assert (tmp_path / "table1.md").read_text() == markdown(table)
    assert table.summary_rows() == [
        {"method": "idfra", "n": 5, "top1": 25.0, "mean_rank": 3.5, "relative_rank": 70.0,
         "trials": 3, "failed": 1},
    ]  # fmt: skip


def test_a_method_without_lines_at_an_n_leaves_the_others_rows():
    lines = [line("bloxnet", "cat", 0, 5, 1)]
    overall, per_target = aggregate(lines, ["idfra", "bloxnet"], [5], ["cat"])
    assert [(r["method"], r["n"], r["target"]) for r in overall] == [("bloxnet", 5, "all")]
    assert [(r["method"], r["n"], r["target"]) for r in per_target] == [("bloxnet", 5, "cat")]
