"""Subscriptions over a real socket (the app served by uvicorn on loopback): callbacks fire after
changes, one-shot and cancel stop them, failing callbacks are logged, a closed socket is reported.

No sleeps: each test waits on an event set by a callback, with a timeout. To show that something
did *not* fire, the test makes a later change that fires another subscription on the same socket:
events are delivered in order, one at a time, so by then the earlier one would have arrived.
"""

from __future__ import annotations

import asyncio
import logging
import threading
from collections.abc import Iterator

import pytest

from api.app import create_app
from api.settings import ServerSettings
from clients import (
    AsyncKnowledgeClient,
    BadRequest,
    Event,
    KnowledgeClient,
    OroClientError,
    ParseError,
    TransportError,
    Trigger,
    Unauthorized,
)
from oro_server.kb import KnowledgeBase
from tests.api.conftest import LiveServer

WAIT = 5.0


class Collector:
    """A callback that keeps the events and lets the test wait for the n-th one."""

    def __init__(self) -> None:
        self.events: list[Event] = []
        self._changed = threading.Condition()

    def __call__(self, event: Event) -> None:
        with self._changed:
            self.events.append(event)
            self._changed.notify_all()

    def wait_for(self, count: int) -> list[Event]:
        with self._changed:
            assert self._changed.wait_for(lambda: len(self.events) >= count, WAIT), self.events
            return list(self.events)


@pytest.fixture
def kb(live_server: LiveServer) -> Iterator[KnowledgeClient]:
    with KnowledgeClient(live_server.url) as knowledge:
        yield knowledge


def test_a_plain_request_over_the_socket(kb: KnowledgeClient) -> None:
    kb += ["W_BOX isOn TABLE"]
    assert kb["?x isAt TABLE"] == [{"x": "W_BOX"}]
    assert kb.health().status == "ok"


def test_a_callback_fires_after_a_change(kb: KnowledgeClient) -> None:
    seen = Collector()
    subscription = kb.subscribe("?x isAt TABLE", seen)
    assert subscription.active
    assert subscription.models == ("myself",)
    assert subscription.trigger is Trigger.NEW_MATCHES

    revision = kb.add(["W_BOX isOn TABLE"]).number

    [event] = seen.wait_for(1)
    assert event == Event(
        subscription.id, "myself", revision, Trigger.NEW_MATCHES, ({"x": "W_BOX"},)
    )


def test_a_subscription_watches_its_views_model(kb: KnowledgeClient) -> None:
    kb.create_model("PATRICK")
    seen = Collector()
    kb.model("PATRICK").subscribe(["?x isOn TABLE"], seen, trigger="becomes_true")

    kb += ["W_BOX isOn TABLE"]  # the robot's model: not watched
    kb.model("PATRICK").add(["B_BOX isOn TABLE"])

    [event] = seen.wait_for(1)
    assert (event.model, event.trigger, event.bindings) == (
        "PATRICK",
        Trigger.BECOMES_TRUE,
        ({"x": "B_BOX"},),
    )


def test_one_shot_fires_once(kb: KnowledgeClient) -> None:
    once, later = Collector(), Collector()
    subscription = kb.subscribe(["?x isOn TABLE"], once, one_shot=True)
    kb.subscribe(["?x isOn SHELF"], later)

    kb += ["W_BOX isOn TABLE"]
    once.wait_for(1)
    kb += ["B_BOX isOn TABLE"]
    kb += ["B_BOX isOn SHELF"]
    later.wait_for(1)

    assert [e.bindings for e in once.events] == [({"x": "W_BOX"},)]
    assert not subscription.active
    subscription.cancel()  # spent: cancelling is a no-op


def test_cancel_stops_the_callback(kb: KnowledgeClient) -> None:
    cancelled, later = Collector(), Collector()
    with kb.subscribe(["?x isOn TABLE"], cancelled) as subscription:
        kb.subscribe(["?x isOn SHELF"], later)
    assert not subscription.active

    kb += ["W_BOX isOn TABLE"]
    kb += ["W_BOX isOn SHELF"]
    later.wait_for(1)

    assert cancelled.events == []


def test_a_failing_callback_is_logged_and_the_next_events_still_come(
    kb: KnowledgeClient, caplog: pytest.LogCaptureFixture
) -> None:
    seen = Collector()

    def fails(event: Event) -> None:
        seen(event)
        raise RuntimeError("the callback broke")

    subscription = kb.subscribe(["?x isOn TABLE"], fails)
    with caplog.at_level(logging.ERROR, logger="clients.subscriptions"):
        kb += ["W_BOX isOn TABLE"]
        kb += ["B_BOX isOn TABLE"]
        seen.wait_for(2)  # the first failure did not stop the second event
        kb.close()  # the dispatcher is done: every record is in

    failures = [r for r in caplog.records if subscription.id in r.getMessage()]
    assert len(failures) >= 1
    assert isinstance(failures[0].exc_info, tuple)
    assert "the callback broke" in str(failures[0].exc_info[1])


def test_a_bad_subscription_is_refused_with_the_servers_error(kb: KnowledgeClient) -> None:
    with pytest.raises(ParseError) as caught:
        kb.subscribe(["?x isOn"], Collector())
    assert caught.value.kind == "parse_error"

    seen = Collector()
    kb.subscribe(["?x isOn TABLE"], seen)  # the socket is still usable
    kb += ["W_BOX isOn TABLE"]
    seen.wait_for(1)


