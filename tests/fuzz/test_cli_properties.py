"""Property 1: every command, whatever its files hold, exits 0, 1 or 2 without a traceback;
with --json it prints exactly one JSON object, and a refusal is one line on stderr."""

from __future__ import annotations

import json
import tempfile
from pathlib import Path

from hypothesis import given
from hypothesis import strategies as st

from tests.cli_runner import idfra_in_process as idfra
from tests.fuzz import strategies as fz

ONE_CUBE = {
    "shape": "cuboid",
    "dimensions": {"x": 25, "y": 25, "z": 25},
    "position": {"x": 0, "y": 0},
}


def _assert_contract(done, json_out: bool) -> None:
    assert done.returncode in (0, 1, 2), (done.returncode, done.stderr[-2000:])
    assert "Traceback" not in done.stderr, done.stderr[-2000:]
    if done.returncode == 2:
        lines = done.stderr.strip().splitlines()
        assert lines and lines[-1].startswith("error: "), done.stderr
        assert len([line for line in lines if line.startswith("error: ")]) == 1, done.stderr
        assert done.stdout == ""
    elif json_out:
        assert isinstance(json.loads(done.stdout), dict)
        assert done.stdout.count("\n") == 1


@fz.FUZZ
@given(plan=fz.plan_file(), blocks=fz.blockset_file(), json_out=st.booleans())
def test_check_keeps_the_exit_code_contract_on_any_files(plan, blocks, json_out):
    with tempfile.TemporaryDirectory() as folder:
        plan_path, blocks_path = Path(folder) / "plan.json", Path(folder) / "blocks.json"
        plan_path.write_bytes(plan)
        blocks_path.write_bytes(blocks)
        args = ["check", str(plan_path), "--blocks", str(blocks_path)]
        done = idfra(*args, *(["--json"] if json_out else []))
    _assert_contract(done, json_out)


@fz.FUZZ
@given(config=fz.toml_file(), json_out=st.booleans())
def test_any_config_file_keeps_the_exit_code_contract(config, json_out):
    with tempfile.TemporaryDirectory() as folder:
        path, plan = Path(folder) / "idfra.toml", Path(folder) / "cube.json"
        path.write_bytes(config)
        plan.write_text(json.dumps([ONE_CUBE]))
        args = ["--config", str(path), "check", str(plan), "--blocks", "giraffe"]
        done = idfra(*args, *(["--json"] if json_out else []))
    _assert_contract(done, json_out)


@fz.FUZZ
@given(config=fz.damaged_json, json_out=st.booleans())
def test_resuming_a_run_with_any_config_json_keeps_the_contract(config, json_out):
    with tempfile.TemporaryDirectory() as folder:
        (Path(folder) / "config.json").write_bytes(config)
        done = idfra("run", "--resume", folder, *(["--json"] if json_out else []))
    assert done.returncode == 2  # never a run: the file is not a run's config
    _assert_contract(done, json_out)


@fz.FUZZ
@given(plan=st.one_of(fz.damaged_json, fz.broken_plan().map(lambda b: json.dumps(b.data).encode())))
def test_render_keeps_the_exit_code_contract_on_broken_plans(plan):
    with tempfile.TemporaryDirectory() as folder:
        path = Path(folder) / "plan.json"
        path.write_bytes(plan)
        done = idfra("render", str(path), "--out", str(Path(folder) / "out.png"))
    _assert_contract(done, json_out=False)
