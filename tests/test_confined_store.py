"""The stores' shared preamble: the root as given, a missing file's one line, lenient models."""

from __future__ import annotations

from pathlib import Path

import pytest

from idfra.baseline.run_files import BloxNetStore, Usage
from idfra.confined import ConfinedStore, LenientModel
from idfra.errors import InputError
from idfra.experiment.store import ExperimentStore
from idfra.pipeline.run_files import RunStore


def test_each_store_says_which_file_is_missing_in_one_line(tmp_path: Path):
    cases = [
        (lambda: BloxNetStore(tmp_path).load_summary(),
         f"{tmp_path}: not a Blox-Net run directory (no bloxnet.json)"),
        (lambda: ExperimentStore(tmp_path).load_record(),
         f"{tmp_path}: not an experiment directory (no experiment.json)"),
        (lambda: RunStore(tmp_path).load_summary(),
         f"{tmp_path / 'run.json'}: not a run summary (no such file)"),
    ]  # fmt: skip
    for load, message in cases:
        with pytest.raises(InputError) as caught:
            load()
        assert str(caught.value) == message


def test_required_passes_a_found_model_through_and_keeps_the_root_as_given():
    store = ConfinedStore(Path("runs/a"))
    assert store.root == Path("runs/a") and store.files.root == Path("runs/a")
    usage = Usage(calls=2)
    assert store.required(usage, "never said") is usage


def test_a_lenient_model_keeps_the_keys_it_does_not_name():
    usage = Usage.model_validate({"calls": 3, "cost_usd": 0.5, "newer_key": [1]})
    assert isinstance(usage, LenientModel)
    assert usage.model_dump() == {"calls": 3, "cost_usd": 0.5, "newer_key": [1]}
