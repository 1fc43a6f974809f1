"""The survey's SQLite database: participants, the pairs they see, and their votes.

Opened in WAL mode with ``synchronous=FULL``, so a vote whose commit returned is on disk
even if the server is killed the next instant. The schema carries its version in
``schema_version``; ``MIGRATIONS[n]`` takes a database from version n to n + 1.
"""

from __future__ import annotations

import secrets
import sqlite3
import threading
from collections.abc import Callable
from dataclasses import dataclass
from datetime import UTC, datetime
from pathlib import Path
from typing import Any

from idfra.config import SURVEY_INVITE_BYTES
from idfra.errors import InputError
from idfra.survey.pairs import Pair

BUSY_TIMEOUT_S = 10.0
PARTICIPANT_TOKEN_BYTES = 18  # 144 bits: not guessable

MIGRATIONS: list[str] = [
    # 0 -> 1
    """
    CREATE TABLE pairs (
        id TEXT PRIMARY KEY,
        target TEXT NOT NULL,
        run INTEGER NOT NULL,
        left_method TEXT NOT NULL,
        right_method TEXT NOT NULL,
        left_image TEXT NOT NULL,
        right_image TEXT NOT NULL
    );
    CREATE TABLE participants (
        id TEXT PRIMARY KEY,
        seed INTEGER NOT NULL,
        created_at TEXT NOT NULL
    );
    CREATE TABLE votes (
        id INTEGER PRIMARY KEY AUTOINCREMENT,
        participant TEXT NOT NULL REFERENCES participants(id),
        pair TEXT NOT NULL REFERENCES pairs(id),
        choice TEXT NOT NULL CHECK (choice IN ('left', 'right')),
        swapped INTEGER NOT NULL CHECK (swapped IN (0, 1)),
        method TEXT NOT NULL,
        created_at TEXT NOT NULL,
        UNIQUE (participant, pair)
    );
    CREATE INDEX votes_by_pair ON votes(pair);
    """,
    # 1 -> 2
    """
    CREATE TABLE invites (
        code TEXT PRIMARY KEY,
        created_at TEXT NOT NULL,
        participant TEXT UNIQUE REFERENCES participants(id),
        used_at TEXT
    );
    """,
]
SCHEMA_VERSION = len(MIGRATIONS)


class Refused(Exception):
    """A write the data itself refuses; it fails alone, the rest of its batch commits."""


class DuplicateVote(Refused):
    """The participant has already voted on this pair."""


class InviteRefused(Refused):
    """An invitation code that is not known, or that has already been used."""

    def __init__(self, message: str, *, used: bool) -> None:
        super().__init__(message)
        self.used = used


@dataclass(frozen=True)
class Vote:
    id: int
    participant: str
    pair: str
    target: str
    choice: str  # the side clicked, as the participant saw it
    swapped: bool  # the participant saw the pairs file's right image on the left
    method: str  # the method whose design was chosen
    created_at: str


def _now() -> str:
    return datetime.now(UTC).isoformat(timespec="milliseconds")


WriteJob = Callable[[sqlite3.Connection], Any]


@dataclass(frozen=True)
class JobOutcome:
    value: Any = None
    error: Exception | None = None


def _connect(path: Path) -> sqlite3.Connection:
    conn = sqlite3.connect(
        path, timeout=BUSY_TIMEOUT_S, isolation_level=None, check_same_thread=False
    )
    conn.execute("PRAGMA journal_mode=WAL")
    conn.execute("PRAGMA synchronous=FULL")
    conn.execute("PRAGMA foreign_keys=ON")
    return conn


