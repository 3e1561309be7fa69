"""Retracting expired statements on time: a wake-up at the next deadline, never a polling loop.

After every revision (whichever thread made it) the timer is re-armed for the earliest deadline;
when it fires, the knowledge base retracts what is due, which is itself a revision that re-arms it.
A revision made on the loop's own thread (every request's) re-arms it there and then; one made on
another thread (the geometry worker's frames) hands the re-arming to the loop only when it moved
the earliest deadline, so a frame that gives nothing a lifespan does not wake the loop for it
(and with the other calls waiting for the loop: :func:`serving.loop_calls.calls_on`).
"""

from __future__ import annotations

import asyncio
import threading
import time

from oro_server.kb import KnowledgeBase
from oro_server.types import Revision
from serving.loop_calls import calls_on


class ExpiryTimer:
    def __init__(self, kb: KnowledgeBase, loop: asyncio.AbstractEventLoop) -> None:
        self._kb = kb
        self._loop = loop
        self._calls = calls_on(loop)
        self._handle: asyncio.TimerHandle | None = None
        #: the deadline the timer is armed for (``None``: none), as of the last re-arming
        self._armed_for: float | None = None
        self._closed = False
        self._loop_thread = threading.get_ident()  # made on the loop, by the app's lifespan
        kb.add_revision_listener(self._on_revision)
        self._arm()

    def _on_revision(self, revision: Revision) -> None:
        if self._closed:
            return
        if threading.get_ident() == self._loop_thread:
            self._arm()  # no hand-off (and no wake-up of the loop) needed
        elif self._kb.next_expiry() != self._armed_for:
            self._calls.post(self._arm)

    def _arm(self) -> None:
        if self._handle is not None:
            self._handle.cancel()
            self._handle = None
        deadline = self._kb.next_expiry()
        self._armed_for = deadline
        if deadline is None or self._closed:
            return
        delay = max(0.0, deadline - time.time())
        self._handle = self._loop.call_later(delay, self._fire)

    def _fire(self) -> None:
        self._handle = None
        self._kb.expire()
        self._arm()

    def close(self) -> None:
        self._closed = True
        self._kb.remove_revision_listener(self._on_revision)
        if self._handle is not None:
            self._handle.cancel()
