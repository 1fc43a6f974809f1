"""Resuming a run whose files were damaged: one line naming the file, or the iteration redone."""

from __future__ import annotations

import json
import shutil
import stat
from pathlib import Path

import pytest

from idfra.agents.factory import ModelSettings, run_base_url
from idfra.errors import ConfigError
from idfra.pipeline import RunConfig
from tests.cli_runner import idfra_in_process as idfra
from tests.evaluation.helpers import one_error_line
from tests.shared_runs import FinishedRun


@pytest.fixture
def finished_run(offline_two_iterations: FinishedRun) -> Path:
    """A finished two-iteration offline run (shared: read only, damaged in copies)."""
    done = offline_two_iterations
    assert done.returncode in (0, 1) and "Traceback" not in done.stderr, done.stderr
    return done.run


def _copy(run: Path, tmp_path: Path) -> Path:
    copy = tmp_path / "run"
    shutil.copytree(run, copy)
    return copy


@pytest.mark.parametrize(
    "damage",
    [b"", b"\x00\xff garbage", "caf\xe9".encode("latin-1"), b"[]", b'{"target": 3}', b"{"],
    ids=["empty", "garbage", "latin-1", "a list", "wrong type", "cut short"],
)
def test_a_damaged_config_json_is_one_line_naming_it(finished_run, tmp_path, damage):
    run = _copy(finished_run, tmp_path)
    (run / "config.json").write_bytes(damage)
    line = one_error_line(idfra("run", "--resume", str(run), "--json"))
    assert f"{run / 'config.json'}: " in line


@pytest.mark.slow
@pytest.mark.parametrize(
    "damage", [b"\xff\xfe not json", b'{"ok": "maybe"}'], ids=["garbage", "wrong type"]
)
def test_a_damaged_iteration_is_redone_without_its_stale_files(finished_run, tmp_path, damage):
    run = _copy(finished_run, tmp_path)
    folder = run / "iterations" / "01"
    (folder / "check.json").write_bytes(damage)
    (folder / "stale-from-an-earlier-attempt.png").write_bytes(b"old")
    kept = (run / "iterations" / "00" / "iteration.json").stat().st_ino
    done = idfra("run", "--resume", str(run), "--json")
    assert "Traceback" not in done.stderr
    summary = json.loads(done.stdout)
    chosen = summary["iterations"][summary["selected_iteration"]]
    assert done.returncode == (0 if chosen["stable"] and not chosen["missing_blocks"] else 1)
    assert [it["index"] for it in summary["iterations"]] == [0, 1]
    assert f"{folder / 'check.json'}: " in done.stderr and "iteration 1 is redone" in done.stderr
    assert not (folder / "stale-from-an-earlier-attempt.png").exists()
    assert json.loads((folder / "check.json").read_text())["blocks"]
    assert (run / "iterations" / "00" / "iteration.json").stat().st_ino == kept


def test_every_file_of_a_run_is_private(finished_run):
    for path in [finished_run, *finished_run.rglob("*")]:
        mode = stat.S_IMODE(path.stat().st_mode)
        assert mode == (0o700 if path.is_dir() else 0o600), path


def test_config_json_keeps_a_base_url_without_its_password():
    config = RunConfig(target="giraffe", blockset="giraffe", base_url="http://al:pw-123@h:8/v1")
    assert config.base_url == "http://al:[redacted]@h:8/v1"
    assert "pw-123" not in config.model_dump_json()


def test_resuming_needs_the_password_given_again_and_for_the_same_server():
    stored = "http://al:[redacted]@h:8/v1"
    again = ModelSettings(base_url="http://al:pw-123@h:8/v1")
    assert run_base_url(stored, again) == "http://al:pw-123@h:8/v1"
    assert run_base_url("http://h:8/v1", ModelSettings()) == "http://h:8/v1"
    for server in (ModelSettings(), ModelSettings(base_url="http://al:pw@other:8/v1")):
        with pytest.raises(ConfigError, match="--base-url"):
            run_base_url(stored, server)