class SurveyDatabase:
    """A writing and a reading connection, each used under its own lock.

    Writes go through ``write_batch``: several jobs in one transaction, so one fsync
    covers every vote that arrived while the previous commit was on its way to disk (the
    server's group commit). Reads never wait for a commit: WAL lets them run beside it.
    """

    def __init__(self, path: Path) -> None:
        self.path = Path(path)
        if not self.path.parent.is_dir():
            raise InputError(f"{self.path}: the folder for the database does not exist")
        self._write_lock = threading.Lock()
        self._read_lock = threading.Lock()
        try:
            self.writer = _connect(self.path)
            self._migrate()
            self.reader = _connect(self.path)
        except sqlite3.DatabaseError as exc:
            raise InputError(f"{self.path}: not a usable survey database ({exc})") from None

    @property
    def conn(self) -> sqlite3.Connection:
        """The reading connection (for pragmas and queries)."""
        return self.reader

    def close(self) -> None:
        with self._write_lock, self._read_lock:
            self.reader.close()
            self.writer.close()

    def write_batch(self, jobs: list[WriteJob]) -> list[JobOutcome]:
        """Run every job in one transaction; a job's expected failure (a duplicate vote)
        is its outcome and does not undo the others."""
        outcomes = []
        with self._write_lock:
            self.writer.execute("BEGIN IMMEDIATE")
            try:
                for job in jobs:
                    try:
                        outcomes.append(JobOutcome(value=job(self.writer)))
                    except Refused as exc:
                        outcomes.append(JobOutcome(error=exc))
            except BaseException:
                self.writer.execute("ROLLBACK")
                raise
            self.writer.execute("COMMIT")
        return outcomes

    def write(self, job: WriteJob) -> Any:
        outcome = self.write_batch([job])[0]
        if outcome.error is not None:
            raise outcome.error
        return outcome.value

    def schema_version(self) -> int:
        with self._read_lock:
            row = self.reader.execute("SELECT version FROM schema_version").fetchone()
        return int(row[0]) if row else 0

    def _migrate(self) -> None:
        def migrate(conn: sqlite3.Connection) -> None:
            conn.execute("CREATE TABLE IF NOT EXISTS schema_version (version INTEGER NOT NULL)")
            row = conn.execute("SELECT version FROM schema_version").fetchone()
            version = int(row[0]) if row else 0
            if version > SCHEMA_VERSION:
                raise InputError(
                    f"{self.path}: written by a newer idfra (schema version {version}, "
                    f"this one knows up to {SCHEMA_VERSION})"
                )
            for step in MIGRATIONS[version:]:
                for statement in step.split(";"):
                    if statement.strip():
                        conn.execute(statement)
            conn.execute("DELETE FROM schema_version")
            conn.execute("INSERT INTO schema_version (version) VALUES (?)", (SCHEMA_VERSION,))

        self.write(migrate)

    def register_pairs(self, pairs: list[Pair]) -> None:
        """Record the pairs being served; a pair id that now means something else is an error
        (its votes would be counted for the wrong methods)."""

        def register(conn: sqlite3.Connection) -> None:
            for pair in pairs:
                row = (pair.target, pair.run, pair.left_method, pair.right_method)
                known = conn.execute(
                    "SELECT target, run, left_method, right_method FROM pairs WHERE id = ?",
                    (pair.id,),
                ).fetchone()
                if known is None:
                    conn.execute(
                        "INSERT INTO pairs VALUES (?, ?, ?, ?, ?, ?, ?)",
                        (pair.id, *row, pair.left.key, pair.right.key),
                    )
                elif tuple(known) != row:
                    raise InputError(
                        f"{self.path}: pair {pair.id!r} was {tuple(known)} when votes began and "
                        f"is {row} in the pairs file now"
                    )

        self.write(register)

    @staticmethod
    def participant_job(invite: str | None = None) -> tuple[WriteJob, str, int]:
        """A job adding a new participant, with the token and seed it will store; with an
        ``invite``, the code is spent by this participant in the same transaction
        (``InviteRefused`` when it is unknown or already spent)."""
        token = secrets.token_urlsafe(PARTICIPANT_TOKEN_BYTES)
        seed = secrets.randbits(62)

        def add(conn: sqlite3.Connection) -> None:
            if invite is not None:
                row = conn.execute(
                    "SELECT participant FROM invites WHERE code = ?", (invite,)
                ).fetchone()
                if row is None:
                    raise InviteRefused("this invitation code is not known", used=False)
                if row[0] is not None:
                    raise InviteRefused("this invitation code has already been used", used=True)
            now = _now()
            conn.execute("INSERT INTO participants VALUES (?, ?, ?)", (token, seed, now))
            if invite is not None:
                conn.execute(
                    "UPDATE invites SET participant = ?, used_at = ? WHERE code = ?",
                    (token, now, invite),
                )

        return add, token, seed

    def add_participant(self, invite: str | None = None) -> tuple[str, int]:
        job, token, seed = self.participant_job(invite)
        self.write(job)
        return token, seed

    def add_invites(self, count: int) -> list[str]:
        """``count`` new single-use invitation codes, stored and returned."""
        codes = [secrets.token_urlsafe(SURVEY_INVITE_BYTES) for _ in range(count)]

        def add(conn: sqlite3.Connection) -> None:
            now = _now()
            conn.executemany(
                "INSERT INTO invites (code, created_at) VALUES (?, ?)", [(c, now) for c in codes]
            )

        self.write(add)
        return codes

    def invite_counts(self) -> tuple[int, int]:
        """(invitation codes made, codes used)."""
        with self._read_lock:
            row = self.reader.execute("SELECT COUNT(*), COUNT(participant) FROM invites").fetchone()
        return int(row[0]), int(row[1])

    @staticmethod
    def vote_job(participant: str, pair: str, choice: str, swapped: bool, method: str) -> WriteJob:
        """A job storing one vote (its id); ``DuplicateVote`` for a second vote on a pair."""

        def add(conn: sqlite3.Connection) -> int:
            try:
                cursor = conn.execute(
                    "INSERT INTO votes (participant, pair, choice, swapped, method, created_at) "
                    "VALUES (?, ?, ?, ?, ?, ?)",
                    (participant, pair, choice, int(swapped), method, _now()),
                )
            except sqlite3.IntegrityError as exc:
                if "UNIQUE" in str(exc):
                    raise DuplicateVote(f"{participant} already voted on {pair}") from None
                raise
            return int(cursor.lastrowid or 0)

        return add

    def add_vote(self, participant: str, pair: str, choice: str, swapped: bool, method: str) -> int:
        return int(self.write(self.vote_job(participant, pair, choice, swapped, method)))

    def participant_seed(self, participant: str) -> int | None:
        with self._read_lock:
            row = self.reader.execute(
                "SELECT seed FROM participants WHERE id = ?", (participant,)
            ).fetchone()
        return None if row is None else int(row[0])

    def voted_pairs(self, participant: str) -> set[str]:
        with self._read_lock:
            rows = self.reader.execute(
                "SELECT pair FROM votes WHERE participant = ?", (participant,)
            ).fetchall()
        return {r[0] for r in rows}

    def votes(self) -> list[Vote]:
        with self._read_lock:
            rows = self.reader.execute(
                "SELECT v.id, v.participant, v.pair, p.target, v.choice, v.swapped, v.method, "
                "v.created_at FROM votes v JOIN pairs p ON p.id = v.pair ORDER BY v.id"
            ).fetchall()
        return [Vote(r[0], r[1], r[2], r[3], r[4], bool(r[5]), r[6], r[7]) for r in rows]

    def pair_methods(self) -> list[tuple[str, str, str]]:
        """(target, left method, right method) of every pair ever served."""
        with self._read_lock:
            rows = self.reader.execute(
                "SELECT target, left_method, right_method FROM pairs ORDER BY rowid"
            ).fetchall()
        return [(r[0], r[1], r[2]) for r in rows]


def open_existing(path: Path) -> SurveyDatabase:
    """A database that must already exist (for results and export)."""
    if not Path(path).is_file():
        raise InputError(f"{path}: no such survey database")
    return SurveyDatabase(path)
