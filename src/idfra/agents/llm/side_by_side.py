"""Questions asked at once (a knockout round, Table I's rankings): independent model calls in
threads, answers in order.

A shared `LLMClient` is thread-safe, and whatever bounds the requests in flight (an
experiment's request slots) bounds these too. The asking thread waits for the others inside
``waiting()``: in an experiment's worker that gives up the task's turn at the CPU
(`TaskTurn.waiting`), so the process's other tasks compute meanwhile.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from concurrent.futures import ThreadPoolExecutor
from contextlib import AbstractContextManager, nullcontext
from dataclasses import dataclass
from typing import TypeVar

T = TypeVar("T")
R = TypeVar("R")


@dataclass(frozen=True)
class SideBySide:
    """At most ``asks`` calls at once (1: one after another, in the caller's thread)."""

    asks: int = 1
    waiting: Callable[[], AbstractContextManager[object]] = nullcontext

    def __post_init__(self) -> None:
        if self.asks < 1:
            raise ValueError(f"SideBySide needs asks >= 1, got {self.asks}")

    def map(self, fn: Callable[[T], R], items: Sequence[T]) -> list[R]:
        """``fn`` of every item, in the items' order; where calls raise, the error of the
        first such item is raised once every call has ended."""
        if self.asks == 1 or len(items) < 2:
            return [fn(item) for item in items]
        with (
            self.waiting(),
            ThreadPoolExecutor(
                max_workers=min(self.asks, len(items)), thread_name_prefix="ask"
            ) as pool,
        ):
            futures = [pool.submit(fn, item) for item in items]
            return [future.result() for future in futures]


ONE_AT_A_TIME = SideBySide()
