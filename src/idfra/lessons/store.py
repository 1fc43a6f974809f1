"""The lessons database: one SQLite file (WAL mode) that concurrent runs share.

Each lesson is one normalised failure pattern with a count (how many iterations showed
it) and its evidence. Writers take the write lock up front (``BEGIN IMMEDIATE``) and
wait for it up to ``BUSY_TIMEOUT_S``, so runs and workers writing at once lose nothing.
A file that is not a readable lessons database is moved aside with a one-line warning
and an empty one takes its place: lessons never stop a run.
"""

from __future__ import annotations

import json
import os
import sqlite3
import sys
import time
from collections.abc import Callable, Iterable, Iterator
from contextlib import contextmanager
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any

from idfra.config import DEFAULT_LESSONS_PATH, LESSONS_ENV
from idfra.errors import InputError
from idfra.lessons.patterns import PLACEMENT_KINDS, Observation
from idfra.storage import make_dirs

SCHEMA_VERSION = 1
BUSY_TIMEOUT_S = 30.0
# a placement pattern seen in at least this many iterations is a move the offline agents skip
AVOID_MIN_COUNT = 2
# at most this many evidence rows are kept per lesson (the oldest go first)
MAX_EVIDENCE_PER_LESSON = 50

_SCHEMA = """
CREATE TABLE IF NOT EXISTS lessons (
    id INTEGER PRIMARY KEY AUTOINCREMENT,
    key TEXT NOT NULL UNIQUE,
    kind TEXT NOT NULL,
    text TEXT NOT NULL,
    placement TEXT,
    block_types TEXT NOT NULL,
    count INTEGER NOT NULL,
    first_seen REAL NOT NULL,
    last_seen REAL NOT NULL
);
CREATE TABLE IF NOT EXISTS evidence (
    id INTEGER PRIMARY KEY AUTOINCREMENT,
    lesson_id INTEGER NOT NULL REFERENCES lessons(id) ON DELETE CASCADE,
    blockset TEXT NOT NULL,
    run TEXT NOT NULL,
    iteration INTEGER NOT NULL,
    block INTEGER,
    block_name TEXT NOT NULL,
    event TEXT NOT NULL,
    seen REAL NOT NULL
);
CREATE INDEX IF NOT EXISTS evidence_lesson ON evidence(lesson_id);
"""


def default_lessons_path() -> Path:
    """``$IDFRA_LESSONS`` when set, else ``~/.idfra/lessons.sqlite``."""
    configured = os.environ.get(LESSONS_ENV)
    return Path(configured or DEFAULT_LESSONS_PATH).expanduser()


def _stderr(message: str) -> None:
    print(f"warning: {message}", file=sys.stderr)


@dataclass(frozen=True)
class LessonEvidence:
    blockset: str
    run: str
    iteration: int
    block: int | None
    block_name: str
    event: str
    seen: float


@dataclass(frozen=True)
class Lesson:
    """One failure pattern and how often it was seen."""

    id: int
    key: str
    kind: str
    text: str
    placement: str | None
    block_types: tuple[str, ...]
    count: int
    first_seen: float
    last_seen: float
    blocksets: tuple[str, ...] = ()
    evidence: tuple[LessonEvidence, ...] = field(default=())

    def to_json(self) -> dict[str, Any]:
        data = asdict(self)
        data["block_types"] = list(self.block_types)
        data["blocksets"] = list(self.blocksets)
        data["evidence"] = [asdict(e) for e in self.evidence]
        return data


