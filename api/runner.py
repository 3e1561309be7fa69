"""Running core calls off the event loop, with a time limit.

Short core operations (a revision, a find over a model) run on the loop: they take well under a
millisecond and a thread hop would cost more. User queries (SPARQL, and a find or check past the
inline budget) run in processes the server can end (:mod:`api.query_process`). What else may run
long (history finds over a past state, graph exports) goes through :class:`QueryRunner`: a bounded
pool of worker threads and a deadline after which the client gets 503. A call past its deadline
cannot be interrupted on its thread: it finishes and its result is dropped; the bounded pool keeps
such calls from piling up.
"""

from __future__ import annotations

import asyncio
from collections.abc import Callable
from concurrent.futures import ThreadPoolExecutor
from typing import TypeVar

from oro_server.exceptions import QueryTimeout

T = TypeVar("T")


class QueryRunner:
    def __init__(self, workers: int, timeout_s: float) -> None:
        self._pool = ThreadPoolExecutor(max_workers=workers, thread_name_prefix="oro-query")
        self.timeout_s = timeout_s
        self._slots = asyncio.Semaphore(workers)

    async def run(self, call: Callable[[], T], what: str) -> T:
        loop = asyncio.get_running_loop()
        try:
            async with asyncio.timeout(self.timeout_s):
                await self._slots.acquire()
                future = loop.run_in_executor(self._pool, call)
                # the slot is freed when the thread is really done, not when we stop waiting
                future.add_done_callback(lambda _: self._slots.release())
                return await asyncio.shield(future)
        except TimeoutError:
            raise QueryTimeout(
                f"{what} ran past the {self.timeout_s:g} s limit and was cut",
                limit_s=self.timeout_s,
            ) from None

    def close(self) -> None:
        self._pool.shutdown(wait=False, cancel_futures=True)
