"""`idfra report DIR` through the command line."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from tests.cli_runner import idfra, idfra_in_process

pytestmark = pytest.mark.slow


def test_report_writes_the_html_and_says_where(bloxnet_run: Path, tmp_path: Path):
    out = tmp_path / "deep" / "b.html"
    done = idfra("report", str(bloxnet_run), "--out", str(out), "--json")
    assert done.returncode == 0, done.stderr
    assert json.loads(done.stdout) == {"kind": "bloxnet", "report": str(out), "run_reports": []}
    assert out.read_text().startswith("<!DOCTYPE html>")


def test_report_of_an_experiment_lists_its_run_reports(experiment_dir: Path):
    done = idfra("report", str(experiment_dir))
    assert done.returncode == 0, done.stderr
    assert "experiment report" in done.stderr and "2 run reports" in done.stderr


def test_report_of_something_else_is_one_line_and_exit_2(tmp_path: Path):
    for target in (tmp_path, tmp_path / "absent"):
        done = idfra_in_process("report", str(target))
        assert done.returncode == 2
        assert "Traceback" not in done.stderr
        assert len([line for line in done.stderr.splitlines() if line.strip()]) == 1
