"""The commands as a user types them: from some working directory, with relative paths.

`idfra run` itself runs this way in the report tests' session fixture (``--out run`` from
its folder); here are its printed lines, and check, evaluate and report on relative paths.
"""

from __future__ import annotations

import json
import re
import shlex
import shutil
from pathlib import Path

import pytest

from tests.cli_runner import idfra, idfra_in_process
from tests.report.runs import OFFLINE_STDERR, RUN_TIMEOUT_S
from tests.report.test_run_dir_reading import images
from tests.report.tiny import ITERATIONS, SELECTED, tiny_run
from tests.shared_runs import copy_of

EXAMPLE = Path(__file__).resolve().parents[2] / "examples" / "giraffe_plan.json"


@pytest.mark.slow
def test_the_report_line_idfra_run_prints_gives_a_report_with_every_image(
    offline_run: Path, tmp_path: Path
):
    cwd = copy_of(offline_run.parent, tmp_path)  # the report is written into the run
    run = cwd / offline_run.name
    said = (cwd / OFFLINE_STDERR).read_text().splitlines()
    assert "iteration 0 (1 of 1): planning" in said
    assert "run directory: run" in said
    assert "final plan: run/final_plan.json (iteration 0, iterations/00)" in said
    assert "build GIF: run/iterations/00/execution.gif" in said
    [line] = [s for s in said if s.startswith("report: ")]
    assert line == "report: idfra report run"
    (run / "report.html").unlink(missing_ok=True)
    done = idfra(*shlex.split(line.removeprefix("report: idfra ")), cwd=cwd, timeout=RUN_TIMEOUT_S)
    assert done.returncode == 0, done.stderr
    html = (run / "report.html").read_text()
    execution = json.loads((run / "iterations" / "00" / "execution.json").read_text())
    assert images(html) == {
        "render": 1,
        "gif": 1,
        "keyframe": len(execution["keyframes"]),
        "view": len(execution["views"]),
    }
    assert len(execution["views"]) == 3 and len(execution["keyframes"]) >= 2


def test_check_takes_a_plan_relative_to_the_working_directory(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
):
    (tmp_path / "plans").mkdir()
    (tmp_path / "sub").mkdir()
    shutil.copy(EXAMPLE, tmp_path / "plans" / "g.json")
    monkeypatch.chdir(tmp_path / "sub")
    relative = idfra_in_process("check", "../plans/g.json", "--blocks", "giraffe", "--json")
    absolute = idfra_in_process("check", str(EXAMPLE), "--blocks", "giraffe", "--json")
    assert relative.returncode == absolute.returncode == 0, relative.stderr
    assert json.loads(relative.stdout) == json.loads(absolute.stdout)
    missing = idfra_in_process("check", "plans/g.json", "--blocks", "giraffe")
    assert missing.returncode == 2 and "plans/g.json" in missing.stderr


@pytest.mark.parametrize(("cwd", "arg"), [(".", "run"), ("sub", "../run")])
def test_evaluate_iterations_reads_a_relative_run_directory(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, cwd: str, arg: str
):
    tiny_run(tmp_path / "run")
    (tmp_path / "sub").mkdir()
    monkeypatch.chdir(tmp_path / cwd)
    done = idfra_in_process("evaluate", "iterations", arg, "--json")
    assert done.returncode == 0, done.stderr
    report = json.loads(done.stdout)
    assert report["selected_iteration"] == SELECTED
    rows = report["iterations"]
    assert [r["index"] for r in rows] == list(range(ITERATIONS))
    assert [r["render"] for r in rows] == [
        f"{arg}/iterations/{i:02d}/render.png" for i in range(ITERATIONS)
    ]
    assert all(Path(r["render"]).is_file() for r in rows)
    assert [r["resemblance"] for r in rows] == [
        f"resemblance of iteration {i}" for i in range(ITERATIONS)
    ]


def test_report_of_a_relative_directory_writes_beside_it_and_says_where(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
):
    tiny_run(tmp_path / "a" / "run")
    monkeypatch.chdir(tmp_path / "a")
    done = idfra_in_process("report", "run", "--out", "../r.html", "--json")
    assert done.returncode == 0, done.stderr
    assert json.loads(done.stdout) == {"kind": "run", "report": "../r.html", "run_reports": []}
    html = (tmp_path / "r.html").read_text()
    assert len(re.findall(r'<img src="data:image/', html)) == sum(images(html).values()) > 0
