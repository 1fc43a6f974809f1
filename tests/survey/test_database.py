"""The survey database: pragmas, schema version, and what it refuses."""

from __future__ import annotations

import sqlite3
from pathlib import Path

import pytest

from idfra.errors import InputError
from idfra.survey import SCHEMA_VERSION, SurveyDatabase, load_pairs, open_existing
from idfra.survey.database import DuplicateVote


def test_database_is_wal_with_full_sync_and_a_schema_version(tmp_path: Path):
    db = SurveyDatabase(tmp_path / "v.sqlite")
    try:
        for conn in (db.writer, db.reader):
            assert conn.execute("PRAGMA journal_mode").fetchone()[0] == "wal"
            assert conn.execute("PRAGMA synchronous").fetchone()[0] == 2  # FULL
            assert conn.execute("PRAGMA foreign_keys").fetchone()[0] == 1
        assert db.schema_version() == SCHEMA_VERSION == 2
    finally:
        db.close()
    reopened = SurveyDatabase(tmp_path / "v.sqlite")  # opening again migrates nothing twice
    try:
        rows = reopened.conn.execute("SELECT version FROM schema_version").fetchall()
        assert rows == [(SCHEMA_VERSION,)]
    finally:
        reopened.close()


def test_a_database_from_a_newer_version_is_refused(tmp_path: Path):
    path = tmp_path / "v.sqlite"
    SurveyDatabase(path).close()
    with sqlite3.connect(path) as conn:
        conn.execute("UPDATE schema_version SET version = ?", (SCHEMA_VERSION + 1,))
    with pytest.raises(InputError, match="newer idfra"):
        SurveyDatabase(path)


def test_a_file_that_is_no_database_is_bad_input(tmp_path: Path):
    path = tmp_path / "v.sqlite"
    path.write_bytes(b"this is not sqlite " * 100)
    with pytest.raises(InputError, match="not a usable survey database"):
        SurveyDatabase(path)
    with pytest.raises(InputError, match="no such survey database"):
        open_existing(tmp_path / "absent.sqlite")
    with pytest.raises(InputError, match="does not exist"):
        SurveyDatabase(tmp_path / "no" / "folder.sqlite")


def test_a_pair_id_whose_methods_changed_is_refused(pairs_file: Path, tmp_path: Path):
    pairs = load_pairs(pairs_file)
    db = SurveyDatabase(tmp_path / "v.sqlite")
    try:
        db.register_pairs(pairs.pairs)
        db.register_pairs(pairs.pairs)  # the same pairs again: fine
        first = pairs.pairs[0]
        flipped = type(first)(
            first.id, first.target, first.run, first.right_method, first.left_method,
            first.right, first.left,
        )  # fmt: skip
        with pytest.raises(InputError, match=f"pair '{first.id}'"):
            db.register_pairs([flipped])
    finally:
        db.close()


def test_the_database_itself_refuses_a_second_vote(pairs_file: Path, tmp_path: Path):
    db = SurveyDatabase(tmp_path / "v.sqlite")
    try:
        db.register_pairs(load_pairs(pairs_file).pairs)
        participant, _ = db.add_participant()
        db.add_vote(participant, "giraffe-0", "left", False, "idfra")
        with pytest.raises(DuplicateVote):
            db.add_vote(participant, "giraffe-0", "right", False, "bloxnet")
        assert len(db.votes()) == 1
    finally:
        db.close()


def test_a_version_1_database_gains_the_invites_table_and_keeps_its_votes(
    pairs_file: Path, tmp_path: Path
):
    path = tmp_path / "v.sqlite"
    db = SurveyDatabase(path)
    try:
        db.register_pairs(load_pairs(pairs_file).pairs)
        participant, _ = db.add_participant()
        db.add_vote(participant, "giraffe-0", "left", False, "idfra")
    finally:
        db.close()
    with sqlite3.connect(path) as conn:  # back to what version 1 wrote
        conn.execute("DROP TABLE invites")
        conn.execute("UPDATE schema_version SET version = 1")
    reopened = SurveyDatabase(path)
    try:
        assert reopened.schema_version() == 2
        assert [(v.participant, v.pair) for v in reopened.votes()] == [(participant, "giraffe-0")]
        codes = reopened.add_invites(2)
        assert reopened.invite_counts() == (2, 0)
        reopened.add_participant(codes[0])
        assert reopened.invite_counts() == (2, 1)
    finally:
        reopened.close()
