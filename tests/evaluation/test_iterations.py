"""`idfra evaluate iterations`: the iteration table of a run directory, without a model."""

from __future__ import annotations

import json
from pathlib import Path

from tests.cli_runner import idfra_in_process
from tests.evaluation.helpers import one_error_line, ranking_with, write_run
from tests.shared_runs import SMALL_RUN_TARGET


def test_hand_written_run_gives_one_row_per_iteration(tmp_path):
    run = write_run(tmp_path / "run")
    done = idfra_in_process("evaluate", "iterations", str(run), "--json")
    assert done.returncode == 0, done.stderr
    report = json.loads(done.stdout)
    assert report["target"] == "giraffe" and report["selected_iteration"] == 0
    first, second = report["iterations"]
    assert (first["blocks_used"], first["missing_blocks"], first["stable"]) == (3, 0, True)
    assert (first["blocks_correct"], first["blocks_total"], first["success"]) == (3, 3, True)
    assert first["selected"] and not second["selected"]
    assert (second["blocks_used"], second["missing_blocks"], second["stable"]) == (4, 1, False)
    assert (second["blocks_correct"], second["success"]) == (2, False)
    assert second["resemblance"] == "The neck fell over."
    assert second["failed"].startswith("replanner failed")
    assert first["recognition"] is None


def test_table_truncates_the_judges_text(tmp_path):
    run = write_run(tmp_path / "run")
    done = idfra_in_process("evaluate", "iterations", str(run))
    assert done.returncode == 0, done.stderr
    assert "…" in done.stdout and "3/3" in done.stdout and "2/4" in done.stdout
    assert "selected iteration: 0" in done.stdout


def test_recognition_column_ranks_every_render(fake_openai, tmp_path):
    run = write_run(tmp_path / "run")
    fake_openai.push(*(ranking_with("giraffe", r) for r in (1, 1, 2, 4)))
    done = idfra_in_process(
        "evaluate", "iterations", str(run), "--recognition", "--trials", "2",
        "--base-url", fake_openai.url, "--json",
    )  # fmt: skip
    assert done.returncode == 0, done.stderr
    first, second = json.loads(done.stdout)["iterations"]
    assert first["recognition"]["top1_rate"] == 1.0 and first["recognition"]["mean_rank"] == 1.0
    assert second["recognition"]["top1_rate"] == 0.0 and second["recognition"]["mean_rank"] == 3.0


def test_not_a_run_directory_and_a_broken_run_json_exit_2(tmp_path):
    assert "not an idfra run directory" in one_error_line(
        idfra_in_process("evaluate", "iterations", str(tmp_path))
    )
    (tmp_path / "run.json").write_text("{not json")
    line = one_error_line(idfra_in_process("evaluate", "iterations", str(tmp_path)))
    assert line.endswith(
        "run.json: not valid JSON (Expecting property name enclosed in double quotes at line 1)"
    )


def test_a_real_offline_run_reads_back_and_its_final_plan_is_buildable(offline_two_iterations):
    assert offline_two_iterations.returncode == 0, offline_two_iterations.stderr
    run = str(offline_two_iterations.run)
    done = idfra_in_process("evaluate", "iterations", run, "--json")
    assert done.returncode == 0, done.stderr
    rows = json.loads(done.stdout)["iterations"]
    assert [r["index"] for r in rows] == [0, 1]
    assert all(r["blocks_used"] and r["blocks_total"] is not None for r in rows)
    assert all(r["render"] and Path(r["render"]).is_file() for r in rows)
    assert sum(r["selected"] for r in rows) == 1
    built = idfra_in_process("evaluate", "feasibility", run, "--n", "1", "--json")
    assert built.returncode == 0, built.stderr
    [row] = json.loads(built.stdout)["rows"]
    assert (row["name"], row["blockset"], row["trials"]) == (SMALL_RUN_TARGET, "small", 1)
    assert (row["blocks_correct_pct"], row["success_pct"]) == (100.0, 100.0)


def test_truncate_makes_one_line_of_at_most_the_limit():
    from idfra.evaluation.iterations import truncate

    assert truncate(None) == truncate("") == "-"
    assert truncate("a  long\n neck", limit=20) == "a long neck"
    assert truncate("abcdef", limit=6) == "abcdef"
    assert truncate("abcdefg", limit=6) == "abcde…"
