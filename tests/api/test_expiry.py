"""The expiry timer: re-armed on the loop for a revision that moved the earliest deadline, and
not woken for one made on another thread that did not (a geometry frame gives nothing a
lifespan)."""

from __future__ import annotations

import asyncio
import threading
from collections.abc import Callable, Iterator
from typing import cast

import pytest

from api.expiry import ExpiryTimer
from oro_server.kb import KnowledgeBase
from oro_server.settings import CoreSettings


class RecordingLoop:
    """The loop's calls the timer makes, recorded instead of run (nothing waits)."""

    def __init__(self) -> None:
        self.handed: list[Callable[[], None]] = []
        self.armed: list[float] = []

    def call_soon_threadsafe(self, callback: Callable[[], None]) -> None:
        self.handed.append(callback)

    def call_later(self, delay: float, callback: Callable[[], None]) -> Armed:
        self.armed.append(delay)
        return Armed()


class Armed:
    """A timer handle that is only ever cancelled."""

    def cancel(self) -> None:
        pass


@pytest.fixture
def kb() -> Iterator[KnowledgeBase]:
    with KnowledgeBase(CoreSettings()) as kb:
        yield kb


def on_another_thread(work: Callable[[], object]) -> None:
    thread = threading.Thread(target=work)
    thread.start()
    thread.join()


def test_a_revision_on_another_thread_without_lifespans_does_not_wake_the_loop(
    kb: KnowledgeBase,
) -> None:
    loop = RecordingLoop()
    timer = ExpiryTimer(kb, cast(asyncio.AbstractEventLoop, loop))
    on_another_thread(lambda: kb.add(["W_BOX isOn TABLE"]))
    on_another_thread(lambda: kb.remove(["W_BOX isOn TABLE"]))
    assert loop.handed == []
    timer.close()


def test_a_lifespan_given_on_another_thread_re_arms_the_timer_on_the_loop(
    kb: KnowledgeBase,
) -> None:
    loop = RecordingLoop()
    timer = ExpiryTimer(kb, cast(asyncio.AbstractEventLoop, loop))
    on_another_thread(lambda: kb.add(["W_BOX isOn TABLE"], lifespan_s=30.0))
    assert len(loop.handed) == 1
    loop.handed.pop()()  # the loop runs the re-arming
    assert len(loop.armed) == 1 and 0.0 < loop.armed[0] <= 30.0
    # a later revision that leaves the earliest deadline where it is: no wake-up
    on_another_thread(lambda: kb.add(["B_BOX isOn TABLE"]))
    assert loop.handed == []
    # one that removes it: the timer must be re-armed (to nothing)
    on_another_thread(lambda: kb.remove(["W_BOX isOn TABLE"]))
    assert len(loop.handed) == 1
    timer.close()
