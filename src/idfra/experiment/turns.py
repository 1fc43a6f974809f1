"""Tasks that share one worker process take turns at its CPU, from one model answer to their
next request.

Python runs one thread at a time per process, handing the interpreter round-robin among the
threads that want it. Tasks of one process that compute at the same time therefore all finish
late together, and then all wait for their answers together while the CPU sits idle. With
turns, a task that has its answer computes alone until it sends its next request (or ends),
and the next task in line computes while that request is in flight: the waits overlap the
work. A turn is never held while a request waits for its slot or its answer, so the request
limiter stays the only bound on requests in flight. Requests wait for their slots oldest task
first (`SlotLine`), so the first tasks get their answers soon and have work for the CPU.

Only the threads that join (a task's own thread) take turns; threads they start (a Blox-Net
task's candidates) compute as before. A thread that waits longer than ``TURN_WAIT_MAX_S`` for
its turn goes on without it (a slower share of the CPU, never a hang).
"""

from __future__ import annotations

import heapq
import itertools
import threading
import time
from collections import deque
from collections.abc import Iterator
from contextlib import ExitStack, contextmanager
from dataclasses import dataclass
from typing import Any

from idfra.experiment.limiter import SLOT_WAIT_MAX_S, RequestLimiter

# a turn waits behind every other task's stretch of computing (checks, robot builds, renders:
# seconds each); past this it computes anyway, sharing the CPU as threads do without turns
TURN_WAIT_MAX_S = 120.0


class CpuTurn:
    """One turn at a time, given in the order it was asked for, among the joined threads of a
    process."""

    def __init__(self) -> None:
        self._changed = threading.Condition()
        self._holder: int | None = None
        self._line: deque[int] = deque()
        self._joined = threading.local()

    @contextmanager
    def joined(self) -> Iterator[None]:
        """The calling thread takes turns inside this block (and holds none after it)."""
        self._joined.on = True
        try:
            yield
        finally:
            self._joined.on = False
            self.give_back()

    def has_joined(self) -> bool:
        return bool(getattr(self._joined, "on", False))

    def holds(self) -> bool:
        return self._holder == threading.get_ident()

    def waiting(self) -> int:
        """How many threads wait for their turn now."""
        with self._changed:
            return len(self._line)

    def take(self, wait_max_s: float = TURN_WAIT_MAX_S) -> bool:
        """Wait for the calling thread's turn: True once it holds it, False after
        ``wait_max_s`` without it (it goes on without the turn)."""
        me = threading.get_ident()
        deadline = time.monotonic() + wait_max_s
        with self._changed:
            if self._holder == me:
                return True
            self._line.append(me)
            while self._holder is not None or self._line[0] != me:
                left = deadline - time.monotonic()
                if left <= 0:
                    self._line.remove(me)
                    self._changed.notify_all()  # the next in line may be first now
                    return False
                self._changed.wait(left)
            self._line.popleft()
            self._holder = me
            return True

    def give_back(self) -> None:
        """Give up the calling thread's turn, if it holds it."""
        with self._changed:
            if self._holder == threading.get_ident():
                self._holder = None
                self._changed.notify_all()


class SlotLine:
    """The requests of one process's tasks go to the limiter one at a time, oldest task first
    (ties in arrival order): a request waits while another of the process waits for its slot,
    and of those waiting the oldest task's goes next. (While one waits at the limiter none of
    the others could have a slot either.)

    All tasks start with requests, and more tasks run than there are slots: served in no order,
    every task's first answers come late and no task has work for the CPU meanwhile; the oldest
    first, their answers come at once and they compute while the younger ones' requests are in
    flight.
    """

    def __init__(self) -> None:
        self._changed = threading.Condition()
        self._line: list[tuple[int, int]] = []  # a heap of (task age, arrival)
        self._arrivals = itertools.count()
        self._at_limiter = False

    def waiting(self) -> int:
        """How many requests wait in the line now (not the one at the limiter)."""
        with self._changed:
            return len(self._line)

    @contextmanager
    def first(self, age: int, wait_max_s: float = SLOT_WAIT_MAX_S) -> Iterator[None]:
        """Wait until no other request of the process is at the limiter and none of an older
        task waits (past ``wait_max_s``, go on anyway); the block is this request's time at
        the limiter."""
        ticket = (age, next(self._arrivals))
        deadline = time.monotonic() + wait_max_s
        with self._changed:
            heapq.heappush(self._line, ticket)
            while self._at_limiter or self._line[0] != ticket:
                left = deadline - time.monotonic()
                if left <= 0:
                    break
                self._changed.wait(left)
            ours = not self._at_limiter and self._line[0] == ticket
            self._line.remove(ticket)
            heapq.heapify(self._line)
            self._at_limiter = self._at_limiter or ours
        try:
            yield
        finally:
            with self._changed:
                if ours:
                    self._at_limiter = False
                self._changed.notify_all()


@dataclass(frozen=True)
class TurnTakingSlots:
    """A task's request limiter in a process whose tasks take turns: a request gives up the
    caller's turn, waits in the process's `SlotLine` by the task's ``age`` (smaller: older)
    until it has its slot, and once its answer is in the caller takes a turn again (after a
    failed request it takes none: its retry waits first)."""

    inner: RequestLimiter
    turn: CpuTurn
    line: SlotLine
    age: int

    @contextmanager
    def slot(self) -> Iterator[Any]:
        joined = self.turn.has_joined()
        if joined:
            self.turn.give_back()
        with ExitStack() as held:
            with self.line.first(self.age):
                hold = held.enter_context(self.inner.slot())
            yield hold
        if joined:
            self.turn.take()
