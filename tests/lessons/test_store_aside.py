"""A lessons file that is not a lessons database is set aside under a UTC time stamp with its
WAL and shared-memory files, and by default the one-line warning goes to stderr."""

from __future__ import annotations

import calendar
import re
import sqlite3
import time
from pathlib import Path

import pytest

from idfra.errors import InputError
from idfra.lessons import LessonStore

GARBAGE = b"\x00garbage, not SQLite" * 64


def test_a_newer_database_another_process_has_open_goes_aside_whole_under_a_utc_stamp(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    path = tmp_path / "l.sqlite"
    other = sqlite3.connect(path, isolation_level=None)  # its rows are still in the WAL
    other.execute("PRAGMA journal_mode=WAL")
    other.execute("CREATE TABLE kept (x)")
    other.execute("INSERT INTO kept VALUES (42)")
    other.execute("PRAGMA user_version=7")
    monkeypatch.setenv("TZ", "JST-9")  # local time 9 hours ahead: the stamp stays UTC
    time.tzset()
    try:
        before = int(time.time())
        LessonStore(path, warn=lambda message: None).close()
        after = int(time.time())
    finally:
        monkeypatch.delenv("TZ")
        time.tzset()
        other.close()
    [aside] = tmp_path.glob("l.sqlite.corrupt-*[0-9]")
    found = re.fullmatch(r"l\.sqlite\.corrupt-(\d{8}-\d{6})", aside.name)
    assert found is not None, aside.name
    stamp = calendar.timegm(time.strptime(found.group(1), "%Y%m%d-%H%M%S"))
    assert before <= stamp <= after
    # the WAL and shared memory went with it: the set-aside database keeps its rows
    assert sorted(p.name for p in tmp_path.glob(f"{aside.name}*")) == [
        aside.name,
        f"{aside.name}-shm",
        f"{aside.name}-wal",
    ]
    kept = sqlite3.connect(aside)
    try:
        assert kept.execute("SELECT x FROM kept").fetchall() == [(42,)]
    finally:
        kept.close()
    with LessonStore(path) as store:  # the empty one that took its place
        assert store.lessons() == []


def test_the_warning_goes_to_stderr_by_default(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    path = tmp_path / "l.sqlite"
    path.write_bytes(GARBAGE)
    LessonStore(path).close()
    out, err = capsys.readouterr()
    assert out == ""
    assert err.startswith(f"warning: {path} is not a readable lessons database (")
    assert err.endswith(" and started an empty one\n") and err.count("\n") == 1


def test_a_folder_where_the_file_should_be_is_bad_input_not_set_aside(tmp_path: Path) -> None:
    path = tmp_path / "l.sqlite"
    path.mkdir()
    with pytest.raises(InputError) as caught:
        LessonStore(path, warn=lambda message: None)
    assert str(caught.value) == (
        f"{path}: cannot open the lessons database (unable to open database file)"
    )
    assert path.is_dir() and list(tmp_path.iterdir()) == [path]


def test_a_database_of_other_tables_is_set_aside_with_a_warning(tmp_path: Path) -> None:
    path = tmp_path / "l.sqlite"
    other = sqlite3.connect(path)
    other.execute("CREATE TABLE evidence (something TEXT)")  # no lesson_id to index
    other.commit()
    other.close()
    warnings: list[str] = []
    with LessonStore(path, warn=warnings.append) as store:
        assert store.lessons() == []
    [warning] = warnings
    assert "(no such column: lesson_id)" in warning and "moved it to l.sqlite.corrupt-" in warning
