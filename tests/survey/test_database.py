"""The survey database: pragmas, schema version, and what it refuses."""

from __future__ import annotations

import re
import sqlite3
from collections.abc import Iterator
from datetime import datetime, timedelta
from pathlib import Path

import pytest

from idfra.errors import InputError
from idfra.survey import SCHEMA_VERSION, SurveyDatabase, load_pairs, open_existing
from idfra.survey.database import DuplicateVote, InviteRefused


@pytest.fixture
def db(tmp_path: Path) -> Iterator[SurveyDatabase]:
    """A new survey database in the test's folder, closed after the test."""
    database = SurveyDatabase(tmp_path / "v.sqlite")
    try:
        yield database
    finally:
        database.close()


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


def test_a_pair_id_whose_methods_changed_is_refused(db: SurveyDatabase, pairs_file: Path):
    pairs = load_pairs(pairs_file)
    db.register_pairs(pairs.pairs)
    db.register_pairs(pairs.pairs)  # the same pairs again: fine
    first = pairs.pairs[0]
    flipped = type(first)(
        first.id, first.target, first.run, first.right_method, first.left_method,
        first.right, first.left,
    )  # fmt: skip
    with pytest.raises(InputError, match=f"pair '{first.id}'"):
        db.register_pairs([flipped])


def test_the_database_itself_refuses_a_second_vote(db: SurveyDatabase, pairs_file: Path):
    db.register_pairs(load_pairs(pairs_file).pairs)
    participant, _ = db.add_participant()
    db.add_vote(participant, "giraffe-0", "left", False, "idfra")
    with pytest.raises(DuplicateVote):
        db.add_vote(participant, "giraffe-0", "right", False, "bloxnet")
    assert len(db.votes()) == 1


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


def test_both_connections_wait_ten_seconds_for_a_lock(db: SurveyDatabase):
    for conn in (db.writer, db.reader):
        assert conn.execute("PRAGMA busy_timeout").fetchone()[0] == 10_000  # ms


def test_votes_are_read_back_with_every_field_in_the_order_they_came(
    db: SurveyDatabase, pairs_file: Path
):
    db.register_pairs(load_pairs(pairs_file).pairs)
    first, _ = db.add_participant()
    second, _ = db.add_participant()
    assert db.add_vote(first, "house-1", "right", True, "idfra") == 1
    assert db.add_vote(second, "giraffe-0", "left", False, "bloxnet") == 2
    assert db.add_vote(first, "giraffe-0", "left", False, "idfra") == 3
    votes = db.votes()
    assert [
        (v.id, v.participant, v.pair, v.target, v.choice, v.swapped, v.method) for v in votes
    ] == [
        (1, first, "house-1", "house", "right", True, "idfra"),
        (2, second, "giraffe-0", "giraffe", "left", False, "bloxnet"),
        (3, first, "giraffe-0", "giraffe", "left", False, "idfra"),
    ]
    swapped = db.conn.execute("SELECT swapped FROM votes ORDER BY id").fetchall()
    assert swapped == [(1,), (0,), (0,)]
    for vote in votes:  # UTC, to the millisecond
        assert datetime.fromisoformat(vote.created_at).utcoffset() == timedelta(0)
        assert re.fullmatch(r"\d{4}-\d\d-\d\dT\d\d:\d\d:\d\d\.\d{3}\+00:00", vote.created_at)
    assert db.voted_pairs(first) == {"house-1", "giraffe-0"}
    assert db.voted_pairs(second) == {"giraffe-0"}
    assert db.voted_pairs("nobody") == set()


def test_a_participant_s_seed_is_kept_and_an_unknown_one_has_none(db: SurveyDatabase):
    token, seed = db.add_participant()
    assert db.participant_seed(token) == seed
    assert db.participant_seed("nobody") is None
    assert len(token) == 24  # 18 random bytes, URL-safe base64
    stored = db.conn.execute("SELECT id, seed, created_at FROM participants").fetchall()
    assert [(row[0], row[1]) for row in stored] == [(token, seed)]
    assert stored[0][2].endswith("+00:00")


