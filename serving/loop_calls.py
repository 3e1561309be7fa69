"""Calls handed to an event loop from other threads: in order, and one wake-up for many.

The servers' CPU work runs off the loop (the geometry worker's frames on its thread, commits on
whichever thread makes them), and what it leaves for the loop (a frame's answer, a revision's
events, a viewer's revision, the expiry timer re-armed) goes to the loop as calls.
:func:`calls_on` gives the one :class:`LoopCalls` of a loop, so every part of a server hands its
calls to the same queue:

- :meth:`LoopCalls.post` queues a call, from any thread (the loop's own too); the loop runs the
  calls in the order they were posted, each posted with ``first`` before the others waiting
  with it (what a client waits on, answered before what can follow: a frame's answer before its
  revision's events, which go to other sockets). A call that raises is logged, and the calls
  after it still run;
- the loop is woken once for every call posted until it runs them, not once per call;
- on a thread within :meth:`LoopCalls.held`, a post does not wake the loop: the block's end does,
  once, if a call waits (the geometry worker holds while it applies a frame, so the frame's
  answer and its revision's events reach the loop together, after the frame's work, instead of
  waking the loop, which then waits for the worker's thread, in the middle of it). A call posted
  from another thread meanwhile wakes the loop, which then runs every call waiting, the held
  ones too, in their order.

Once the loop is closed nothing runs what is posted: a post is dropped, and does not fail the
thread that posts it (a commit's events, after the server stopped).
"""

from __future__ import annotations

import asyncio
import contextlib
import logging
import threading
import weakref
from collections.abc import Callable, Iterator

__all__ = ["LoopCalls", "calls_on"]

_log = logging.getLogger(__name__)


class LoopCalls:
    """The calls other threads hand to ``loop``, waiting to run there (see the module)."""

    def __init__(self, loop: asyncio.AbstractEventLoop) -> None:
        #: weakly: :func:`calls_on` keeps this for as long as the loop lives, not longer
        self._loop = weakref.ref(loop)
        self._lock = threading.Lock()
        self._first: list[Callable[[], object]] = []
        self._calls: list[Callable[[], object]] = []
        #: the loop is to run the calls waiting (a wake-up was handed to it, not run yet)
        self._woken = False
        self._holding = threading.local()

    def post(self, call: Callable[[], object], *, first: bool = False) -> None:
        """Run ``call()`` on the loop, after the calls posted before it (``first``: before
        the calls without it that wait with it)."""
        with self._lock:
            (self._first if first else self._calls).append(call)
            if self._woken or self._held():
                return
            self._woken = True
        self._wake()

    @contextlib.contextmanager
    def held(self) -> Iterator[None]:
        """Within the block, this thread's posts do not wake the loop; its end does, if a call
        waits (blocks nest: the outermost's end)."""
        depth: int = getattr(self._holding, "depth", 0)
        self._holding.depth = depth + 1
        try:
            yield
        finally:
            self._holding.depth = depth
            if not depth:
                self._release()

    def _held(self) -> bool:
        return bool(getattr(self._holding, "depth", 0))

    def _release(self) -> None:
        with self._lock:
            if self._woken or not (self._first or self._calls):
                return
            self._woken = True
        self._wake()

    def _wake(self) -> None:
        loop = self._loop()
        try:
            if loop is None:
                raise RuntimeError("the loop is gone")
            loop.call_soon_threadsafe(self._run)
        except RuntimeError:  # the loop is closed: nothing will run them
            with self._lock:
                self._first.clear()
                self._calls.clear()
                self._woken = False

    def _run(self) -> None:
        """On the loop: every call waiting, ``first`` ones first, each in the order posted."""
        with self._lock:
            calls = self._first + self._calls
            self._first, self._calls = [], []
            self._woken = False
        for call in calls:
            try:
                call()
            except Exception:  # noqa: BLE001 -- one failing call must not starve the others
                _log.exception("a call handed to the event loop failed")


_CALLS: weakref.WeakKeyDictionary[asyncio.AbstractEventLoop, LoopCalls] = (
    weakref.WeakKeyDictionary()
)
_CALLS_LOCK = threading.Lock()


def calls_on(loop: asyncio.AbstractEventLoop) -> LoopCalls:
    """The :class:`LoopCalls` of ``loop``: the same one for every caller, as long as the loop
    lives."""
    with _CALLS_LOCK:
        calls = _CALLS.get(loop)
        if calls is None:
            calls = _CALLS[loop] = LoopCalls(loop)
        return calls
