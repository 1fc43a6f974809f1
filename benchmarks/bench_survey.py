"""Survey throughput: 20 concurrent participants vote through every pair over HTTP.

The server runs in its own process (``idfra survey serve``), the clients in threads
of this one, each on one keep-alive connection doing what the page does: next, then vote.
Prints votes per second (acknowledged 201s over the wall time) and request latencies, then,
side by side on the database alone, votes/s with one transaction (one fsync) per vote and
with the server's group commit (one transaction per batch of concurrent votes).

Run: .venv/bin/python benchmarks/bench_survey.py [--clients 20] [--pairs 60]
"""

from __future__ import annotations

import argparse
import http.client
import json
import re
import statistics
import subprocess
import sys
import tempfile
import threading
import time
from pathlib import Path

from PIL import Image

TOKEN = "bench-admin-token"
START_TIMEOUT_S = 30


def write_pairs(folder: Path, count: int) -> Path:
    (folder / "img").mkdir(parents=True)
    pairs = []
    for n in range(count):
        sides = []
        for method in ("idfra", "bloxnet"):
            path = folder / "img" / f"{n}-{method}.png"
            Image.new("RGB", (64, 64), (n % 256, 100 if method == "idfra" else 200, 50)).save(path)
            sides.append({"method": method, "image": f"img/{path.name}"})
        pairs.append({"id": f"p{n}", "target": f"target {n % 15}", "run": n // 15,
                      "left": sides[0], "right": sides[1]})  # fmt: skip
    path = folder / "pairs.json"
    path.write_text(json.dumps({"pairs": pairs}))
    return path


def start_server(pairs: Path, db: Path) -> tuple[subprocess.Popen[str], int]:
    proc = subprocess.Popen(
        [sys.executable, "-m", "idfra", "survey", "serve", str(pairs), "--db", str(db),
         "--port", "0", "--admin-token", TOKEN,
         # one address plays every participant: the limits per address would throttle it
         "--participants-per-minute", "1000000", "--votes-per-minute", "1000000"],
        stderr=subprocess.PIPE, text=True,
    )  # fmt: skip
    deadline = time.monotonic() + START_TIMEOUT_S
    assert proc.stderr is not None
    while time.monotonic() < deadline:
        found = re.search(r"127\.0\.0\.1:(\d+)/", proc.stderr.readline())
        if found:
            return proc, int(found.group(1))
    proc.kill()
    raise SystemExit("the survey server did not start")


def participant(
    port: int, start: threading.Barrier, latencies: list[float], votes: list[int]
) -> None:
    conn = http.client.HTTPConnection("127.0.0.1", port, timeout=30)

    def call(method: str, path: str, body: str | None = None) -> tuple[int, bytes]:
        began = time.perf_counter()
        conn.request(method, path, body=body, headers={"Content-Type": "application/json"})
        response = conn.getresponse()
        data = response.read()
        latencies.append(time.perf_counter() - began)
        return response.status, data

    status, data = call("POST", "/api/participants")
    me = json.loads(data)["participant"]
    start.wait(timeout=60)
    done = 0
    while True:
        status, data = call("GET", f"/api/next?participant={me}")
        if status == 204:
            break
        pair = json.loads(data)["pair"]
        status, _ = call("POST", "/api/votes", json.dumps({"participant": me, "pair": pair,
                                                          "choice": "left"}))  # fmt: skip
        done += status == 201
    votes.append(done)
    conn.close()


def database_alone(pairs_path: Path, folder: Path, votes: int, batch: int) -> float:
    """Votes/s written straight to a fresh database, ``batch`` votes per transaction."""
    from idfra.survey import SurveyDatabase, load_pairs

    pairs = load_pairs(pairs_path).pairs
    db = SurveyDatabase(folder / f"alone-{batch}.sqlite")
    try:
        db.register_pairs(pairs)
        people = [db.add_participant()[0] for _ in range(-(-votes // len(pairs)))]
        jobs = [
            db.vote_job(person, pair.id, "left", False, pair.left_method)
            for person in people
            for pair in pairs
        ][:votes]
        began = time.perf_counter()
        for start in range(0, len(jobs), batch):
            db.write_batch(jobs[start : start + batch])
        return len(jobs) / (time.perf_counter() - began)
    finally:
        db.close()


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("--clients", type=int, default=20)
    parser.add_argument("--pairs", type=int, default=60)
    args = parser.parse_args()
    with tempfile.TemporaryDirectory() as scratch:
        pairs = write_pairs(Path(scratch) / "survey", args.pairs)
        proc, port = start_server(pairs, Path(scratch) / "votes.sqlite")
        try:
            latencies: list[float] = []
            votes: list[int] = []
            start = threading.Barrier(args.clients + 1)
            threads = [
                threading.Thread(target=participant, args=(port, start, latencies, votes))
                for _ in range(args.clients)
            ]
            for thread in threads:
                thread.start()
            start.wait(timeout=60)
            began = time.perf_counter()
            for thread in threads:
                thread.join(timeout=600)
            elapsed = time.perf_counter() - began
        finally:
            proc.terminate()
            proc.wait(timeout=10)
        one = database_alone(pairs, Path(scratch), 300, 1)
        grouped = database_alone(pairs, Path(scratch), 300, args.clients)
    total = sum(votes)
    assert total == args.clients * args.pairs, (total, args.clients * args.pairs)
    latencies.sort()
    print(
        f"{args.clients} concurrent clients x {args.pairs} pairs: {total} votes in {elapsed:.2f} s "
        f"= {total / elapsed:.0f} votes/s (each vote with its /api/next: "
        f"{2 * total / elapsed:.0f} requests/s)"
    )
    print(
        f"request latency: median {1000 * statistics.median(latencies):.1f} ms, "
        f"p95 {1000 * latencies[int(0.95 * len(latencies))]:.1f} ms"
    )
    print(
        f"database alone, 300 votes: one transaction per vote {one:.0f} votes/s; "
        f"{args.clients} per transaction (group commit) {grouped:.0f} votes/s"
    )


if __name__ == "__main__":
    main()
