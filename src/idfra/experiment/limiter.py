"""A limit on model requests in flight across every worker of an experiment.

`FileSlots` is a counting semaphore made of ``count`` lock files in one directory: a request
holds an exclusive ``flock`` on one of them. It works across threads, processes and Ray
workers of one host, with or without Ray. `ActorSlots` does the same through a Ray actor,
for a cluster whose workers share no disk. Both are picklable, so a task carries its limiter.
A `FileSlots` given a priority (``ranked``) serves the waiters of a host oldest task first
(`slot_queue`).

Both also pause everyone at once: a request that the server answers with 429 and Retry-After
calls ``pause(seconds)`` on the slot it held, and no slot is handed out to any worker until
that time has passed (the retrying worker waits the same time in its own backoff).
"""

from __future__ import annotations

import bisect
import fcntl
import itertools
import os
import threading
import time
from collections.abc import Iterator
from contextlib import contextmanager
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Any, Protocol

from idfra.errors import LLMError
from idfra.experiment.slot_queue import SLOT_PRIORITY_PATIENCE_S, QueuePlace, free_slots
from idfra.storage import make_dirs

SLOT_WAIT_MAX_S = 900.0  # a request that finds no free slot this long fails (never hangs)
SLOT_POLL_S = 0.02
# FileSlots: a waiter's poll interval grows to this (another process's release is seen this
# late at most; a release in the waiter's own process wakes it at once): fewer wake-ups of
# threads that would take the GIL from tasks at work
FILE_SLOT_POLL_MAX_S = 0.1
FILE_SLOT_POLL_GROWTH = 1.5  # from SLOT_POLL_S to the most in 4 misses
# a ranked waiter with a slot's worth of waiters ahead of it looks again this late (it sleeps
# through releases: a long queue's waiters are not all woken by each one)
FILE_SLOT_POLL_FAR_S = 0.25
# notified whenever a FileSlots slot of this process is freed, or a place in its queue
_RELEASED = threading.Condition()
PAUSE_FILE = "paused-until"  # FileSlots: the wall-clock time no request may start before


def _sleep_until_resumed(paused_until: float, deadline: float) -> None:
    """Wait out a shared pause, but no longer than the caller's deadline allows."""
    wait = min(paused_until, time.time() + max(0.0, deadline - time.monotonic())) - time.time()
    if wait > 0:
        time.sleep(wait)


@dataclass
class FileHold:
    """One held FileSlots slot: its index, and the way to pause every holder's next request."""

    directory: Path
    index: int

    def pause(self, seconds: float) -> None:
        """No slot of this directory is handed out for ``seconds`` (a longer pause stays)."""
        from idfra.storage import write_bytes_atomic

        until = time.time() + seconds
        if until > _read_pause(self.directory):
            write_bytes_atomic(self.directory / PAUSE_FILE, f"{until:.6f}".encode())


def _read_pause(directory: Path) -> float:
    try:
        return float((directory / PAUSE_FILE).read_text(encoding="utf-8"))
    except (OSError, ValueError):
        return 0.0


class RequestLimiter(Protocol):
    def slot(self) -> Any:
        """A context manager held around one model request."""
        ...


@dataclass(frozen=True)
class FileSlots:
    """At most ``count`` holders at once, among everyone who uses ``directory``.

    ``priority`` (None: none) puts this limiter's waits in the directory's queue
    (`slot_queue`): where several wait, the lowest priority number is served first.
    """

    directory: Path
    count: int
    wait_max_s: float = SLOT_WAIT_MAX_S
    priority: int | None = None

    def __post_init__(self) -> None:
        if self.count < 1:
            raise ValueError(f"FileSlots needs count >= 1, got {self.count}")

    def ranked(self, priority: int) -> FileSlots:
        """The same slots, waited for at ``priority`` (a lower number is served first)."""
        return replace(self, priority=priority)

    @contextmanager
    def slot(self) -> Iterator[FileHold]:
        """Hold one slot until the block ends (after any shared pause has passed)."""
        directory = Path(self.directory)
        make_dirs(directory)
        deadline = time.monotonic() + self.wait_max_s
        start = os.getpid() % self.count  # spread first tries over the slots
        poll_s = SLOT_POLL_S
        slots = [directory / f"slot-{index}.lock" for index in range(self.count)]
        place = None if self.priority is None else QueuePlace(directory, self.priority)
        try:
            while True:
                _sleep_until_resumed(_read_pause(directory), deadline)
                ahead = 0 if place is None or place.patient() else place.ahead(most=self.count)
                if ahead == 0 or (ahead < self.count and ahead < free_slots(slots)):
                    taken = _take_free(slots, start)
                    if taken is not None:
                        if place is not None:
                            place.leave()  # the next in the queue may take a slot now
                            _notify_released()
                        fd, index = taken
                        try:
                            yield FileHold(directory, index)
                        finally:
                            fcntl.flock(fd, fcntl.LOCK_UN)
                            os.close(fd)
                            _notify_released()
                        return
                if time.monotonic() > deadline:
                    raise LLMError(
                        f"no model request slot free within {self.wait_max_s:g} s "
                        f"({self.count} allowed in flight, {directory})"
                    )
                if ahead >= self.count:  # not next whatever is freed: not woken by each release
                    time.sleep(FILE_SLOT_POLL_FAR_S)
                    continue
                with _RELEASED:
                    _RELEASED.wait(timeout=poll_s)
                poll_s = min(FILE_SLOT_POLL_MAX_S, poll_s * FILE_SLOT_POLL_GROWTH)
        finally:
            if place is not None:
                place.leave()


