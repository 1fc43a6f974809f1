"""`idfra lessons list|show|forget|export` on a database a run would write."""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

from idfra.blocks import load_blockset
from idfra.lessons import LessonStore, observe
from idfra.plan import AssemblyPlan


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
    listed = idfra("lessons", "list", "--lessons", str(path), "--json")
    assert listed.returncode == 0, listed.stderr
    (lesson,) = json.loads(listed.stdout)["lessons"]
    assert lesson["count"] == 2 and "does not exist in set house" in lesson["text"]
    shown = idfra("lessons", "show", str(lesson["id"]), "--lessons", str(path))
    assert "run demo, iteration 1, step 1 (odd): missing [house]" in shown.stdout
    exported = json.loads(idfra("lessons", "export", "--lessons", str(path)).stdout)
    assert [e["iteration"] for e in exported["lessons"][0]["evidence"]] == [0, 1]
    gone = idfra("lessons", "forget", str(lesson["id"]), "--lessons", str(path), "--json")
    assert json.loads(gone.stdout) == {"forgotten": 1}
    again = idfra("lessons", "show", str(lesson["id"]), "--lessons", str(path))
    assert again.returncode == 2 and "no lesson with id" in again.stderr
    assert "Traceback" not in again.stderr


def test_lessons_default_to_the_environment_path(tmp_path: Path) -> None:
    _database(Path(os.environ["IDFRA_LESSONS"]))
    listed = idfra("lessons", "list", "--json")
    assert json.loads(listed.stdout)["path"] == os.environ["IDFRA_LESSONS"]
    assert len(json.loads(listed.stdout)["lessons"]) == 1
