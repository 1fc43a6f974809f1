"""What a user sees when the command line, a config file or a file name is wrong."""

from __future__ import annotations

import json
import stat
from pathlib import Path

import pytest

from tests.cli_runner import idfra as idfra_process
from tests.cli_runner import idfra_in_process as idfra
from tests.evaluation.helpers import one_error_line
from tests.plans import cuboid

EXAMPLE = Path(__file__).resolve().parents[2] / "examples" / "giraffe_plan.json"


def test_a_missing_option_is_one_line_naming_it():
    assert (
        one_error_line(idfra("check", str(EXAMPLE)))
        == "error: idfra check: missing option --blocks"
    )


def test_a_wrong_type_in_the_config_file_names_the_file_and_the_option(tmp_path):
    config = tmp_path / "idfra.toml"
    config.write_text('[run]\niterations = "three"\n')
    line = one_error_line(idfra("--config", str(config), "run", "giraffe", "-b", "giraffe"))
    assert line.startswith(f"error: idfra run: --iterations (from [run] in {config}): ")
    assert "IDFRA_ITERATIONS" not in line


def test_a_wrong_value_in_the_environment_names_the_variable():
    line = one_error_line(
        idfra("run", "giraffe", "-b", "giraffe", env={"IDFRA_ITERATIONS": "many"})
    )
    assert "--iterations (from the environment variable IDFRA_ITERATIONS): " in line


def test_a_wrong_value_on_the_command_line_says_so():
    line = one_error_line(idfra("run", "giraffe", "-b", "giraffe", "--request-timeout", "0"))
    assert line.startswith("error: idfra run: --request-timeout (on the command line): ")
    assert "unknown" not in one_error_line(idfra("check", str(EXAMPLE), "-b", "giraffe", "--nope"))


def test_a_config_file_that_is_not_utf8_is_one_line(tmp_path):
    config = tmp_path / "idfra.toml"
    config.write_bytes(b'[run]\nmodel = "caf\xe9"\n')
    line = one_error_line(idfra("--config", str(config), "run", "giraffe", "-b", "giraffe"))
    assert f"{config}: not UTF-8 text" in line


def test_a_file_name_with_a_newline_or_escape_stays_on_one_line(tmp_path):
    odd = tmp_path / "plan\nwith\x1b[2Jbreak.json"
    line = one_error_line(idfra("check", str(odd), "-b", "giraffe"))
    assert "plan\\nwith\\x1b[2Jbreak.json" in line


def test_control_characters_in_names_are_escaped_in_human_output(tmp_path):
    plan = tmp_path / "plan.json"
    plan.write_text(json.dumps([{**cuboid(0, 0, None, (25, 25, 25)), "name": "evil\x1b[31m\x00"}]))
    # a process of its own: its console reads COLUMNS when it starts, so the table is not wrapped
    done = idfra_process("check", str(plan), "-b", "giraffe", env={"COLUMNS": "200"})
    assert done.returncode == 0, done.stderr
    assert "\x1b" not in done.stdout and "\x00" not in done.stdout
    assert "evil\\x1b[31m\\x00" in done.stdout
    as_json = json.loads(idfra("check", str(plan), "-b", "giraffe", "--json").stdout)
    assert as_json["blocks"][0]["name"] == "evil\x1b[31m\x00"  # the data itself is kept


@pytest.mark.parametrize(
    "command",
    [
        ["run", "giraffe", "-b", "giraffe", "--iterations", "1", "--agent", "offline"],
        ["render", str(EXAMPLE)],
        ["execute", str(EXAMPLE), "-b", "giraffe"],
        ["bloxnet", "giraffe", "-b", "giraffe", "--agent", "offline"],
    ],
    ids=lambda command: command[0],
)
def test_out_naming_an_existing_file_is_one_line(tmp_path, command):
    taken = tmp_path / "taken"
    taken.write_text("mine")
    out = taken / "x.png" if command[0] == "render" else taken
    line = one_error_line(idfra(*command, "--out", str(out)))
    assert f"{taken}: is a file, not a folder" in line
    assert taken.read_text() == "mine"


def test_render_out_naming_a_folder_is_one_line(tmp_path):
    line = one_error_line(idfra("render", str(EXAMPLE), "--out", str(tmp_path)))
    assert f"{tmp_path}: is a folder, not a file" in line


def test_files_are_private_unless_shareable(tmp_path):
    private, shared = tmp_path / "private.png", tmp_path / "shared.png"
    assert idfra("render", str(EXAMPLE), "--out", str(private)).returncode == 0
    assert idfra("--shareable", "render", str(EXAMPLE), "--out", str(shared)).returncode == 0
    assert stat.S_IMODE(private.stat().st_mode) == 0o600
    assert stat.S_IMODE(shared.stat().st_mode) == 0o644
    assert idfra("render", str(EXAMPLE), "--out", str(private)).returncode == 0
    assert stat.S_IMODE(private.stat().st_mode) == 0o600  # the process-wide switch reset
