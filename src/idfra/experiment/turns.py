"""Turns at a worker process's CPU, oldest task first.

The tasks of one worker process are threads: they share one interpreter lock, so at most one
of them computes at a time whatever we do. Left alone, the lock is shared round-robin, and
tasks that received their answers together also finish computing together, late, and then all
wait for the model server at once while the CPU idles. A `ComputeTurn` makes that sharing
first come, first served by task age instead: a task holds the turn while it computes and
gives it up while it waits for a request slot and for the server's answer; the turn goes to
the oldest task that wants it (the lowest ticket). The first tasks then finish computing
early and are back at the server while the later ones compute.

A task is one holder whatever its threads: any thread of the task that holds the turn lets
the task's other threads take it at once (Blox-Net's concurrent candidates), and the turn is
free when none of them holds it. The turn orders, it guards nothing: a waiter that has not
had it within `TURN_WAIT_MAX_S` computes anyway.
"""

from __future__ import annotations

import heapq
import threading
import time
from collections.abc import Iterator
from contextlib import contextmanager
from dataclasses import dataclass
from typing import Any

from idfra.experiment.limiter import FileSlots, RequestLimiter

# a task waits this long at most for the turn, then computes beside its holder (the turn is an
# order of work, never a reason to stall: e.g. a holder sleeping in a retry's backoff)
TURN_WAIT_MAX_S = 10.0


class ComputeTurn:
    """One turn per process; a task holds it ``count`` times at once (one per thread)."""

    def __init__(self, wait_max_s: float = TURN_WAIT_MAX_S) -> None:
        self.wait_max_s = wait_max_s
        self._changed = threading.Condition()
        self._owner: int | None = None  # the ticket of the task that holds it
        self._holds = 0  # how many of the owner's threads hold it
        self._waiting: list[int] = []  # tickets wanting it (a heap: the oldest first)

    @property
    def owner(self) -> int | None:
        return self._owner

    def take(self, ticket: int) -> bool:
        """Hold the turn for task ``ticket`` (at once if that task holds it already).

        False: not had within ``wait_max_s``; the caller computes without it (and must not
        `give` it back).
        """
        with self._changed:
            if self._owner == ticket:
                self._holds += 1
                return True
            deadline = time.monotonic() + self.wait_max_s
            heapq.heappush(self._waiting, ticket)
            try:
                # another thread of the task may take it first: then this one joins it
                while self._owner != ticket and (
                    self._owner is not None or self._waiting[0] != ticket
                ):
                    left = deadline - time.monotonic()
                    if left <= 0:
                        return False
                    self._changed.wait(timeout=left)
                self._holds = self._holds + 1 if self._owner == ticket else 1
                self._owner = ticket
                return True
            finally:
                self._waiting.remove(ticket)
                heapq.heapify(self._waiting)
                self._changed.notify_all()  # the next oldest may be at the head now

    def give(self, ticket: int) -> None:
        """One thread of task ``ticket`` gives its hold back; the last one frees the turn."""
        with self._changed:
            if self._owner != ticket:
                raise RuntimeError(f"task {ticket} gives back a turn held by {self._owner}")
            self._holds -= 1
            if self._holds == 0:
                self._owner = None
                self._changed.notify_all()


class TaskTurn:
    """One task's use of its process's `ComputeTurn`, thread by thread."""

    def __init__(self, turn: ComputeTurn, ticket: int) -> None:
        self.turn = turn
        self.ticket = ticket
        # .held: this thread holds the turn for the task; .inside: computing() blocks it is in
        self._local = threading.local()

    def _held(self) -> bool:
        return bool(getattr(self._local, "held", False))

    def _inside(self) -> int:
        return int(getattr(self._local, "inside", 0))

    def _take(self) -> None:
        self._local.held = self.turn.take(self.ticket)

    def _give(self) -> None:
        if self._held():
            self._local.held = False
            self.turn.give(self.ticket)

    @contextmanager
    def computing(self) -> Iterator[None]:
        """This thread computes for the task until the block ends."""
        self._take()
        self._local.inside = self._inside() + 1
        try:
            yield
        finally:
            self._local.inside -= 1
            self._give()

    @contextmanager
    def waiting(self) -> Iterator[None]:
        """This thread waits (for a slot, an answer, other threads) until the block ends: its
        hold is given up meanwhile, and taken (back) after if it computes for the task (also
        when it had computed without the turn after the longest wait: it asks again)."""
        self._give()
        try:
            yield
        finally:
            if self._inside():
                self._take()


@dataclass(frozen=True)
class TurnLimiter:
    """A request limiter whose slot is waited for, and held, with the task's turn given up."""

    inner: RequestLimiter
    turn: TaskTurn

    @contextmanager
    def slot(self) -> Iterator[Any]:
        with self.turn.waiting(), self.inner.slot() as held:
            yield held


def task_limiter(limiter: RequestLimiter, turn: TaskTurn) -> TurnLimiter:
    """A task's request limiter: its slots waited for out of its turn at the CPU, and (lock
    files) in its ticket's place in the host's queue for them, older tasks first."""
    slots = limiter.ranked(turn.ticket) if isinstance(limiter, FileSlots) else limiter
    return TurnLimiter(slots, turn)