def test_a_vote_of_no_participant_is_an_integrity_error_not_a_duplicate(
    db: SurveyDatabase, pairs_file: Path
):
    db.register_pairs(load_pairs(pairs_file).pairs)
    with pytest.raises(sqlite3.IntegrityError, match="FOREIGN KEY"):
        db.add_vote("nobody", "giraffe-0", "left", False, "idfra")
    assert db.votes() == []


def test_a_batch_whose_job_fails_unexpectedly_commits_nothing(db: SurveyDatabase, pairs_file: Path):
    db.register_pairs(load_pairs(pairs_file).pairs)
    person, _ = db.add_participant()

    def broken(conn: sqlite3.Connection) -> None:
        raise KeyError("broken job")

    with pytest.raises(KeyError, match="broken job"):
        db.write_batch([db.vote_job(person, "giraffe-0", "left", False, "idfra"), broken])
    assert db.votes() == []
    assert db.add_vote(person, "giraffe-0", "left", False, "idfra") == 1  # nothing kept
    outcomes = db.write_batch(
        [
            db.vote_job(person, "giraffe-0", "right", False, "bloxnet"),
            db.vote_job(person, "house-0", "right", False, "bloxnet"),
        ]
    )
    assert isinstance(outcomes[0].error, DuplicateVote) and outcomes[0].value is None
    assert outcomes[1].error is None and outcomes[1].value == 2
    assert str(outcomes[0].error) == f"{person} already voted on giraffe-0"


def test_pairs_are_listed_in_the_order_first_served_with_their_images(
    db: SurveyDatabase, pairs_file: Path
):
    pairs = load_pairs(pairs_file)
    db.register_pairs(pairs.pairs[3:])
    db.register_pairs(pairs.pairs)
    order = [*pairs.pairs[3:], *pairs.pairs[:3]]
    assert db.pair_methods() == [(p.target, p.left_method, p.right_method) for p in order]
    stored = db.conn.execute("SELECT * FROM pairs ORDER BY rowid").fetchall()
    assert stored == [
        (p.id, p.target, p.run, p.left_method, p.right_method, p.left.key, p.right.key)
        for p in order
    ]


def test_an_invite_is_spent_by_the_participant_it_made(db: SurveyDatabase):
    codes = db.add_invites(3)
    assert len(set(codes)) == 3 and all(len(code) == 12 for code in codes)
    token, _ = db.add_participant(codes[1])
    rows = db.conn.execute(
        "SELECT code, participant, used_at IS NOT NULL FROM invites ORDER BY code"
    ).fetchall()
    assert rows == sorted([(codes[0], None, 0), (codes[1], token, 1), (codes[2], None, 0)])
    joined = db.conn.execute("SELECT created_at FROM participants").fetchone()[0]
    used = db.conn.execute("SELECT used_at FROM invites WHERE code = ?", (codes[1],))
    assert used.fetchone()[0] == joined
    with pytest.raises(InviteRefused) as used_twice:
        db.add_participant(codes[1])
    assert str(used_twice.value) == "this invitation code has already been used"
    assert used_twice.value.used is True
    with pytest.raises(InviteRefused) as unknown:
        db.add_participant("no-such-code")
    assert str(unknown.value) == "this invitation code is not known"
    assert unknown.value.used is False
    assert db.invite_counts() == (3, 1)
    assert db.conn.execute("SELECT COUNT(*) FROM participants").fetchone()[0] == 1


def test_an_existing_database_is_opened_with_its_votes(pairs_file: Path, tmp_path: Path):
    path = tmp_path / "v.sqlite"
    db = SurveyDatabase(path)
    db.register_pairs(load_pairs(pairs_file).pairs)
    person, _ = db.add_participant()
    db.add_vote(person, "shark-1", "left", True, "bloxnet")
    db.close()
    reopened = open_existing(path)
    try:
        assert reopened.path == path
        assert [(v.participant, v.pair, v.method) for v in reopened.votes()] == [
            (person, "shark-1", "bloxnet")
        ]
    finally:
        reopened.close()
