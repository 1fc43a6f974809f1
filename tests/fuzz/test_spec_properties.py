"""Properties of the experiment spec reader: any file gives a spec or one line naming it.

A valid spec loads from its own folder, whatever the working directory, and its stored
form (the experiment directory's copy) reads back to the same spec; a spec with one wrong
key is refused naming that key (or loads, where the wrong value happens to be valid); any
damaged file is one line naming the file, and ``idfra experiment run --dry-run`` keeps the
exit-code contract on it.
"""

from __future__ import annotations

import os
import tempfile
from pathlib import Path

from hypothesis import given, settings

from idfra.errors import InputError
from idfra.experiment import load_spec, parse_spec
from idfra.experiment.record import spec_json
from tests.cli_runner import idfra_in_process as idfra
from tests.fuzz import spec_strategies as sz
from tests.fuzz import strategies as fz
from tests.fuzz.test_cli_properties import _assert_contract

# a spec resolves its targets' block sets and distractor pools: fewer examples than a plan's
SPEC_FUZZ = settings(fz.FUZZ, max_examples=max(1, fz.FUZZ.max_examples // 10))
MAX_MESSAGE = 600  # a path, a key, the paper's target names at most


def _write(folder: Path, data: bytes, files: dict[str, str]) -> Path:
    for name, text in files.items():
        (folder / name).parent.mkdir(parents=True, exist_ok=True)
        (folder / name).write_text(text)
    path = folder / "spec" / "exp.toml"
    path.parent.mkdir(exist_ok=True)
    path.write_bytes(data)
    return path


def _in_spec_folder(files: dict[str, str]) -> dict[str, str]:
    return {f"spec/{name}": text for name, text in files.items()}


@SPEC_FUZZ
@given(sz.valid_spec())
def test_a_valid_spec_loads_from_any_directory_and_its_stored_copy_reads_back(case):
    with tempfile.TemporaryDirectory() as folder:
        text = sz.toml_document(case.data).encode()
        path = _write(Path(folder), text, _in_spec_folder(case.files))
        here = os.getcwd()
        try:
            os.chdir(folder)  # not the spec's folder
            spec = load_spec(path.relative_to(folder))
        finally:
            os.chdir(here)
        stored = spec_json(spec)
        assert parse_spec(stored) == spec  # what evaluate and resume read, from here
        assert 0 <= spec.seed < 2**32 and spec.seed == case.data["seed"]
        for entry in spec.target_entries():
            if entry.target == "tower":
                assert entry.blocks == str((path.parent / sz.SET_FILE).resolve())
        if case.files.get(sz.VERDICTS_FILE):
            assert spec.iterations.manual_file == (path.parent / sz.VERDICTS_FILE).resolve()


@SPEC_FUZZ
@given(sz.broken_spec())
def test_a_spec_with_one_wrong_key_is_refused_naming_it(case):
    with tempfile.TemporaryDirectory() as folder:
        text = sz.toml_document(case.data).encode()
        path = _write(Path(folder), text, _in_spec_folder(case.files))
        try:
            load_spec(path)
        except InputError as exc:
            message = str(exc)
            assert "\n" not in message and len(message) < MAX_MESSAGE, message
            named = message.startswith(f"{path}: {case.key}")
            dependent = case.key == "targets" and "feasibility.targets" in message
            verdicts = case.key == "iterations.judge" and "missing.csv" in message
            assert named or dependent or verdicts, (case.key, message)


@SPEC_FUZZ
@given(sz.spec_file())
def test_any_spec_file_gives_a_spec_or_one_line_naming_a_file(drawn):
    data, files = drawn
    with tempfile.TemporaryDirectory() as folder:
        path = _write(Path(folder), data, _in_spec_folder(files))
        try:
            load_spec(path)
        except InputError as exc:
            message = str(exc)
            assert "\n" not in message and len(message) < MAX_MESSAGE, message
            assert message.startswith((str(path), "iterations.judge: ")), message


@SPEC_FUZZ
@given(sz.spec_file())
def test_a_dry_run_of_any_spec_file_keeps_the_exit_code_contract(drawn):
    data, files = drawn
    with tempfile.TemporaryDirectory() as folder:
        path = _write(Path(folder), data, _in_spec_folder(files))
        out = Path(folder) / "out"
        done = idfra("experiment", "run", str(path), "--out", str(out), "--dry-run", "--json")
        assert not out.exists()  # a dry run starts nothing
    assert done.returncode in (0, 2), done.stderr
    _assert_contract(done, json_out=True)