def _take_free(slots: list[Path], start: int) -> tuple[int, int] | None:
    """An exclusive lock on a free slot's file, tried from ``start`` on: (its fd, its index)."""
    for offset in range(len(slots)):
        index = (start + offset) % len(slots)
        fd = os.open(slots[index], os.O_RDWR | os.O_CREAT, 0o600)
        try:
            fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            os.close(fd)
            continue
        return fd, index
    return None


def _notify_released() -> None:
    """Wake this process's waiters: a slot was freed, or a place in the queue."""
    with _RELEASED:
        _RELEASED.notify_all()


class SlotCounter:
    """The state of `ActorSlots`: the body of a Ray actor (plain methods, no Ray here).

    ``wait_acquire`` waits inside the actor (an async actor), so a waiting request costs one
    call, not one per poll.
    """

    def __init__(self, count: int) -> None:
        self.count = count
        self.held = 0
        self.most_held = 0
        self.paused_until = 0.0  # wall-clock time
        self.holders: dict[str, int] = {}  # slots held by each task attempt
        # (priority, arrival) of the calls that wait ranked, in order
        self.waiting: list[tuple[int, int]] = []
        self._arrivals = itertools.count()
        # task attempts whose worker died: a call of theirs still waiting here, or sent before
        # the death and arriving after it, must not take a slot nobody would give back
        self.dead: set[str] = set()

    def acquire(self, holder: str = "") -> bool:
        if holder in self.dead or self.held >= self.count or time.time() < self.paused_until:
            return False
        self.held += 1
        self.holders[holder] = self.holders.get(holder, 0) + 1
        self.most_held = max(self.most_held, self.held)
        return True

    def release(self, holder: str = "") -> None:
        if self.holders.get(holder, 0) > 0:
            self.holders[holder] -= 1
            self.held -= 1

    def release_holder(self, holder: str) -> None:
        """Give back every slot of a task attempt whose worker died, and give it no more."""
        self.held -= self.holders.pop(holder, 0)
        if holder:
            self.dead.add(holder)

    def peak(self) -> int:
        return self.most_held

    def pause(self, seconds: float) -> None:
        self.paused_until = max(self.paused_until, time.time() + seconds)

    async def wait_acquire(
        self, wait_s: float, holder: str = "", priority: int | None = None
    ) -> bool:
        """A slot within ``wait_s`` (True), else False.

        ``priority`` (a lower number first): while fewer slots are free than ranked calls
        wait ahead of this one, it leaves them to those, until it has waited
        ``SLOT_PRIORITY_PATIENCE_S`` (as `slot_queue` does for lock files).
        """
        import asyncio

        started = time.monotonic()
        place = None if priority is None else (priority, next(self._arrivals))
        if place is not None:
            bisect.insort(self.waiting, place)
        try:
            while not (self._served_next(place, started) and self.acquire(holder)):
                if holder in self.dead or time.monotonic() > started + wait_s:
                    return False
                await asyncio.sleep(SLOT_POLL_S)
            return True
        finally:
            if place is not None:
                self.waiting.remove(place)

    def _served_next(self, place: tuple[int, int] | None, started: float) -> bool:
        if place is None or time.monotonic() - started >= SLOT_PRIORITY_PATIENCE_S:
            return True
        ahead = bisect.bisect_left(self.waiting, place)
        return ahead < self.count - self.held


@dataclass(frozen=True)
class ActorHold:
    """One held ActorSlots slot."""

    actor: Any

    def pause(self, seconds: float) -> None:
        self.actor.pause.remote(seconds)


@dataclass(frozen=True)
class ActorSlots:
    """A slot limiter over a Ray actor running `SlotCounter` (a cluster without shared disk).

    ``holder`` names the task attempt that holds slots, so that the slots of a worker that
    died holding them can be given back (a lock file's slot is freed by the kernel instead).
    """

    actor: Any
    wait_max_s: float = SLOT_WAIT_MAX_S
    holder: str = ""
    priority: int | None = None  # a lower number is served first (`SlotCounter.wait_acquire`)

    @contextmanager
    def slot(self) -> Iterator[ActorHold]:
        import ray

        waited = self.actor.wait_acquire.remote(self.wait_max_s, self.holder, self.priority)
        if not ray.get(waited):
            raise LLMError(f"no model request slot free within {self.wait_max_s:g} s")
        try:
            yield ActorHold(self.actor)
        finally:
            self.actor.release.remote(self.holder)