def test_a_subscription_past_the_sockets_cap_is_refused_and_the_others_keep_firing(
    server_kb: KnowledgeBase,
) -> None:
    settings = ServerSettings(memory=True, max_ws_subscriptions_per_socket=2)
    with (
        LiveServer(create_app(settings, kb=server_kb)) as server,
        KnowledgeClient(server.url) as kb,
    ):
        seen = Collector()
        kb.subscribe(["?x isOn TABLE"], seen)
        kb.subscribe(["?x isAt TABLE"], seen)

        with pytest.raises(BadRequest) as caught:
            kb.subscribe(["?x isIn PINK_TRASHBIN"], Collector())

        assert caught.value.kind == "too_many_subscriptions"
        assert caught.value.detail["limit"] == 2
        kb += ["W_BOX isOn TABLE"]
        assert [e.bindings for e in seen.wait_for(2)] == [({"x": "W_BOX"},)] * 2


def test_a_closed_socket_is_reported(
    server_kb: KnowledgeBase, caplog: pytest.LogCaptureFixture
) -> None:
    server = LiveServer(create_app(ServerSettings(memory=True), kb=server_kb))
    closed = threading.Event()
    reasons: list[OroClientError] = []

    def on_close(error: OroClientError) -> None:
        reasons.append(error)
        closed.set()

    with server, KnowledgeClient(server.url) as kb:
        subscription = kb.subscribe(["?x isOn TABLE"], Collector(), on_close=on_close)
        with caplog.at_level(logging.WARNING, logger="clients.subscriptions"):
            server.server.should_exit = True  # the server goes away under the subscription
            assert closed.wait(WAIT)

        assert not subscription.active
        assert isinstance(subscription.error, TransportError)
        assert reasons == [subscription.error]
        assert any("closed" in r.getMessage() for r in caplog.records)


def test_the_socket_needs_the_token(server_kb: KnowledgeBase) -> None:
    with LiveServer(create_app(ServerSettings(memory=True, token="s3cret"), kb=server_kb)) as s:
        with KnowledgeClient(s.url) as anonymous, pytest.raises(Unauthorized) as caught:
            anonymous.subscribe(["?x isOn TABLE"], Collector())
        assert caught.value.status == 401

        with KnowledgeClient(s.url, token="s3cret") as kb:
            seen = Collector()
            kb.subscribe(["?x isOn TABLE"], seen)
            kb += ["W_BOX isOn TABLE"]
            seen.wait_for(1)


def test_without_a_callback_events_are_queued_to_be_polled(kb: KnowledgeClient) -> None:
    polled = kb.subscribe(["?x isOn TABLE"])
    seen = Collector()
    kb.subscribe(["?x isOn TABLE"], seen)  # one with a callback: its events are not queued

    revision = kb.add(["W_BOX isOn TABLE"]).number
    kb.model("myself").add(["B_BOX isOn TABLE"])

    first = kb.events.get(timeout=WAIT)
    assert first == Event(polled.id, "myself", revision, Trigger.NEW_MATCHES, ({"x": "W_BOX"},))
    assert kb.model("myself").events.get(timeout=WAIT).bindings == ({"x": "B_BOX"},)  # shared
    seen.wait_for(2)  # events come in order: any other queued event would be there by now
    assert kb.events.empty()


def test_one_shot_and_models_are_positional_as_in_pykb(kb: KnowledgeClient) -> None:
    kb.create_model("BOB")
    once = kb.subscribe(["?x isIn ROOM"], None, True, ["BOB"])
    assert (once.one_shot, once.models) == (True, ("BOB",))

    kb.model("BOB").add(["alfred isIn ROOM"])
    kb.model("BOB").add(["bob isIn ROOM"])
    kb.subscribe(["?x isIn GARDEN"])
    kb += ["carl isIn GARDEN"]

    assert [kb.events.get(timeout=WAIT).bindings for _ in range(2)] == [
        ({"x": "alfred"},),
        ({"x": "carl"},),
    ]
    assert not once.active


# -- async -------------------------------------------------------------------------------------


def test_async_subscriptions(live_server: LiveServer) -> None:
    async def scenario() -> None:
        async with AsyncKnowledgeClient(live_server.url) as kb:
            fired = asyncio.Event()
            events: list[Event] = []

            async def on_event(event: Event) -> None:  # a coroutine callback
                events.append(event)
                fired.set()

            once = await kb.subscribe(["?x isOn TABLE"], on_event, one_shot=True)
            later: list[Event] = []
            later_fired = asyncio.Event()

            def on_later(event: Event) -> None:  # a plain callback
                later.append(event)
                later_fired.set()

            cancelled = await kb.subscribe(["?x isOn SHELF"], on_later)
            shelf = await kb.subscribe(["?x isOn SHELF"], on_later)
            await cancelled.cancel()
            assert not cancelled.active

            revision = (await kb.add(["W_BOX isOn TABLE"])).number
            await asyncio.wait_for(fired.wait(), WAIT)
            await kb.add(["B_BOX isOn TABLE", "B_BOX isOn SHELF"])
            await asyncio.wait_for(later_fired.wait(), WAIT)

            assert events == [
                Event(once.id, "myself", revision, Trigger.NEW_MATCHES, ({"x": "W_BOX"},))
            ]
            assert not once.active
            assert [e.subscription for e in later] == [shelf.id]

            with pytest.raises(ParseError):
                await kb.subscribe(["?x isOn"], on_later)

            polled = await kb.subscribe(["?x isIn PINK_TRASHBIN"])  # no callback: queued
            polled_revision = (await kb.add(["W_BOX isIn PINK_TRASHBIN"])).number
            event = await asyncio.wait_for(kb.events.get(), WAIT)
            assert event == Event(
                polled.id, "myself", polled_revision, Trigger.NEW_MATCHES, ({"x": "W_BOX"},)
            )

    asyncio.run(scenario())
