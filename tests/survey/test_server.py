"""A vote answered 201 is on disk: the server is killed with SIGKILL mid-stream and restarted
on the same database."""

from __future__ import annotations

import http.client
import threading
import time
from pathlib import Path

from idfra.survey import open_existing
from tests.survey.helpers import Client, ServerProcess

VOTERS = 12
KILL_AFTER_VOTES = 15


def test_every_acknowledged_vote_survives_sigkill_and_restart(pairs_file: Path, tmp_path: Path):
    db_path = tmp_path / "votes.sqlite"
    first = ServerProcess(pairs_file, db_path)
    acknowledged: list[tuple[str, str]] = []
    lock = threading.Lock()
    stop = threading.Event()

    def voter() -> None:
        client = Client(first.port)
        try:
            participant = client.join()
            while not stop.is_set():
                answer = client.next(participant)
                if answer.status != 200:
                    return
                pair = answer.body["pair"]
                if client.vote(participant, pair, "left").status == 201:
                    with lock:
                        acknowledged.append((participant, pair))
        except (OSError, http.client.HTTPException):
            return  # the server was killed under this request: its vote was never acknowledged
        finally:
            client.close()

    try:
        threads = [threading.Thread(target=voter) for _ in range(VOTERS)]
        for thread in threads:
            thread.start()
        deadline = time.monotonic() + 30
        while len(acknowledged) < KILL_AFTER_VOTES and time.monotonic() < deadline:
            time.sleep(0.002)
        first.kill()  # SIGKILL while the voters are still sending
        stop.set()
        for thread in threads:
            thread.join(timeout=15)
    finally:
        first.kill()
    assert len(acknowledged) >= KILL_AFTER_VOTES

    second = ServerProcess(pairs_file, db_path)
    try:
        client = Client(second.port)
        results = client.results().body
        client.close()
    finally:
        second.kill()
    db = open_existing(db_path)
    try:
        stored = {(v.participant, v.pair) for v in db.votes()}
    finally:
        db.close()
    assert set(acknowledged) <= stored
    assert results["total_votes"] == len(stored)
