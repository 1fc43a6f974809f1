"""Directories made once per test session, whatever the number of pytest-xdist workers.

A session fixture alone is made once per worker. `shared_dir` makes its directory once for the
whole session: under xdist every worker's temporary folder lies in one folder of the session
(``getbasetemp().parent``); the first worker to ask makes the directory there while it holds
a file lock, and the others wait on the lock and take the finished directory. Without xdist
the directory is made in the session's own temporary folder.

The directories are read only by the tests that use them; a test that writes into one
works on a copy (`copy_of`).
"""

from __future__ import annotations

import fcntl
import json
import os
import shutil
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

import pytest

SHARED_DIR = "shared"
DONE_SUFFIX = ".done"  # beside a directory once its maker returned
LOCK_SUFFIX = ".lock"
PRINTED_FILE = "printed.json"  # beside a shared run: its exit code, stdout and stderr
RUN_TIMEOUT_S = 300  # one real run, on a 2-core machine that also runs the other tests
SMALL_RUN_TARGET = "tower"  # what `offline_two_iterations` builds from the three-block set


def shared_dir(
    tmp_path_factory: pytest.TempPathFactory, name: str, make: Callable[[Path], None]
) -> Path:
    """The directory ``name`` of this session, filled by ``make(directory)`` exactly once.

    ``make`` receives an empty directory. When it raises, nothing is kept: the next worker
    that asks tries again (and fails the same way, in its own tests).
    """
    if os.environ.get("PYTEST_XDIST_WORKER") is None:
        folder = tmp_path_factory.mktemp(name, numbered=False)
        make(folder)
        return folder
    root = tmp_path_factory.getbasetemp().parent / SHARED_DIR
    root.mkdir(exist_ok=True)
    folder = root / name
    done = root / f"{name}{DONE_SUFFIX}"
    with open(root / f"{name}{LOCK_SUFFIX}", "w") as lock:
        fcntl.flock(lock, fcntl.LOCK_EX)  # released when the file closes
        if not done.exists():
            shutil.rmtree(folder, ignore_errors=True)  # what a failed maker left
            folder.mkdir()
            make(folder)
            done.touch()
    return folder


def copy_of(folder: Path, tmp_path: Path) -> Path:
    """A private copy of a shared ``folder`` under ``tmp_path``, for a test that writes."""
    copy = tmp_path / folder.name
    shutil.copytree(folder, copy)
    return copy


@dataclass(frozen=True)
class FinishedRun:
    """A run directory and what ``idfra run`` printed and returned while making it."""

    run: Path
    returncode: int
    stdout: str
    stderr: str


@pytest.fixture(scope="session")
def offline_two_iterations(tmp_path_factory: pytest.TempPathFactory) -> FinishedRun:
    """``idfra run tower --blocks small.json --iterations 2 --no-gif --json`` (the three-block
    set of `tests.small_set`) with the offline agents and a lessons database of its own, as a
    user runs it: `tests/cli/test_run.py` checks it, the evaluation reads it back, the resume
    tests damage copies of it. (The report's runs build the giraffe.)"""
    from tests.cli_runner import idfra
    from tests.small_set import small_set_file

    def make(folder: Path) -> None:
        done = idfra(
            "run", SMALL_RUN_TARGET, "--blocks", str(small_set_file(folder)), "--iterations",
            "2", "--no-gif", "--out", str(folder / "run"), "--json",
            env={"IDFRA_LESSONS": str(folder / "lessons.sqlite")}, timeout=RUN_TIMEOUT_S,
        )  # fmt: skip
        printed = {"returncode": done.returncode, "stdout": done.stdout, "stderr": done.stderr}
        (folder / PRINTED_FILE).write_text(json.dumps(printed))

    folder = shared_dir(tmp_path_factory, "offline-two-iterations", make)
    printed = json.loads((folder / PRINTED_FILE).read_text())
    return FinishedRun(run=folder / "run", **printed)
