"""Who may take a free `FileSlots` slot next: the waiters in order of priority, host-wide.

A waiter of a priority (a lower number comes first: in an experiment, the task's place in the
order tasks were started) enters a queue: one file in ``<slots>/queue/`` named by its priority,
on which it holds an exclusive ``flock`` while it waits. It may take a slot only while fewer
live waiters are ahead of it than there are free slots, so an older task's request is served
before a younger one's wherever both wait. A file whose lock can be taken belongs to a waiter
that is gone (its process died: the kernel let go of the lock) and is removed by whoever sees it.

The order is a preference, never a reason to stall: a waiter that has waited
``SLOT_PRIORITY_PATIENCE_S`` takes any free slot, as a waiter without a priority always does.
"""

from __future__ import annotations

import contextlib
import fcntl
import itertools
import os
import threading
import time
from pathlib import Path

from idfra.storage import make_dirs

QUEUE_DIR = "queue"
# a waiter this long in the queue takes any free slot (a younger task is slowed, never starved)
SLOT_PRIORITY_PATIENCE_S = 30.0
PRIORITY_DIGITS = 12  # zero-padded: file names sort as priorities do
_SEQUENCE = itertools.count()  # tells apart the waits of one thread


def _free_to_lock(path: Path) -> bool | None:
    """Whether nobody holds a lock on ``path`` (None: the file is gone)."""
    try:
        fd = os.open(path, os.O_RDONLY)
    except FileNotFoundError:
        return None
    try:
        fcntl.flock(fd, fcntl.LOCK_SH | fcntl.LOCK_NB)
    except BlockingIOError:
        return False
    finally:
        os.close(fd)  # closing drops the lock probed for
    return True


class QueuePlace:
    """One waiter's place in the queue of a slots directory, from entering until it leaves."""

    def __init__(self, slots_dir: Path, priority: int) -> None:
        if priority < 0:
            raise ValueError(f"a slot priority is a number >= 0, got {priority}")
        self.queue = Path(slots_dir) / QUEUE_DIR
        make_dirs(self.queue)
        ident = f"{os.getpid()}-{threading.get_ident()}-{next(_SEQUENCE)}"
        self.name = f"{priority:0{PRIORITY_DIGITS}d}-{ident}"
        self.entered = time.monotonic()
        # made under a hidden name and locked before it is renamed into place, so nobody sees
        # the waiter's file unlocked and takes it for a dead waiter's
        hidden = self.queue / f".{self.name}"
        self._fd: int | None = os.open(hidden, os.O_RDWR | os.O_CREAT, 0o600)
        fcntl.flock(self._fd, fcntl.LOCK_EX)
        os.rename(hidden, self.queue / self.name)

    def ahead(self, most: int) -> int:
        """Live waiters before this one, counted up to ``most`` (a dead waiter's file is
        removed on the way): a waiter with that many ahead is not served next whatever the
        rest, so a long queue costs each poll at most ``most`` locks tried."""
        count = 0
        for entry in sorted(os.listdir(self.queue)):
            if entry >= self.name or count >= most:
                break
            if entry.startswith("."):
                continue
            free = _free_to_lock(self.queue / entry)
            if free:
                with contextlib.suppress(FileNotFoundError):
                    os.unlink(self.queue / entry)
            elif free is False:
                count += 1
        return count

    def patient(self) -> bool:
        """Whether it has waited long enough to take any free slot."""
        return time.monotonic() - self.entered >= SLOT_PRIORITY_PATIENCE_S

    def leave(self) -> None:
        if self._fd is None:
            return
        with contextlib.suppress(FileNotFoundError):
            os.unlink(self.queue / self.name)
        os.close(self._fd)
        self._fd = None


def free_slots(paths: list[Path]) -> int:
    """How many of the slot lock files nobody holds now (a snapshot: others may take them); a
    file not made yet is a slot nobody has used."""
    return sum(_free_to_lock(path) is not False for path in paths)
