"""Group commit: jobs that arrive together share one transaction, each answered on its own."""

from __future__ import annotations

import asyncio
from collections.abc import Callable, Coroutine
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path
from typing import Any

import pytest

from idfra.survey import SurveyDatabase, load_pairs
from idfra.survey.database import DuplicateVote
from idfra.survey.writer import GroupWriter


def run_async(main: Callable[[], Coroutine[Any, Any, Any]]) -> Any:
    """``asyncio.run`` in a thread of its own (the session's browser owns this thread's loop)."""
    with ThreadPoolExecutor(1) as pool:
        return pool.submit(lambda: asyncio.run(main())).result(timeout=60)


def test_concurrent_votes_share_a_transaction_and_a_duplicate_fails_alone(
    pairs_file: Path, tmp_path: Path, monkeypatch: pytest.MonkeyPatch
):
    db = SurveyDatabase(tmp_path / "v.sqlite")
    db.register_pairs(load_pairs(pairs_file).pairs)
    person, _ = db.add_participant()
    batches: list[int] = []
    write_batch = db.write_batch

    def counting(jobs):
        batches.append(len(jobs))
        return write_batch(jobs)

    monkeypatch.setattr(db, "write_batch", counting)
    writer = GroupWriter(db)

    async def vote_all() -> list[object]:
        async with writer.running():
            jobs = [
                db.vote_job(person, pair, "left", False, "idfra")
                for pair in ("giraffe-0", "giraffe-1", "house-0", "giraffe-0")
            ]
            return await asyncio.gather(
                *(writer.submit(job) for job in jobs), return_exceptions=True
            )

    try:
        outcomes = run_async(vote_all)
        assert [type(o) for o in outcomes[:3]] == [int, int, int]
        assert isinstance(outcomes[3], DuplicateVote)
        assert batches == [4]  # one transaction, one fsync
        assert sorted(v.pair for v in db.votes()) == ["giraffe-0", "giraffe-1", "house-0"]
    finally:
        db.close()


def test_a_writer_that_is_not_running_refuses_work(tmp_path: Path):
    db = SurveyDatabase(tmp_path / "v.sqlite")
    try:
        with pytest.raises(RuntimeError, match="not running"):
            run_async(lambda: GroupWriter(db).submit(lambda conn: None))
    finally:
        db.close()
