"""A pairs file with real image files, an HTTP client, and the survey server in a process."""

from __future__ import annotations

import http.client
import json
import os
import re
import signal
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from PIL import Image, ImageDraw

from idfra.survey.pairs import PairSet
from tests.cli_runner import idfra_popen

ADMIN_TOKEN = "test-admin-token-0123456789"
TARGETS = ("giraffe", "house", "shark")
RUNS = 2
PROCESS_START_S = 30.0
HTTP_TIMEOUT_S = 10.0


def write_pairs(folder: Path) -> Path:
    """Six pairs (three targets x two runs), each design a distinct PNG; left/right alternate."""
    images = folder / "images"
    images.mkdir(parents=True)
    pairs = []
    for t, target in enumerate(TARGETS):
        for run in range(RUNS):
            sides = {}
            for m, method in enumerate(("idfra", "bloxnet")):
                path = images / f"{target}-{run}-{method}.png"
                picture = Image.new("RGB", (96, 96), (240, 240, 240))
                ImageDraw.Draw(picture).rectangle(
                    (10 + 8 * t, 10 + 12 * run, 50 + 20 * m, 80), fill=(40 * t, 120 * m, 200)
                )
                picture.save(path)
                sides[method] = {"method": method, "image": f"images/{path.name}"}
            left, right = ("idfra", "bloxnet") if (t + run) % 2 == 0 else ("bloxnet", "idfra")
            pairs.append(
                {
                    "id": f"{target}-{run}",
                    "target": target,
                    "run": run,
                    "left": sides[left],
                    "right": sides[right],
                }
            )
    path = folder / "pairs.json"
    path.write_text(json.dumps({"pairs": pairs}, indent=1))
    return path


@dataclass
class Answer:
    status: int
    body: Any


class Client:
    """One keep-alive HTTP connection to the survey (a participant's browser, roughly)."""

    def __init__(self, port: int) -> None:
        self.conn = http.client.HTTPConnection("127.0.0.1", port, timeout=HTTP_TIMEOUT_S)

    def request(
        self, method: str, path: str, body: Any = None, headers: dict | None = None
    ) -> Answer:
        data = body if isinstance(body, bytes | str) or body is None else json.dumps(body)
        sent = dict(headers or {})
        if data is not None and not any(k.lower() == "content-type" for k in sent):
            sent["Content-Type"] = "application/json"
        self.conn.request(method, path, body=data, headers=sent)
        response = self.conn.getresponse()
        raw = response.read()
        try:
            parsed = json.loads(raw) if raw else None
        except ValueError:
            parsed = raw
        return Answer(response.status, parsed)

    def join(self, invite: str | None = None) -> str:
        body = None if invite is None else {"invite": invite}
        answer = self.request("POST", "/api/participants", body)
        assert answer.status == 201, answer
        return answer.body["participant"]

    def next(self, participant: str) -> Answer:
        return self.request("GET", f"/api/next?participant={participant}")

    def vote(self, participant: str, pair: str, choice: str) -> Answer:
        return self.request(
            "POST", "/api/votes", {"participant": participant, "pair": pair, "choice": choice}
        )

    def results(self) -> Answer:
        return self.request(
            "GET", "/api/results", headers={"Authorization": f"Bearer {ADMIN_TOKEN}"}
        )

    def close(self) -> None:
        self.conn.close()


def method_shown(pairs: PairSet, url: str) -> str:
    """Which method's image an image URL of the pairs file is."""
    key = url.rsplit("/", 1)[-1]
    for pair in pairs.pairs:
        if pair.left.key == key:
            return pair.left_method
        if pair.right.key == key:
            return pair.right_method
    raise AssertionError(f"{url} is no image of the pairs file")


class ServerProcess:
    """``idfra survey serve`` in its own process, so it can be killed like a real server."""

    def __init__(
        self, pairs_file: Path, db: Path, *options: str, token: str | None = ADMIN_TOKEN
    ) -> None:
        given = ["--admin-token", token] if token is not None else []
        self.proc = idfra_popen(
            "survey", "serve", str(pairs_file), "--db", str(db), "--port", "0", *given, *options,
        )  # fmt: skip
        self.said: list[str] = []  # what it printed on stderr before it listened
        self.port = self._port()

    def _port(self) -> int:
        deadline = time.monotonic() + PROCESS_START_S
        assert self.proc.stderr is not None
        while time.monotonic() < deadline:
            line = self.proc.stderr.readline()
            self.said.append(line)
            found = re.search(r"http://127\.0\.0\.1:(\d+)/", line)
            if found:
                return int(found.group(1))
            if not line and self.proc.poll() is not None:
                break
        self.kill()
        raise AssertionError("the survey process did not say where it listens")

    def kill(self) -> str:
        """Kill it; what it printed on stderr after it listened."""
        if self.proc.poll() is None:
            os.kill(self.proc.pid, signal.SIGKILL)
        self.proc.wait(timeout=10)
        rest = ""
        if self.proc.stderr and not self.proc.stderr.closed:
            rest = self.proc.stderr.read()
        for stream in (self.proc.stdout, self.proc.stderr):
            if stream:
                stream.close()
        return rest
