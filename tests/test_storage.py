"""Atomic writes and run directory names; run files private by default, durable where asked."""

from __future__ import annotations

import json
import os
import re
import stat
from collections.abc import Iterator
from pathlib import Path

import pytest

from idfra import storage
from idfra.storage import (
    append_text,
    clear_dir,
    create_new_dir,
    default_run_dir,
    set_shareable,
    slugify,
    write_bytes_atomic,
    write_json_atomic,
)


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


def _mode(path: Path) -> int:
    return stat.S_IMODE(path.stat().st_mode)


@pytest.fixture
def shareable() -> Iterator[None]:
    set_shareable(True)
    yield
    set_shareable(False)


def test_every_file_and_new_folder_is_owner_only(tmp_path):
    write_json_atomic(tmp_path / "run" / "iterations" / "00" / "plan.json", {"a": 1})
    append_text(tmp_path / "run" / "llm" / "calls.jsonl", "{}\n")
    for folder in ("run", "run/iterations", "run/iterations/00", "run/llm"):
        assert _mode(tmp_path / folder) == 0o700, folder
    assert _mode(tmp_path / "run/iterations/00/plan.json") == 0o600
    assert _mode(tmp_path / "run/llm/calls.jsonl") == 0o600


def test_shareable_runs_are_readable_by_others(tmp_path, shareable):
    write_bytes_atomic(tmp_path / "run" / "a.bin", b"x")
    append_text(tmp_path / "run" / "b.jsonl", "{}\n")
    old_umask = os.umask(0)
    os.umask(old_umask)
    assert _mode(tmp_path / "run") == 0o755 & ~old_umask
    assert _mode(tmp_path / "run" / "a.bin") == 0o644
    assert _mode(tmp_path / "run" / "b.jsonl") == 0o644 & ~old_umask


def test_a_failed_write_leaves_the_old_file_and_no_temporary(tmp_path):
    path = tmp_path / "plan.json"
    write_json_atomic(path, {"v": 1})
    with pytest.raises(ValueError):
        write_json_atomic(path, {"v": float("nan")})
    assert path.read_text() == '{\n  "v": 1\n}\n'
    assert [p.name for p in tmp_path.iterdir()] == ["plan.json"]


def test_a_durable_write_fsyncs_the_file_and_its_folder(tmp_path, monkeypatch):
    synced: list[str] = []
    real_fsync = os.fsync

    def fsync(fd: int) -> None:
        synced.append(os.readlink(f"/proc/self/fd/{fd}"))
        real_fsync(fd)

    monkeypatch.setattr(storage.os, "fsync", fsync)
    write_json_atomic(tmp_path / "plain.json", {})
    assert synced == []
    write_json_atomic(tmp_path / "marker.json", {}, durable=True)
    assert len(synced) == 2
    assert Path(synced[0]).parent == tmp_path  # the temporary file, before the rename
    assert Path(synced[1]) == tmp_path


def test_runs_started_in_the_same_second_get_their_own_folders(tmp_path):
    wanted = tmp_path / "runs" / "20260101T000000Z-giraffe"
    first = create_new_dir(wanted)
    second = create_new_dir(wanted)
    third = create_new_dir(wanted)
    assert first == wanted
    assert second.name == "20260101T000000Z-giraffe-2"
    assert third.name == "20260101T000000Z-giraffe-3"
    assert _mode(second) == 0o700


def test_clearing_a_folder_removes_files_and_subfolders_of_an_earlier_attempt(tmp_path):
    folder = tmp_path / "iterations" / "01"
    (folder / "keyframes").mkdir(parents=True)
    (folder / "keyframes" / "k0.png").write_bytes(b"png")
    (folder / "feedback.json").write_text("{}")
    clear_dir(folder)
    assert folder.is_dir()
    assert list(folder.iterdir()) == []
    clear_dir(tmp_path / "new")
    assert (tmp_path / "new").is_dir()
