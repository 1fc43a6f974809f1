"""Atomic writes and run directory names."""

from __future__ import annotations

import json
import re
from pathlib import Path

import pytest

from idfra import storage
from idfra.storage import default_run_dir, slugify, write_bytes_atomic, write_json_atomic


@pytest.mark.parametrize(
    ("text", "slug"),
    [("Taj Mahal's", "taj-mahal-s"), ("giraffe", "giraffe"), ("  Ceiling-Fan ", "ceiling-fan")],
)
def test_slugify_keeps_letters_and_digits_and_joins_the_rest(text: str, slug: str) -> None:
    assert slugify(text) == slug


def test_slugify_of_nothing_usable_is_the_fallback() -> None:
    assert slugify("???") == "run"
    assert slugify("", fallback="plan") == "plan"


def test_default_run_dir_is_time_then_kind_then_slug() -> None:
    path = default_run_dir("Taj Mahal", kind="bloxnet")
    assert path.parent == storage.RUNS_ROOT
    assert re.fullmatch(r"\d{8}T\d{6}Z-bloxnet-taj-mahal", path.name)
    assert re.fullmatch(r"\d{8}T\d{6}Z-giraffe", default_run_dir("giraffe").name)


def test_write_bytes_atomic_creates_parents_and_leaves_no_temporary(tmp_path: Path) -> None:
    path = tmp_path / "a" / "b" / "file.bin"
    write_bytes_atomic(path, b"first")
    write_bytes_atomic(path, b"second")
    assert path.read_bytes() == b"second"
    assert sorted(p.name for p in path.parent.iterdir()) == ["file.bin"]


def test_a_failed_write_keeps_the_old_file_and_no_temporary(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    path = tmp_path / "file.json"
    write_json_atomic(path, {"old": 1})

    def broken_replace(src: str, dst: str) -> None:
        raise OSError("disk full")

    monkeypatch.setattr(storage.os, "replace", broken_replace)
    with pytest.raises(OSError, match="disk full"):
        write_json_atomic(path, {"new": 2})
    assert json.loads(path.read_text()) == {"old": 1}
    assert [p.name for p in tmp_path.iterdir()] == ["file.json"]


def test_write_json_atomic_is_indented_utf8_and_refuses_nan(tmp_path: Path) -> None:
    path = tmp_path / "x.json"
    write_json_atomic(path, {"name": "Taj Mahal ☾", "n": 1})
    text = path.read_text(encoding="utf-8")
    assert text.endswith("\n") and "☾" in text and '\n  "n": 1' in text
    with pytest.raises(ValueError):
        write_json_atomic(path, {"bad": float("nan")})
    assert json.loads(path.read_text(encoding="utf-8"))["n"] == 1
