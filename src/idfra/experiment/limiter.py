"""A limit on model requests in flight across every worker of an experiment.

`FileSlots` is a counting semaphore made of ``count`` lock files in one directory: a request
holds an exclusive ``flock`` on one of them. It works across threads, processes and Ray
workers of one host, with or without Ray. `ActorSlots` does the same through a Ray actor,
for a cluster whose workers share no disk. Both are picklable, so a task carries its limiter.
"""

from __future__ import annotations

import fcntl
import os
import time
from collections.abc import Iterator
from contextlib import contextmanager
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Protocol

from idfra.errors import LLMError
from idfra.storage import make_dirs

SLOT_WAIT_MAX_S = 900.0  # a request that finds no free slot this long fails (never hangs)
SLOT_POLL_S = 0.02


class RequestLimiter(Protocol):
    def slot(self) -> Any:
        """A context manager held around one model request."""
        ...


@dataclass(frozen=True)
class FileSlots:
    """At most ``count`` holders at once, among everyone who uses ``directory``."""

    directory: Path
    count: int
    wait_max_s: float = SLOT_WAIT_MAX_S

    def __post_init__(self) -> None:
        if self.count < 1:
            raise ValueError(f"FileSlots needs count >= 1, got {self.count}")

    @contextmanager
    def slot(self) -> Iterator[int]:
        """Hold one slot (its index) until the block ends."""
        directory = Path(self.directory)
        make_dirs(directory)
        deadline = time.monotonic() + self.wait_max_s
        start = os.getpid() % self.count  # spread first tries over the slots
        while True:
            for offset in range(self.count):
                index = (start + offset) % self.count
                fd = os.open(directory / f"slot-{index}.lock", os.O_RDWR | os.O_CREAT, 0o600)
                try:
                    fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
                except BlockingIOError:
                    os.close(fd)
                    continue
                try:
                    yield index
                finally:
                    fcntl.flock(fd, fcntl.LOCK_UN)
                    os.close(fd)
                return
            if time.monotonic() > deadline:
                raise LLMError(
                    f"no model request slot free within {self.wait_max_s:g} s "
                    f"({self.count} allowed in flight, {directory})"
                )
            time.sleep(SLOT_POLL_S)


class SlotCounter:
    """The state of `ActorSlots`: the body of a Ray actor (plain methods, no Ray here)."""

    def __init__(self, count: int) -> None:
        self.count = count
        self.held = 0
        self.most_held = 0

    def acquire(self) -> bool:
        if self.held >= self.count:
            return False
        self.held += 1
        self.most_held = max(self.most_held, self.held)
        return True

    def release(self) -> None:
        self.held = max(0, self.held - 1)

    def peak(self) -> int:
        return self.most_held


@dataclass(frozen=True)
class ActorSlots:
    """A slot limiter over a Ray actor running `SlotCounter` (a cluster without shared disk)."""

    actor: Any
    wait_max_s: float = SLOT_WAIT_MAX_S

    @contextmanager
    def slot(self) -> Iterator[None]:
        import ray

        deadline = time.monotonic() + self.wait_max_s
        while not ray.get(self.actor.acquire.remote()):
            if time.monotonic() > deadline:
                raise LLMError(f"no model request slot free within {self.wait_max_s:g} s")
            time.sleep(SLOT_POLL_S)
        try:
            yield
        finally:
            self.actor.release.remote()
