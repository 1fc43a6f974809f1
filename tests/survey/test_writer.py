"""Group commit: jobs that arrive together share one transaction, each answered on its own."""

from __future__ import annotations

import asyncio
import threading
from collections.abc import Callable, Coroutine
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path
from typing import Any

import pytest

from idfra.survey import SurveyDatabase, load_pairs
from idfra.survey.database import DuplicateVote
from idfra.survey.writer import GroupWriter


def run_async(main: Callable[[], Coroutine[Any, Any, Any]], timeout_s: float = 10.0) -> Any:
    """``asyncio.run`` in a thread of its own (the session's browser owns this thread's loop);
    past ``timeout_s`` the coroutine is cancelled and ``TimeoutError`` raised, so a writer
    that never answers fails the test instead of hanging it."""
    with ThreadPoolExecutor(1) as pool:
        return pool.submit(lambda: asyncio.run(asyncio.wait_for(main(), timeout_s))).result()


def count_batches(db: SurveyDatabase, monkeypatch: pytest.MonkeyPatch) -> list[int]:
    """The sizes of the batches ``db`` writes from now on, in order."""
    batches: list[int] = []
    write_batch = db.write_batch

    def counting(jobs):
        batches.append(len(jobs))
        return write_batch(jobs)

    monkeypatch.setattr(db, "write_batch", counting)
    return batches


def test_concurrent_votes_share_a_transaction_and_a_duplicate_fails_alone(
    pairs_file: Path, tmp_path: Path, monkeypatch: pytest.MonkeyPatch
):
    db = SurveyDatabase(tmp_path / "v.sqlite")
    db.register_pairs(load_pairs(pairs_file).pairs)
    person, _ = db.add_participant()
    batches = count_batches(db, monkeypatch)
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
        with pytest.raises(RuntimeError, match=r"^the writer is not running$"):
            run_async(lambda: GroupWriter(db).submit(lambda conn: None))
    finally:
        db.close()


def test_a_burst_is_cut_into_transactions_of_at_most_256_jobs(
    pairs_file: Path, tmp_path: Path, monkeypatch: pytest.MonkeyPatch
):
    db = SurveyDatabase(tmp_path / "v.sqlite")
    batches = count_batches(db, monkeypatch)
    writer = GroupWriter(db)

    async def burst() -> list[object]:
        async with writer.running():
            jobs = [writer.submit(lambda conn, n=n: n) for n in range(300)]
            return await asyncio.gather(*jobs)

    try:
        assert run_async(burst) == list(range(300))
        assert batches == [256, 44]
    finally:
        db.close()


def test_a_failed_transaction_fails_each_of_its_callers_and_the_writer_goes_on(
    pairs_file: Path, tmp_path: Path
):
    db = SurveyDatabase(tmp_path / "v.sqlite")
    db.register_pairs(load_pairs(pairs_file).pairs)
    person, _ = db.add_participant()
    writer = GroupWriter(db)

    def broken(conn: object) -> None:
        raise KeyError("broken job")

    async def fail_then_vote() -> tuple[list[object], object]:
        async with writer.running():
            failed = await asyncio.gather(
                writer.submit(db.vote_job(person, "giraffe-0", "left", False, "idfra")),
                writer.submit(broken),
                return_exceptions=True,
            )
            later = await writer.submit(db.vote_job(person, "house-0", "left", False, "idfra"))
            return failed, later

    try:
        failed, later = run_async(fail_then_vote)
        assert [type(outcome) for outcome in failed] == [KeyError, KeyError]
        assert later == 1  # the failed batch's vote was rolled back
        assert [v.pair for v in db.votes()] == ["house-0"]
        with pytest.raises(RuntimeError, match="not running"):  # stopped with the app
            run_async(lambda: writer.submit(broken))
    finally:
        db.close()


@pytest.mark.parametrize("fails", [False, True])
def test_a_caller_that_left_does_not_stop_the_others_of_its_batch_being_answered(
    tmp_path: Path, fails: bool
):
    db = SurveyDatabase(tmp_path / "v.sqlite")
    writer = GroupWriter(db)
    started, release = threading.Event(), threading.Event()

    def slow(conn: object) -> str:
        started.set()
        release.wait(5)
        if fails:
            raise KeyError("the batch failed")
        return "slow"

    async def leave_early() -> list[object]:
        async with writer.running():
            first = asyncio.create_task(writer.submit(slow))
            second = asyncio.create_task(writer.submit(lambda conn: "quick"))
            await asyncio.to_thread(started.wait, 5)
            first.cancel()  # its caller goes away while the batch is being written
            release.set()
            return await asyncio.gather(first, second, return_exceptions=True)

    try:
        outcomes = run_async(leave_early)
        assert isinstance(outcomes[0], asyncio.CancelledError)
        if fails:
            assert isinstance(outcomes[1], KeyError)
        else:
            assert outcomes[1] == "quick"
    finally:
        db.close()
