"""Group commit for the server: votes that arrive while a commit is being synced to disk
are written together in the next transaction, so one fsync answers many of them.

Every job's caller is answered only after the transaction holding its job has committed
(``synchronous=FULL``), so an acknowledged vote is durable.
"""

from __future__ import annotations

import asyncio
from collections.abc import AsyncIterator
from contextlib import asynccontextmanager, suppress
from typing import Any

from idfra.survey.database import SurveyDatabase, WriteJob

MAX_BATCH = 256  # jobs in one transaction at most


class GroupWriter:
    def __init__(self, db: SurveyDatabase) -> None:
        self.db = db
        self._queue: asyncio.Queue[tuple[WriteJob, asyncio.Future[Any]]] | None = None
        self._task: asyncio.Task[None] | None = None

    async def submit(self, job: WriteJob) -> Any:
        """Run ``job`` in the next batch; its value, or its exception, once committed."""
        if self._queue is None:
            raise RuntimeError("the writer is not running")
        future: asyncio.Future[Any] = asyncio.get_running_loop().create_future()
        await self._queue.put((job, future))
        return await future

    async def _run(self) -> None:
        assert self._queue is not None
        while True:
            batch = [await self._queue.get()]
            while not self._queue.empty() and len(batch) < MAX_BATCH:
                batch.append(self._queue.get_nowait())
            try:
                outcomes = await asyncio.to_thread(self.db.write_batch, [job for job, _ in batch])
            except Exception as exc:  # the whole transaction failed: every caller hears so
                for _, future in batch:
                    if not future.done():
                        future.set_exception(exc)
                continue
            for (_, future), outcome in zip(batch, outcomes, strict=True):
                if future.done():
                    continue
                if outcome.error is not None:
                    future.set_exception(outcome.error)
                else:
                    future.set_result(outcome.value)

    @asynccontextmanager
    async def running(self, _app: Any = None) -> AsyncIterator[None]:
        """The app's lifespan: the writer runs while the server does."""
        self._queue = asyncio.Queue()
        self._task = asyncio.create_task(self._run())
        try:
            yield
        finally:
            self._task.cancel()
            with suppress(asyncio.CancelledError):
                await self._task
            self._queue = None