class LessonStore:
    """The lessons file; open it once per process (each process has its own connection).

    Args:
        path: the SQLite file (created with its folder when absent).
        warn: where one-line warnings go (stderr by default).
    """

    def __init__(self, path: Path, *, warn: Callable[[str], None] = _stderr) -> None:
        self.path = Path(path).expanduser()
        self.warn = warn
        self._conn = self._open()

    # --- opening --------------------------------------------------------------------------
    def _connect(self) -> sqlite3.Connection:
        make_dirs(self.path.parent)  # an InputError naming the folder that cannot be made
        conn = sqlite3.connect(self.path, timeout=BUSY_TIMEOUT_S, isolation_level=None)
        try:
            conn.execute("PRAGMA journal_mode=WAL")
            conn.execute("PRAGMA foreign_keys=ON")
            version = int(conn.execute("PRAGMA user_version").fetchone()[0])
            if version not in (0, SCHEMA_VERSION):
                raise sqlite3.DatabaseError(f"schema version {version}, expected {SCHEMA_VERSION}")
            conn.executescript(_SCHEMA)
            conn.execute(f"PRAGMA user_version={SCHEMA_VERSION}")
            conn.execute("SELECT count(*) FROM lessons").fetchone()
        except sqlite3.DatabaseError:
            conn.close()
            raise
        return conn

    def _open(self) -> sqlite3.Connection:
        try:
            return self._connect()
        except sqlite3.OperationalError as exc:
            if "locked" in str(exc) or "unable to open" in str(exc):
                raise InputError(f"{self.path}: cannot open the lessons database ({exc})") from None
            self._set_aside(exc)
        except sqlite3.DatabaseError as exc:
            self._set_aside(exc)
        return self._connect()

    def _set_aside(self, exc: Exception) -> None:
        stamp = time.strftime("%Y%m%d-%H%M%S", time.gmtime())
        aside = self.path.with_name(f"{self.path.name}.corrupt-{stamp}")
        for suffix in ("", "-wal", "-shm"):
            source = Path(f"{self.path}{suffix}")
            if source.exists():
                source.replace(Path(f"{aside}{suffix}"))
        self.warn(
            f"{self.path} is not a readable lessons database ({exc}); "
            f"moved it to {aside.name} and started an empty one"
        )

    def close(self) -> None:
        self._conn.close()

    def __enter__(self) -> LessonStore:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

    @contextmanager
    def _write(self) -> Iterator[sqlite3.Connection]:
        conn = self._conn
        conn.execute("BEGIN IMMEDIATE")
        try:
            yield conn
        except BaseException:
            conn.execute("ROLLBACK")
            raise
        conn.execute("COMMIT")

    # --- writing --------------------------------------------------------------------------
    def record(self, observations: Iterable[Observation]) -> int:
        """Add one iteration's observations: each distinct key counts once; returns how
        many keys were counted. A database error is warned about, never raised."""
        grouped: dict[str, list[Observation]] = {}
        for obs in observations:
            grouped.setdefault(obs.key, []).append(obs)
        if not grouped:
            return 0
        now = time.time()
        try:
            with self._write() as conn:
                for key, items in grouped.items():
                    first = items[0]
                    conn.execute(
                        "INSERT INTO lessons (key, kind, text, placement, block_types, count,"
                        " first_seen, last_seen) VALUES (?, ?, ?, ?, ?, 1, ?, ?)"
                        " ON CONFLICT(key) DO UPDATE SET count = count + 1,"
                        " last_seen = excluded.last_seen, text = excluded.text",
                        (
                            key,
                            first.kind,
                            first.text,
                            first.placement,
                            json.dumps(list(first.block_types)),
                            now,
                            now,
                        ),
                    )
                    lesson_id = conn.execute(
                        "SELECT id FROM lessons WHERE key = ?", (key,)
                    ).fetchone()[0]
                    conn.executemany(
                        "INSERT INTO evidence (lesson_id, blockset, run, iteration, block,"
                        " block_name, event, seen) VALUES (?, ?, ?, ?, ?, ?, ?, ?)",
                        [
                            (
                                lesson_id,
                                o.evidence.blockset,
                                o.evidence.run,
                                o.evidence.iteration,
                                o.evidence.block,
                                o.evidence.block_name,
                                o.evidence.event,
                                now,
                            )
                            for o in items
                        ],
                    )
                    conn.execute(
                        "DELETE FROM evidence WHERE lesson_id = ? AND id NOT IN (SELECT id FROM"
                        " evidence WHERE lesson_id = ? ORDER BY id DESC LIMIT ?)",
                        (lesson_id, lesson_id, MAX_EVIDENCE_PER_LESSON),
                    )
        except sqlite3.Error as exc:
            self.warn(f"{self.path}: lessons not saved ({exc})")
            return 0
        return len(grouped)

    def forget(self, lesson_id: int) -> bool:
        """Remove one lesson and its evidence; False when there is none with this id."""
        with self._write() as conn:
            gone = conn.execute("DELETE FROM lessons WHERE id = ?", (lesson_id,)).rowcount
        return bool(gone)

    def forget_all(self) -> int:
        with self._write() as conn:
            return int(conn.execute("DELETE FROM lessons").rowcount)

    # --- reading --------------------------------------------------------------------------
    def _lesson(self, row: sqlite3.Row | tuple[Any, ...], *, evidence: bool) -> Lesson:
        lesson_id = int(row[0])
        sets = tuple(
            r[0]
            for r in self._conn.execute(
                "SELECT DISTINCT blockset FROM evidence WHERE lesson_id = ? ORDER BY blockset",
                (lesson_id,),
            )
        )
        proofs: tuple[LessonEvidence, ...] = ()
        if evidence:
            proofs = tuple(
                LessonEvidence(*r)
                for r in self._conn.execute(
                    "SELECT blockset, run, iteration, block, block_name, event, seen"
                    " FROM evidence WHERE lesson_id = ? ORDER BY id",
                    (lesson_id,),
                )
            )
        return Lesson(
            id=lesson_id,
            key=str(row[1]),
            kind=str(row[2]),
            text=str(row[3]),
            placement=row[4],
            block_types=tuple(json.loads(row[5])),
            count=int(row[6]),
            first_seen=float(row[7]),
            last_seen=float(row[8]),
            blocksets=sets,
            evidence=proofs,
        )

    _COLUMNS = "id, key, kind, text, placement, block_types, count, first_seen, last_seen"

    def lessons(self, *, evidence: bool = False) -> list[Lesson]:
        """Every lesson, most often seen first."""
        rows = self._conn.execute(
            f"SELECT {self._COLUMNS} FROM lessons ORDER BY count DESC, last_seen DESC, id"
        ).fetchall()
        return [self._lesson(r, evidence=evidence) for r in rows]

    def get(self, lesson_id: int) -> Lesson | None:
        row = self._conn.execute(
            f"SELECT {self._COLUMNS} FROM lessons WHERE id = ?", (lesson_id,)
        ).fetchone()
        return None if row is None else self._lesson(row, evidence=True)

    def avoided_placements(self, min_count: int = AVOID_MIN_COUNT) -> set[str]:
        """Placement patterns that failed in at least ``min_count`` iterations."""
        kinds = sorted(PLACEMENT_KINDS)
        marks = ", ".join("?" for _ in kinds)
        rows = self._conn.execute(
            f"SELECT placement FROM lessons WHERE count >= ? AND placement IS NOT NULL"
            f" AND kind IN ({marks})",
            (min_count, *kinds),
        )
        return {str(r[0]) for r in rows}

    def export(self) -> dict[str, Any]:
        return {
            "path": str(self.path),
            "schema_version": SCHEMA_VERSION,
            "lessons": [lesson.to_json() for lesson in self.lessons(evidence=True)],
        }
