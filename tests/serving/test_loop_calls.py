"""Calls handed to an event loop (:mod:`serving.loop_calls`): run there in the order posted, the
``first`` ones first; one wake-up of the loop for every call posted until it runs them; a held
thread's posts wake it only at the block's end; nothing fails once the loop is closed."""

from __future__ import annotations

import asyncio
import gc
import logging
import threading
import weakref
from collections.abc import Iterator

import pytest

from serving.loop_calls import LoopCalls, calls_on
from tests.counting_loop import CountingLoop


@pytest.fixture
def loop() -> Iterator[CountingLoop]:
    loop = CountingLoop()
    try:
        yield loop
    finally:
        loop.close()


def run_handed(loop: asyncio.AbstractEventLoop) -> None:
    """Run what was handed to ``loop`` (it is not running): the calls waiting, then stop."""
    loop.call_soon(loop.stop)
    loop.run_forever()


def in_thread(target: object) -> None:
    assert callable(target)
    thread = threading.Thread(target=target)
    thread.start()
    thread.join()


def test_calls_from_several_threads_run_in_the_order_posted_after_one_wake_up(
    loop: CountingLoop,
) -> None:
    calls = calls_on(loop)
    ran: list[str] = []
    calls.post(lambda: ran.append("main 1"))
    in_thread(lambda: calls.post(lambda: ran.append("thread")))
    calls.post(lambda: ran.append("main 2"))
    assert ran == []  # nothing runs off the loop
    assert loop.handed == 1

    run_handed(loop)

    assert ran == ["main 1", "thread", "main 2"]
    calls.post(lambda: ran.append("after"))  # the loop ran them: the next post wakes it again
    assert loop.handed == 2
    run_handed(loop)
    assert ran[-1] == "after"


def test_a_call_posted_first_runs_before_the_others_waiting_with_it(loop: CountingLoop) -> None:
    calls = calls_on(loop)
    ran: list[str] = []
    calls.post(lambda: ran.append("event 1"))
    calls.post(lambda: ran.append("answer 1"), first=True)
    calls.post(lambda: ran.append("event 2"))
    calls.post(lambda: ran.append("answer 2"), first=True)

    run_handed(loop)

    assert ran == ["answer 1", "answer 2", "event 1", "event 2"]


def test_a_held_threads_posts_wake_the_loop_once_at_the_outermost_blocks_end(
    loop: CountingLoop,
) -> None:
    calls = calls_on(loop)
    ran: list[str] = []
    handed_within: list[int] = []

    def worker() -> None:
        with calls.held():
            calls.post(lambda: ran.append("events"))
            with calls.held():
                calls.post(lambda: ran.append("answer"), first=True)
            handed_within.append(loop.handed)  # the inner block's end wakes nothing
        handed_within.append(loop.handed)

    in_thread(worker)

    assert handed_within == [0, 1]
    run_handed(loop)
    assert ran == ["answer", "events"]


def test_a_held_block_that_posts_nothing_wakes_nothing(loop: CountingLoop) -> None:
    with calls_on(loop).held():
        pass
    assert loop.handed == 0


def test_a_post_from_another_thread_while_one_holds_runs_the_held_calls_too_in_order(
    loop: CountingLoop,
) -> None:
    calls = calls_on(loop)
    ran: list[str] = []
    posted = threading.Event()
    other_posted = threading.Event()

    def worker() -> None:
        with calls.held():
            calls.post(lambda: ran.append("held"))
            posted.set()
            assert other_posted.wait(timeout=30)
            run_handed(loop)  # the loop runs what waits, the held call too (before the end)
            calls.post(lambda: ran.append("held, later"))
        assert loop.handed == 2  # and the block's end wakes it for the later one

    thread = threading.Thread(target=worker)
    thread.start()
    assert posted.wait(timeout=30)
    calls.post(lambda: ran.append("other"))  # not held: it wakes the loop
    assert loop.handed == 1
    other_posted.set()
    thread.join()

    run_handed(loop)
    assert ran == ["held", "other", "held, later"]


def test_a_call_that_fails_is_logged_and_the_calls_after_it_run(
    loop: CountingLoop, caplog: pytest.LogCaptureFixture
) -> None:
    calls = calls_on(loop)
    ran: list[str] = []

    def fail() -> None:
        raise RuntimeError("this call fails")

    calls.post(fail)
    calls.post(lambda: ran.append("after"))
    with caplog.at_level(logging.ERROR, logger="serving.loop_calls"):
        run_handed(loop)

    assert ran == ["after"]
    assert "a call handed to the event loop failed" in caplog.text
    assert "this call fails" in caplog.text


def test_once_the_loop_is_closed_a_post_is_dropped_and_does_not_raise() -> None:
    loop = asyncio.new_event_loop()
    calls = calls_on(loop)
    loop.close()
    ran: list[str] = []

    calls.post(lambda: ran.append("never"))  # a commit's events after the server stopped
    with calls.held():
        calls.post(lambda: ran.append("never, held"))

    assert ran == []


def test_every_caller_gets_the_loops_one_queue_and_it_goes_with_the_loop() -> None:
    first, second = asyncio.new_event_loop(), asyncio.new_event_loop()
    try:
        calls = calls_on(first)
        assert calls_on(first) is calls
        assert calls_on(second) is not calls
        assert isinstance(calls, LoopCalls)
    finally:
        first.close()
        second.close()
    gone = weakref.ref(calls)
    del calls, first
    gc.collect()
    assert gone() is None  # kept for as long as the loop lives, not longer
