"""`idfra lessons list|show|forget|export` on a database a run would write."""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

from idfra.blocks import load_blockset
from idfra.lessons import LessonStore, observe
from idfra.plan import AssemblyPlan


def in_process(*args: str) -> str:
    """stdout of an ``idfra`` command run in this process (exit code 0 expected)."""
    from typer.testing import CliRunner

    from idfra.cli import register_commands
    from idfra.cli.app import app

    register_commands()
    result = CliRunner().invoke(app, list(args))
    assert result.exit_code == 0, result.output
    return result.stdout


def idfra(*args: str) -> subprocess.CompletedProcess:
    return subprocess.run(
        [sys.executable, "-m", "idfra", *args],
        capture_output=True,
        text=True,
        timeout=120,
        env=dict(os.environ),
    )


def _database(path: Path) -> None:
    plan = AssemblyPlan.model_validate(
        {"blocks": [{"name": "odd", "shape": "cuboid", "dimensions": [33, 33, 10],
                     "position": [0, 0]}]}
    )  # fmt: skip
    with LessonStore(path) as store:
        for iteration in range(2):
            store.record(observe(plan, load_blockset("house"), run="demo", iteration=iteration))


def test_list_show_export_and_forget_a_lesson(tmp_path: Path) -> None:
    path = tmp_path / "l.sqlite"
    _database(path)
    listed = in_process("lessons", "list", "--lessons", str(path), "--json")
    (lesson,) = json.loads(listed)["lessons"]
    assert lesson["count"] == 2 and "does not exist in set house" in lesson["text"]
    shown = in_process("lessons", "show", str(lesson["id"]), "--lessons", str(path))
    assert "run demo, iteration 1, step 1 (odd): missing [house]" in shown
    exported = json.loads(in_process("lessons", "export", "--lessons", str(path)))
    assert [e["iteration"] for e in exported["lessons"][0]["evidence"]] == [0, 1]
    gone = in_process("lessons", "forget", str(lesson["id"]), "--lessons", str(path), "--json")
    assert json.loads(gone) == {"forgotten": 1}
    again = idfra("lessons", "show", str(lesson["id"]), "--lessons", str(path))
    assert again.returncode == 2 and "no lesson with id" in again.stderr
    assert "Traceback" not in again.stderr


def test_lessons_default_to_the_environment_path(tmp_path: Path) -> None:
    _database(Path(os.environ["IDFRA_LESSONS"]))
    listed = json.loads(in_process("lessons", "list", "--json"))
    assert listed["path"] == os.environ["IDFRA_LESSONS"]
    assert len(listed["lessons"]) == 1


@pytest.mark.slow
def test_a_run_with_a_corrupt_lessons_file_warns_once_and_goes_on(tmp_path: Path) -> None:
    corrupt = tmp_path / "lessons.sqlite"
    corrupt.write_bytes(b"\x00garbage, not SQLite" * 64)
    plan = tmp_path / "plan.json"
    cube = {"name": "head", "shape": "cuboid", "dimensions": [25, 25, 25], "position": [0, 0]}
    plan.write_text(json.dumps({"blocks": [cube]}))
    done = idfra(
        "run", "giraffe", "--blocks", "giraffe", "--initial-plan", str(plan), "-n", "1",
        "--no-gif", "--lessons", str(corrupt), "--out", str(tmp_path / "run"), "--json",
    )  # fmt: skip
    assert done.returncode in (0, 1), done.stderr
    warnings = [line for line in done.stderr.splitlines() if "lessons database" in line]
    assert len(warnings) == 1 and warnings[0].startswith("warning: ")
    assert json.loads(done.stdout)["iterations"][0]["index"] == 0
    assert list(tmp_path.glob("lessons.sqlite.corrupt-*"))
    with LessonStore(corrupt) as store:
        assert store.lessons() == []  # a fresh database took its place
