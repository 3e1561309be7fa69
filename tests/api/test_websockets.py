"""``WS /events``: subscriptions to patterns, their events right after the changes, bad input.

No sleeps: every wait is a blocking receive. To show that something did *not* fire, the tests
make it precede something that does (events of one revision come in subscription order, and a
socket's messages in the order they were produced): the next message is the one that fires.
"""

from __future__ import annotations

import asyncio
import base64
import contextlib
import json
import os
import socket
import threading
from collections.abc import Iterator
from typing import Any

import httpx
import pytest
import uvicorn
from fastapi import FastAPI
from fastapi.testclient import TestClient
from starlette.testclient import WebSocketDenialResponse, WebSocketTestSession
from websockets.exceptions import ConnectionClosed, InvalidStatus
from websockets.sync.client import ClientConnection, connect

from api import websockets as websockets_module
from api.cli import uvicorn_config
from api.settings import ServerSettings
from api.websockets import EventHub, encode
from oro_server.kb import KnowledgeBase
from tests.api.conftest import LiveServer
from tests.api.rest import SCENE, add
from tests.counting_loop import CountingLoop

#: the websocket message limit of these tests' server, in bytes
LIMIT = 1_000
AT_TABLE = ["?x isAt TABLE"]


@pytest.fixture
def server_settings() -> ServerSettings:
    return ServerSettings(memory=True, max_ws_message_bytes=LIMIT)


@pytest.fixture
def scene(server_kb: KnowledgeBase) -> KnowledgeBase:
    server_kb.add(SCENE)
    return server_kb


@pytest.fixture
def ws(client: TestClient, scene: KnowledgeBase) -> Iterator[WebSocketTestSession]:
    with client.websocket_connect("/events") as socket:
        yield socket


# --- helpers: one request, one reply -----------------------------------------------------------


def subscribe(ws: WebSocketTestSession, patterns: list[str], **options: Any) -> str:
    ws.send_json({"subscribe": {"patterns": patterns, **options}})
    reply = ws.receive_json()
    assert set(reply) == {"subscribed", "models"}, reply
    subscription: str = reply["subscribed"]
    return subscription


def unsubscribe(ws: WebSocketTestSession, subscription: str) -> None:
    ws.send_json({"unsubscribe": subscription})
    assert ws.receive_json() == {"unsubscribed": subscription}


def event(ws: WebSocketTestSession) -> dict[str, Any]:
    message: dict[str, Any] = ws.receive_json()
    assert "event" in message, message
    return message


def error(ws: WebSocketTestSession, kind: str) -> dict[str, Any]:
    reply: dict[str, Any] = ws.receive_json()
    assert set(reply) == {"error", "message", "detail"}, reply
    assert reply["error"] == kind, reply
    assert reply["message"]
    return reply


def still_works(ws: WebSocketTestSession, kb: KnowledgeBase) -> None:
    """The socket is open and serving: a new subscription is answered, and fires."""
    subscription = subscribe(ws, ["?x isIn PINK_TRASHBIN"])
    revision = kb.add(["B_BOX isIn PINK_TRASHBIN"]).number
    assert event(ws) == {
        "event": subscription,
        "model": "myself",
        "revision": revision,
        "trigger": "new_matches",
        "bindings": [{"x": "B_BOX"}],
    }


# --- subscribing, and the events that follow ---------------------------------------------------


def test_subscribing_answers_the_id_and_the_models_as_sent(ws: WebSocketTestSession) -> None:
    ws.send_json({"subscribe": {"patterns": AT_TABLE}})
    default = ws.receive_json()
    ws.send_json({"subscribe": {"patterns": AT_TABLE, "models": ["ROBOT", "myself"]}})
    aliased = ws.receive_json()

    assert default["models"] == ["myself"]
    assert aliased["models"] == ["ROBOT", "myself"]
    assert default["subscribed"] != aliased["subscribed"]
    assert all(isinstance(r["subscribed"], str) and r["subscribed"] for r in (default, aliased))


def test_a_box_put_on_the_table_fires_the_inferred_is_at(
    ws: WebSocketTestSession, scene: KnowledgeBase
) -> None:
    subscription = subscribe(ws, AT_TABLE)

    revision = scene.add(["W_BOX isOn TABLE"])

    assert event(ws) == {
        "event": subscription,
        "model": "myself",
        "revision": revision.number,
        "trigger": "new_matches",
        "bindings": [{"x": "W_BOX"}],
    }


def test_an_event_holds_only_the_new_matches(
    ws: WebSocketTestSession, scene: KnowledgeBase
) -> None:
    scene.add(["W_BOX isOn TABLE"])  # already true when subscribing: never fires
    subscription = subscribe(ws, AT_TABLE)

    first = scene.add(["B_BOX isOn TABLE"])
    second = scene.add(["PINK_TRASHBIN isOn TABLE", "PATRICK isAt TABLE"])

    assert event(ws) == {
        "event": subscription,
        "model": "myself",
        "revision": first.number,
        "trigger": "new_matches",
        "bindings": [{"x": "B_BOX"}],
    }
    later = event(ws)
    assert later["revision"] == second.number
    assert sorted(later["bindings"], key=lambda b: b["x"]) == [
        {"x": "PATRICK"},
        {"x": "PINK_TRASHBIN"},
    ]


def test_a_change_over_http_fires_with_the_revision_it_answered(
    client: TestClient, ws: WebSocketTestSession
) -> None:
    subscription = subscribe(ws, ["?box hasColor ?color", "?box isOn TABLE"])

    result = add(client, ["B_BOX isOn TABLE"])

    assert event(ws) == {
        "event": subscription,
        "model": "myself",
        "revision": result["revision"],
        "trigger": "new_matches",
        "bindings": [{"box": "B_BOX", "color": "black"}],
    }


def test_an_event_names_the_real_model_when_subscribed_by_alias(
    ws: WebSocketTestSession, scene: KnowledgeBase
) -> None:
    subscription = subscribe(ws, AT_TABLE, models=["ROBOT"])

    scene.add(["W_BOX isOn TABLE"])

    message = event(ws)
    assert message["event"] == subscription
    assert message["model"] == "myself"


def test_a_subscription_on_patricks_model_fires_only_for_patricks_changes(
    client: TestClient, ws: WebSocketTestSession, scene: KnowledgeBase
) -> None:
    scene.create_model("PATRICK")
    subscription = subscribe(ws, AT_TABLE, models=["PATRICK"])

    scene.add(["W_BOX isOn TABLE"])  # the robot's model: nothing for PATRICK
    result = add(client, ["B_BOX isOn TABLE"], model="PATRICK")

    assert event(ws) == {
        "event": subscription,
        "model": "PATRICK",
        "revision": result["revision"],
        "trigger": "new_matches",
        "bindings": [{"x": "B_BOX"}],
    }


def test_a_subscription_on_all_models_fires_for_a_model_made_after_it(
    client: TestClient, ws: WebSocketTestSession
) -> None:
    ws.send_json({"subscribe": {"patterns": AT_TABLE, "models": ["all"]}})
    reply = ws.receive_json()
    assert reply["models"] == ["all"]

    assert client.put("/models/CAROL").status_code == 201
    result = add(client, ["W_BOX isOn TABLE"], model="CAROL")

    message = event(ws)
    assert message["event"] == reply["subscribed"]
    assert (message["model"], message["revision"]) == ("CAROL", result["revision"])
    assert message["bindings"] == [{"x": "W_BOX"}]


def test_one_change_to_two_models_fires_once_in_each(
    client: TestClient, ws: WebSocketTestSession, scene: KnowledgeBase
) -> None:
    scene.create_model("PATRICK")
    subscription = subscribe(ws, AT_TABLE, models=["myself", "PATRICK"])

    result = add(client, ["W_BOX isOn TABLE"], model="myself,PATRICK")

    events = [event(ws), event(ws)]
    assert {m["model"] for m in events} == {"myself", "PATRICK"}
    for message in events:
        assert message["event"] == subscription
        assert message["revision"] == result["revision"]
        assert message["bindings"] == [{"x": "W_BOX"}]


# --- one-shot subscriptions and triggers --------------------------------------------------------


def test_a_one_shot_subscription_fires_once(ws: WebSocketTestSession, scene: KnowledgeBase) -> None:
    once = subscribe(ws, AT_TABLE, one_shot=True)
    always = subscribe(ws, AT_TABLE)

    scene.add(["W_BOX isOn TABLE"])
    assert [event(ws)["event"], event(ws)["event"]] == [once, always]

    scene.add(["B_BOX isOn TABLE"])
    assert event(ws)["event"] == always  # not `once`: it would have come first


def test_becomes_true_fires_when_the_patterns_start_to_hold_and_not_while_they_do(
    ws: WebSocketTestSession, scene: KnowledgeBase
) -> None:
    subscription = subscribe(ws, AT_TABLE, trigger="becomes_true")
    probe = subscribe(ws, AT_TABLE)

    started = scene.add(["W_BOX isOn TABLE"])
    assert event(ws) == {
        "event": subscription,
        "model": "myself",
        "revision": started.number,
        "trigger": "becomes_true",
        "bindings": [{"x": "W_BOX"}],
    }
    assert event(ws)["event"] == probe

    scene.add(["B_BOX isOn TABLE"])  # still true: no new firing
    assert event(ws)["event"] == probe


def test_becomes_false_fires_with_no_bindings_when_the_last_match_goes(
    ws: WebSocketTestSession, scene: KnowledgeBase
) -> None:
    scene.add(["W_BOX isOn TABLE", "B_BOX isOn TABLE"])
    subscription = subscribe(ws, AT_TABLE, trigger="becomes_false")
    probe = subscribe(ws, ["?x isIn PINK_TRASHBIN"])

    scene.revise(remove=["W_BOX isOn TABLE"], add=["W_BOX isIn PINK_TRASHBIN"])
    assert event(ws)["event"] == probe  # B_BOX is still on it

    stopped = scene.revise(remove=["B_BOX isOn TABLE"], add=["B_BOX isIn PINK_TRASHBIN"])
    assert event(ws) == {
        "event": subscription,
        "model": "myself",
        "revision": stopped.number,
        "trigger": "becomes_false",
        "bindings": [],
    }
    assert event(ws)["event"] == probe


def test_an_unknown_trigger_is_an_error_naming_the_field(
    ws: WebSocketTestSession, scene: KnowledgeBase
) -> None:
    ws.send_json({"subscribe": {"patterns": AT_TABLE, "trigger": "sometimes"}})

    reply = error(ws, "invalid_argument")
    assert reply["detail"]["field"] == "trigger"
    assert "sometimes" in reply["message"]
    assert "becomes_true" in reply["message"]  # the choices
    still_works(ws, scene)


# --- unsubscribing ------------------------------------------------------------------------------


def test_an_unsubscribed_subscription_fires_no_more(
    ws: WebSocketTestSession, scene: KnowledgeBase
) -> None:
    gone = subscribe(ws, AT_TABLE)

    ws.send_json({"unsubscribe": gone})
    assert ws.receive_json() == {"unsubscribed": gone}
    kept = subscribe(ws, AT_TABLE)
    scene.add(["W_BOX isOn TABLE"])

    assert event(ws)["event"] == kept  # `gone`, older, would have come first


def test_unsubscribing_one_subscription_keeps_the_others(
    ws: WebSocketTestSession, scene: KnowledgeBase
) -> None:
    kept = subscribe(ws, AT_TABLE)
    gone = subscribe(ws, AT_TABLE)
    unsubscribe(ws, gone)

    scene.add(["W_BOX isOn TABLE"])
    scene.add(["B_BOX isOn TABLE"])

    assert [event(ws)["event"], event(ws)["event"]] == [kept, kept]


@pytest.mark.parametrize("subscription", ["0123456789abcdef", 42, None])
def test_unsubscribing_an_unknown_id_is_an_error(
    ws: WebSocketTestSession, scene: KnowledgeBase, subscription: Any
) -> None:
    ws.send_json({"unsubscribe": subscription})

    reply = error(ws, "invalid_argument")
    assert reply["detail"]["field"] == "unsubscribe"
    still_works(ws, scene)


def test_a_socket_cannot_unsubscribe_another_sockets_subscription(
    client: TestClient, ws: WebSocketTestSession, scene: KnowledgeBase
) -> None:
    with client.websocket_connect("/events") as other:
        theirs = subscribe(other, AT_TABLE)

        ws.send_json({"unsubscribe": theirs})
        error(ws, "invalid_argument")
        scene.add(["W_BOX isOn TABLE"])

        assert event(other)["event"] == theirs


# --- bad input: an error reply, and the socket stays open ---------------------------------------


@pytest.mark.parametrize(
    ("text", "kind", "field"),
    [
        ('{"subscribe": ', "parse_error", None),
        ("not json", "parse_error", None),
        ("[1, 2]", "invalid_argument", None),
        ('"subscribe"', "invalid_argument", None),
        ("{}", "invalid_argument", None),
        (
            '{"subscribe": {"patterns": ["?x isAt TABLE"]}, "unsubscribe": "x"}',
            "invalid_argument",
            None,
        ),
        ('{"subscribe": ["?x isAt TABLE"]}', "invalid_argument", "subscribe"),
        ('{"subscribe": {}}', "invalid_argument", "patterns"),
        ('{"subscribe": {"patterns": "?x isAt TABLE"}}', "invalid_argument", "patterns"),
        ('{"subscribe": {"patterns": []}}', "invalid_argument", "patterns"),
        (
            '{"subscribe": {"patterns": ["?x isAt TABLE"], "models": [1]}}',
            "invalid_argument",
            "models",
        ),
        (
            '{"subscribe": {"patterns": ["?x isAt TABLE"], "one_shot": "yes"}}',
            "invalid_argument",
            "one_shot",
        ),
    ],
)
def test_a_bad_message_is_answered_with_an_error_and_the_socket_stays_open(
    ws: WebSocketTestSession, scene: KnowledgeBase, text: str, kind: str, field: str | None
) -> None:
    ws.send_text(text)

    reply = error(ws, kind)
    if field is not None:
        assert reply["detail"]["field"] == field
    still_works(ws, scene)


def test_an_unknown_request_is_an_error_naming_it(
    ws: WebSocketTestSession, scene: KnowledgeBase
) -> None:
    ws.send_json({"publish": {"patterns": AT_TABLE}})

    assert "publish" in error(ws, "invalid_argument")["message"]
    still_works(ws, scene)


def test_a_pattern_that_does_not_parse_is_an_error_naming_it(
    ws: WebSocketTestSession, scene: KnowledgeBase
) -> None:
    ws.send_json({"subscribe": {"patterns": ["?x isAt TABLE", "?x isAt"]}})

    reply = error(ws, "parse_error")
    assert reply["detail"]["statement"] == "?x isAt"
    assert reply["detail"]["index"] == 1
    assert "?x isAt" in reply["message"]
    still_works(ws, scene)


def test_subscribing_to_an_unknown_model_is_an_error(
    ws: WebSocketTestSession, scene: KnowledgeBase
) -> None:
    ws.send_json({"subscribe": {"patterns": AT_TABLE, "models": ["NOBODY"]}})

    assert error(ws, "unknown_model")["detail"] == {"model": "NOBODY"}
    still_works(ws, scene)


def test_a_binary_message_is_an_error(ws: WebSocketTestSession, scene: KnowledgeBase) -> None:
    ws.send_bytes(json.dumps({"subscribe": {"patterns": AT_TABLE}}).encode())

    error(ws, "invalid_argument")
    still_works(ws, scene)


def test_a_message_over_the_limit_is_too_large(
    ws: WebSocketTestSession, scene: KnowledgeBase
) -> None:
    ws.send_text(padded({"subscribe": {"patterns": AT_TABLE}}, LIMIT + 1))

    reply = error(ws, "too_large")
    assert reply["detail"] == {"limit_bytes": LIMIT}
    still_works(ws, scene)


def test_a_message_of_exactly_the_limit_is_accepted(ws: WebSocketTestSession) -> None:
    ws.send_text(padded({"subscribe": {"patterns": AT_TABLE}}, LIMIT))

    assert "subscribed" in ws.receive_json()


def test_the_limit_counts_bytes_not_characters(ws: WebSocketTestSession) -> None:
    text = json.dumps(
        {"subscribe": {"patterns": [f'?x rdfs:label "{"é" * 600}"']}}, ensure_ascii=False
    )
    assert len(text) < LIMIT < len(text.encode())

    ws.send_text(text)

    error(ws, "too_large")


def padded(message: dict[str, Any], size: int) -> str:
    """``message`` as JSON of exactly ``size`` bytes (trailing whitespace)."""
    text = json.dumps(message)
    assert len(text) <= size
    return text + " " * (size - len(text))


# --- closing --------------------------------------------------------------------------------------


def test_closing_the_socket_drops_its_subscriptions(
    client: TestClient, scene: KnowledgeBase
) -> None:
    with client.websocket_connect("/events") as first:
        subscribe(first, AT_TABLE)
        subscribe(first, ["?x isIn PINK_TRASHBIN"], models=["all"])

    scene.add(["W_BOX isOn TABLE", "W_BOX isIn PINK_TRASHBIN"])  # nobody to tell: no error
    with client.websocket_connect("/events") as second:
        mine = subscribe(second, AT_TABLE)
        # the knowledge base has no public listing of subscriptions: ask its event bus
        assert [s.id for s in scene._bus.subscriptions()] == [mine]
        scene.add(["B_BOX isOn TABLE"])
        assert event(second)["event"] == mine
    assert scene._bus.subscriptions() == []


def test_two_sockets_get_only_their_own_events(client: TestClient, scene: KnowledgeBase) -> None:
    with (
        client.websocket_connect("/events") as one,
        client.websocket_connect("/events") as two,
    ):
        first = subscribe(one, AT_TABLE)
        second = subscribe(two, ["?x isIn PINK_TRASHBIN"])

        scene.add(["W_BOX isIn PINK_TRASHBIN"])
        scene.add(["B_BOX isOn TABLE"])

        assert event(one)["event"] == first  # not `second`'s W_BOX, which came first
        assert event(two)["event"] == second


# --- the token ------------------------------------------------------------------------------------

TOKEN = "t0k"


class TestWithAToken:
    @pytest.fixture
    def server_settings(self) -> ServerSettings:
        return ServerSettings(memory=True, token=TOKEN)

    @pytest.mark.parametrize(
        "headers",
        [{}, {"Authorization": "Bearer wrong"}, {"Authorization": TOKEN}],
        ids=["none", "wrong", "not-bearer"],
    )
    def test_a_socket_without_the_token_is_refused(
        self, client: TestClient, headers: dict[str, str]
    ) -> None:
        with (
            pytest.raises(WebSocketDenialResponse) as refused,
            client.websocket_connect("/events", headers=headers),
        ):
            pass  # pragma: no cover - refused before

        assert refused.value.status_code == 401
        body = refused.value.json()
        assert set(body) == {"error", "message", "detail"}
        assert body["error"] == "unauthorized"

    def test_a_socket_with_the_token_works(self, client: TestClient, scene: KnowledgeBase) -> None:
        with client.websocket_connect(
            "/events", headers={"Authorization": f"Bearer {TOKEN}"}
        ) as ws:
            still_works(ws, scene)

    def test_a_real_socket_without_the_token_is_refused_with_401(
        self, live_server: LiveServer
    ) -> None:
        with pytest.raises(InvalidStatus) as refused:
            connect(ws_url(live_server), open_timeout=5)

        assert refused.value.response.status_code == 401

    def test_a_real_socket_with_the_token_works(
        self, live_server: LiveServer, scene: KnowledgeBase
    ) -> None:
        headers = {"Authorization": f"Bearer {TOKEN}"}
        with connect(ws_url(live_server), open_timeout=5, additional_headers=headers) as ws:
            subscription = real_subscribe(ws, AT_TABLE)
            result = httpx.post(
                f"{live_server.url}/models/myself/statements",
                json={"add": ["W_BOX isOn TABLE"]},
                headers=headers,
                timeout=5,
            )

            assert result.status_code == 200, result.text
            assert real_receive(ws)["event"] == subscription


# --- over a real socket ---------------------------------------------------------------------------


def ws_url(server: LiveServer) -> str:
    return f"ws://127.0.0.1:{server.port}/events"


def real_receive(ws: ClientConnection) -> dict[str, Any]:
    message = ws.recv(timeout=5)
    assert isinstance(message, str), message
    parsed: dict[str, Any] = json.loads(message)
    return parsed


def real_subscribe(ws: ClientConnection, patterns: list[str], **options: Any) -> str:
    ws.send(json.dumps({"subscribe": {"patterns": patterns, **options}}))
    reply = real_receive(ws)
    assert "subscribed" in reply, reply
    subscription: str = reply["subscribed"]
    return subscription


def test_over_a_real_socket_a_change_over_http_fires_the_event(
    live_server: LiveServer, scene: KnowledgeBase
) -> None:
    with connect(ws_url(live_server), open_timeout=5) as ws:
        subscription = real_subscribe(ws, AT_TABLE)

        response = httpx.post(
            f"{live_server.url}/models/myself/statements",
            json={"add": ["W_BOX isOn TABLE"]},
            timeout=5,
        )
        assert response.status_code == 200, response.text

        assert real_receive(ws) == {
            "event": subscription,
            "model": "myself",
            "revision": response.json()["revision"],
            "trigger": "new_matches",
            "bindings": [{"x": "W_BOX"}],
        }


def test_over_a_real_socket_a_change_from_another_thread_fires_the_event(
    live_server: LiveServer, scene: KnowledgeBase
) -> None:
    with connect(ws_url(live_server), open_timeout=5) as ws:
        subscription = real_subscribe(ws, AT_TABLE)

        revision = scene.add(["B_BOX isOn TABLE"])  # committed on this thread, not the loop's

        message = real_receive(ws)
        assert (message["event"], message["revision"]) == (subscription, revision.number)


def test_over_a_real_socket_bad_input_is_answered_and_the_socket_stays_open(
    live_server: LiveServer, scene: KnowledgeBase
) -> None:
    with connect(ws_url(live_server), open_timeout=5) as ws:
        ws.send("{")
        assert real_receive(ws)["error"] == "parse_error"
        ws.send(b"{}")
        assert real_receive(ws)["error"] == "invalid_argument"
        ws.send(padded({"subscribe": {"patterns": AT_TABLE}}, LIMIT + 1))
        assert real_receive(ws)["error"] == "too_large"

        subscription = real_subscribe(ws, AT_TABLE)
        scene.add(["W_BOX isOn TABLE"])
        assert real_receive(ws)["event"] == subscription


# --- with uvicorn configured as `oro serve` configures it --------------------------------------


class CliLikeServer(LiveServer):
    """The app on uvicorn with the websocket settings of :func:`api.cli.serve`."""

    def __init__(self, app: FastAPI, settings: ServerSettings) -> None:
        config = uvicorn_config(app, settings.model_copy(update={"port": 0}))
        self.server = uvicorn.Server(config)
        self._thread = threading.Thread(target=self.server.run, daemon=True)


@pytest.fixture
def cli_server(app: FastAPI, server_settings: ServerSettings) -> Iterator[LiveServer]:
    with CliLikeServer(app, server_settings) as server:
        yield server


def test_with_the_cli_config_a_change_fires_the_event(
    cli_server: LiveServer, scene: KnowledgeBase
) -> None:
    with connect(ws_url(cli_server), open_timeout=5) as ws:
        subscription = real_subscribe(ws, AT_TABLE)
        ws.send(padded({"subscribe": {"patterns": ["?x isIn PINK_TRASHBIN"]}}, LIMIT))
        assert "subscribed" in real_receive(ws)  # exactly the limit passes the protocol layer

        result = httpx.post(
            f"{cli_server.url}/models/myself/statements",
            json={"add": ["W_BOX isOn TABLE"]},
            timeout=5,
        )
        assert result.status_code == 200, result.text
        assert real_receive(ws)["event"] == subscription


def test_with_the_cli_config_a_message_a_little_over_the_limit_is_answered(
    cli_server: LiveServer, scene: KnowledgeBase
) -> None:
    with connect(ws_url(cli_server), open_timeout=5) as ws:
        ws.send(padded({"subscribe": {"patterns": AT_TABLE}}, LIMIT + 1))
        assert real_receive(ws)["error"] == "too_large"
        real_subscribe(ws, AT_TABLE)  # the socket is still open


def test_with_the_cli_config_a_message_over_twice_the_limit_closes_the_socket(
    cli_server: LiveServer, scene: KnowledgeBase
) -> None:
    # past twice the limit the protocol layer refuses the frame (close 1009, message too big)
    # before it is read whole
    with connect(ws_url(cli_server), open_timeout=5) as ws:
        ws.send(padded({"subscribe": {"patterns": AT_TABLE}}, 2 * LIMIT + 1))

        with pytest.raises(ConnectionClosed) as closed:
            ws.recv(timeout=5)

    assert closed.value.rcvd is not None
    assert closed.value.rcvd.code == 1009
    assert scene._bus.subscriptions() == []


def test_with_the_cli_config_a_client_asking_for_compression_gets_none(
    cli_server: LiveServer, scene: KnowledgeBase
) -> None:
    # the websockets client asks for permessage-deflate by default
    with connect(ws_url(cli_server), open_timeout=5) as ws:
        assert ws.request is not None
        assert "permessage-deflate" in ws.request.headers["Sec-WebSocket-Extensions"]
        assert ws.protocol.extensions == []
        real_subscribe(ws, AT_TABLE)


class TestCompressionOn:
    @pytest.fixture
    def server_settings(self) -> ServerSettings:
        return ServerSettings(memory=True, ws_compression=True)

    def test_with_ws_compression_a_client_asking_for_it_gets_it(
        self, cli_server: LiveServer, scene: KnowledgeBase
    ) -> None:
        with connect(ws_url(cli_server), open_timeout=5) as ws:
            assert [e.name for e in ws.protocol.extensions] == ["permessage-deflate"]
            real_subscribe(ws, AT_TABLE)


def test_an_event_on_its_way_when_unsubscribing_is_not_sent(
    server_kb: KnowledgeBase, server_settings: ServerSettings
) -> None:
    # the race a socket cannot show deterministically: a commit on another thread hands an
    # event to the loop, and the loop handles the unsubscribe before it puts the event
    loop = asyncio.new_event_loop()
    try:
        hub = EventHub(server_kb, loop, server_settings)
        socket = hub.socket()
        gone, _ = hub.subscribe({"patterns": ["?x rdf:type Box"]}, socket)
        kept, _ = hub.subscribe({"patterns": ["?x rdf:type Box"]}, socket)

        server_kb.add(["W_BOX rdf:type Box"])  # both events handed to the loop, not yet run
        socket.forget(gone)
        server_kb.unsubscribe(gone)
        loop.call_soon(loop.stop)
        loop.run_forever()  # runs what was handed over

        assert [socket.queue.get_nowait()["event"]] == [kept]
        assert socket.queue.empty()
    finally:
        hub.close()
        loop.close()


def test_a_revisions_events_reach_the_loop_in_one_call_and_in_order(
    server_kb: KnowledgeBase, server_settings: ServerSettings
) -> None:
    loop = CountingLoop()
    try:
        hub = EventHub(server_kb, loop, server_settings)
        sockets = [hub.socket() for _ in range(3)]
        subscriptions = [
            hub.subscribe({"patterns": ["?x rdf:type Box"]}, socket)[0] for socket in sockets
        ]
        before = loop.handed

        revision = server_kb.add(["W_BOX rdf:type Box"])

        assert loop.handed == before + 1  # three events, one wake-up of the loop
        loop.call_soon(loop.stop)
        loop.run_forever()
        got = [socket.queue.get_nowait() for socket in sockets]
        assert [(m["event"], m["revision"]) for m in got] == [
            (s, revision.number) for s in subscriptions
        ]
        assert all(socket.queue.empty() for socket in sockets)

        server_kb.add(["W_BOX isOn TABLE"])  # no event: nothing handed over
        assert loop.handed == before + 1
    finally:
        hub.close()
        loop.close()


def test_a_commit_after_the_loop_closed_is_not_failed_by_its_events(
    server_kb: KnowledgeBase, server_settings: ServerSettings
) -> None:
    loop = asyncio.new_event_loop()
    hub = EventHub(server_kb, loop, server_settings)
    try:
        hub.subscribe({"patterns": ["?x rdf:type Box"]}, hub.socket())
        loop.close()  # the server's loop is gone, its hub not closed yet

        revision = server_kb.add(["W_BOX rdf:type Box"])  # committed: the caller is told so

        assert server_kb.revision == revision.number
        assert server_kb.check(["W_BOX rdf:type Box"])
    finally:
        hub.close()


def test_a_socket_failing_on_the_loop_leaves_the_others_their_events(
    server_kb: KnowledgeBase, server_settings: ServerSettings, monkeypatch: pytest.MonkeyPatch
) -> None:
    loop = asyncio.new_event_loop()
    try:
        hub = EventHub(server_kb, loop, server_settings)
        failing, fed = hub.socket(), hub.socket()
        hub.subscribe({"patterns": ["?x rdf:type Box"]}, failing)
        kept, _ = hub.subscribe({"patterns": ["?x rdf:type Box"]}, fed)

        def fail(message: dict[str, Any], one_shot: bool) -> None:
            raise RuntimeError("this socket fails")

        monkeypatch.setattr(failing, "put_event", fail)
        server_kb.add(["W_BOX rdf:type Box"])  # both events handed to the loop in one call
        loop.call_soon(loop.stop)
        loop.run_forever()

        assert fed.queue.get_nowait()["event"] == kept
    finally:
        hub.close()
        loop.close()


# --- input that is not Unicode, or nested too deep: an error reply, and the socket stays open ----


def test_a_lone_surrogate_in_a_pattern_is_an_error_naming_the_field(
    ws: WebSocketTestSession, scene: KnowledgeBase
) -> None:
    working = subscribe(ws, AT_TABLE)

    ws.send_text('{"subscribe": {"patterns": ["?x isAt TABLE", "?x rdfs:label \\"\\ud800\\""]}}')

    reply = error(ws, "invalid_argument")
    assert reply["detail"]["field"] == "subscribe.patterns[1]"
    assert "surrogate" in reply["message"]
    revision = scene.add(["W_BOX isOn TABLE"])  # the socket's other subscription is still fed
    assert event(ws) == {
        "event": working,
        "model": "myself",
        "revision": revision.number,
        "trigger": "new_matches",
        "bindings": [{"x": "W_BOX"}],
    }
    still_works(ws, scene)


@pytest.mark.parametrize(
    ("text", "field"),
    [
        (
            '{"subscribe": {"patterns": ["?x isAt TABLE"], "models": ["\\udfff"]}}',
            "subscribe.models[0]",
        ),
        ('{"subscribe": {"patterns": ["?x isAt TABLE"], "\\ud800": 1}}', "subscribe.\\ud800"),
        ('{"unsubscribe": "\\ud83d"}', "unsubscribe"),
        ('"\\ud800"', ""),
    ],
)
def test_a_lone_surrogate_anywhere_is_answered_with_an_error_that_can_be_sent(
    ws: WebSocketTestSession, scene: KnowledgeBase, text: str, field: str
) -> None:
    ws.send_text(text)

    reply = error(ws, "invalid_argument")
    assert reply["detail"]["field"] == field
    json.dumps(reply, ensure_ascii=False).encode()  # no lone surrogate in what came back
    still_works(ws, scene)


def test_a_surrogate_pair_is_text_and_accepted(ws: WebSocketTestSession) -> None:
    ws.send_text('{"subscribe": {"patterns": ["?x rdfs:label \\"\\ud83d\\ude00\\""]}}')

    assert "subscribed" in ws.receive_json()


def test_an_error_that_would_echo_a_lone_surrogate_is_written_as_utf8() -> None:
    reply = {"error": "parse_error", "message": "cannot parse '\ud800'", "detail": {"s": "\udfff"}}

    text = encode(reply)

    text.encode("utf-8")  # valid UTF-8
    assert json.loads(text) == {
        "error": "parse_error",
        "message": "cannot parse '\\ud800'",
        "detail": {"s": "\\udfff"},
    }
    assert (
        encode({"event": "x", "bindings": [{"x": "é😀"}]})
        == '{"event":"x","bindings":[{"x":"é😀"}]}'
    )


class TestDeepMessages:
    """With the server's own limits (a message nested 1,000 deep fits its size limit)."""

    @pytest.fixture
    def server_settings(self) -> ServerSettings:
        return ServerSettings(memory=True)

    @pytest.mark.parametrize("depth", [ServerSettings().max_json_depth + 1, 1_000, 100_000])
    def test_a_message_nested_too_deep_is_an_error_naming_the_limit(
        self, ws: WebSocketTestSession, scene: KnowledgeBase, depth: int
    ) -> None:
        limit = ServerSettings().max_json_depth
        working = subscribe(ws, AT_TABLE)

        ws.send_text("[" * depth + "]" * depth)

        reply = error(ws, "json_too_deep")
        assert reply["detail"] == {"max_json_depth": limit}
        assert str(limit) in reply["message"]
        scene.add(["W_BOX isOn TABLE"])
        assert event(ws)["event"] == working
        still_works(ws, scene)

    def test_a_message_nested_to_the_limit_is_read(self, ws: WebSocketTestSession) -> None:
        limit = ServerSettings().max_json_depth
        inner = "[" * (limit - 2) + "]" * (limit - 2)  # in {"subscribe": {"patterns": ...}}

        ws.send_text('{"subscribe": {"patterns": ' + inner + "}}")

        assert error(ws, "invalid_argument")["detail"]["field"] == "patterns"

    def test_brackets_inside_strings_do_not_count(self, ws: WebSocketTestSession) -> None:
        label = "[{" * 500 + "}]" * 10
        note = '\\"' + "[" * 500  # an escaped quote does not end the string
        ws.send_text(
            '{"subscribe": {"patterns": ["?x rdfs:label \\"' + label + '\\""], '
            f'"note": "{note}"}}}}'
        )

        assert "subscribed" in ws.receive_json()

    def test_over_a_real_socket_deep_and_non_unicode_messages_are_answered(
        self, live_server: LiveServer, scene: KnowledgeBase
    ) -> None:
        with connect(ws_url(live_server), open_timeout=5) as ws:
            working = real_subscribe(ws, AT_TABLE)
            ws.send("[" * 1_000 + "]" * 1_000)
            assert real_receive(ws)["error"] == "json_too_deep"
            ws.send('{"subscribe": {"patterns": ["?x rdfs:label \\"\\ud800\\""]}}')
            assert real_receive(ws)["error"] == "invalid_argument"

            scene.add(["W_BOX isOn TABLE"])
            assert real_receive(ws)["event"] == working


def test_over_a_real_socket_a_text_frame_that_is_not_utf8_closes_with_1007(
    live_server: LiveServer, scene: KnowledgeBase
) -> None:
    with connect(ws_url(live_server), open_timeout=5) as ws:
        real_subscribe(ws, AT_TABLE)
        ws.send(b'{"unsubscribe": "\xff\xfe"}', text=True)

        with pytest.raises(ConnectionClosed) as closed:
            ws.recv(timeout=5)

    assert closed.value.rcvd is not None
    assert closed.value.rcvd.code == 1007


# --- caps on subscriptions -----------------------------------------------------------------------

PER_SOCKET = 3
PER_SERVER = 5


class TestSubscriptionCaps:
    @pytest.fixture
    def server_settings(self) -> ServerSettings:
        return ServerSettings(
            memory=True,
            max_ws_subscriptions_per_socket=PER_SOCKET,
            max_ws_subscriptions=PER_SERVER,
        )

    def test_one_subscription_past_the_socket_cap_is_an_error_naming_it(
        self, ws: WebSocketTestSession, scene: KnowledgeBase
    ) -> None:
        held = [subscribe(ws, AT_TABLE) for _ in range(PER_SOCKET)]

        ws.send_json({"subscribe": {"patterns": ["?x isIn PINK_TRASHBIN"]}})

        reply = error(ws, "too_many_subscriptions")
        assert reply["detail"] == {"field": "subscribe", "limit": PER_SOCKET, "scope": "socket"}
        assert "max_ws_subscriptions_per_socket" in reply["message"]
        assert str(PER_SOCKET) in reply["message"]
        scene.add(["W_BOX isOn TABLE"])  # the socket's subscriptions are still fed
        assert [event(ws)["event"] for _ in held] == held

    def test_unsubscribing_makes_room_again(
        self, ws: WebSocketTestSession, scene: KnowledgeBase
    ) -> None:
        held = [subscribe(ws, AT_TABLE) for _ in range(PER_SOCKET)]
        unsubscribe(ws, held[0])

        still_works(ws, scene)

    def test_a_one_shot_that_fired_makes_room_again(
        self, ws: WebSocketTestSession, scene: KnowledgeBase
    ) -> None:
        once = subscribe(ws, AT_TABLE, one_shot=True)
        for _ in range(PER_SOCKET - 1):
            subscribe(ws, ["?x isIn PINK_TRASHBIN"])
        scene.add(["W_BOX isOn TABLE"])
        assert event(ws)["event"] == once

        subscribe(ws, AT_TABLE)

    def test_the_server_cap_counts_every_socket_and_a_closed_one_frees_its_share(
        self, client: TestClient, ws: WebSocketTestSession, scene: KnowledgeBase
    ) -> None:
        with client.websocket_connect("/events") as other:
            for _ in range(PER_SOCKET):
                subscribe(other, AT_TABLE)
            for _ in range(PER_SERVER - PER_SOCKET):
                subscribe(ws, AT_TABLE)

            ws.send_json({"subscribe": {"patterns": AT_TABLE}})
            reply = error(ws, "too_many_subscriptions")
            assert reply["detail"] == {"field": "subscribe", "limit": PER_SERVER, "scope": "server"}
            assert "max_ws_subscriptions" in reply["message"]

        subscribe(ws, AT_TABLE)  # `other` closed: its subscriptions no longer count


# --- a reader that falls behind ------------------------------------------------------------------

QUEUED = 4


def test_an_event_that_finds_the_queue_full_closes_that_socket_only(
    server_kb: KnowledgeBase,
) -> None:
    # the loop is run by hand: the events of one commit are all handed over before it runs
    settings = ServerSettings(memory=True, max_ws_queued_messages=QUEUED)
    loop = asyncio.new_event_loop()
    try:
        hub = EventHub(server_kb, loop, settings)
        slow, other = hub.socket(), hub.socket()
        for _ in range(QUEUED + 1):
            hub.subscribe({"patterns": ["?x rdf:type Box"]}, slow)
        theirs, _ = hub.subscribe({"patterns": ["?x rdf:type Box"]}, other)

        server_kb.add(["W_BOX rdf:type Box"])  # QUEUED + 1 events for `slow`, one for `other`
        loop.call_soon(loop.stop)
        loop.run_forever()

        assert slow.close_reason == (1008, f"send queue over {QUEUED} messages")
        assert slow.live == set()
        assert [s.id for s in server_kb._bus.subscriptions()] == [theirs]
        assert hub.count == 1
        assert other.queue.get_nowait()["event"] == theirs
        server_kb.add(["B_BOX rdf:type Box"])  # `slow` gets no more
        loop.call_soon(loop.stop)
        loop.run_forever()
        assert slow.queue.qsize() == QUEUED
        assert other.queue.get_nowait()["event"] == theirs
    finally:
        hub.close()
        loop.close()


class TestASlowReader:
    @pytest.fixture
    def server_settings(self) -> ServerSettings:
        return ServerSettings(memory=True, max_ws_queued_messages=QUEUED)

    def test_a_reader_that_never_reads_is_closed_with_1008_and_others_keep_their_events(
        self, live_server: LiveServer, scene: KnowledgeBase
    ) -> None:
        subscriptions = 20
        with RawSocket(live_server.port) as slow:
            for _ in range(subscriptions):
                slow.send_text(json.dumps({"subscribe": {"patterns": AT_TABLE}}))
            for _ in range(subscriptions):  # subscribed: from here on, it reads nothing
                assert "subscribed" in json.loads(slow.read_text())
            with connect(ws_url(live_server), open_timeout=5) as other:
                mine = real_subscribe(other, AT_TABLE)
                dropped = False
                for r in range(100):  # until the slow socket's buffers and queue are full
                    revision = scene.add([f"OBJ_{r}_{i} isOn TABLE" for i in range(100)])
                    message = real_receive(other)  # the other socket gets every event, at once
                    assert (message["event"], message["revision"]) == (mine, revision.number)
                    if len(scene._bus.subscriptions()) == 1:
                        dropped = True
                        break

                assert dropped, "the slow socket was never closed"
            code, reason = slow.read_until_close()

        assert (code, reason) == (1008, f"send queue over {QUEUED} messages")


class RawSocket:
    """A websocket client by hand, over a socket with a tiny receive buffer, that reads only
    when told to: a reader that has fallen behind."""

    def __init__(self, port: int) -> None:
        self.sock = socket.socket()
        self.sock.setsockopt(socket.SOL_SOCKET, socket.SO_RCVBUF, 4096)
        self.sock.settimeout(10)
        self.sock.connect(("127.0.0.1", port))
        key = base64.b64encode(os.urandom(16)).decode()
        self.sock.sendall(
            (
                "GET /events HTTP/1.1\r\nHost: 127.0.0.1\r\nUpgrade: websocket\r\n"
                f"Connection: Upgrade\r\nSec-WebSocket-Key: {key}\r\n"
                "Sec-WebSocket-Version: 13\r\n\r\n"
            ).encode()
        )
        head = b""
        while b"\r\n\r\n" not in head:
            head += self.sock.recv(1)
        assert b" 101 " in head.split(b"\r\n")[0], head
        self.buffer = head.split(b"\r\n\r\n", 1)[1]

    def send_text(self, text: str) -> None:
        payload = text.encode()
        mask = os.urandom(4)
        size = len(payload)
        length = bytes([0x80 | size]) if size < 126 else bytes([0x80 | 126]) + size.to_bytes(2)
        masked = bytes(b ^ mask[i % 4] for i, b in enumerate(payload))
        self.sock.sendall(bytes([0x81]) + length + mask + masked)

    def _read(self, size: int) -> bytes:
        while len(self.buffer) < size:
            chunk = self.sock.recv(65536)
            assert chunk, "the server closed the connection without a close frame"
            self.buffer += chunk
        data, self.buffer = self.buffer[:size], self.buffer[size:]
        return data

    def _frame(self) -> tuple[int, bytes]:
        """The server's next frame (unmasked, unfragmented): its opcode and payload."""
        first, second = self._read(2)
        size = second & 0x7F
        if size == 126:
            size = int.from_bytes(self._read(2))
        elif size == 127:
            size = int.from_bytes(self._read(8))
        return first & 0x0F, self._read(size)

    def read_text(self) -> str:
        opcode, payload = self._frame()
        assert opcode == 0x1, (opcode, payload)
        return payload.decode()

    def read_until_close(self) -> tuple[int, str]:
        """Read the server's frames up to its close frame: its code and reason."""
        while True:
            opcode, payload = self._frame()
            if opcode == 0x8:
                return int.from_bytes(payload[:2]), payload[2:].decode()

    def __enter__(self) -> RawSocket:
        return self

    def __exit__(self, *exc: object) -> None:
        self.sock.close()


# --- a failure of the server's own: a close frame, never a silent socket ----------------------


def test_a_failure_while_answering_closes_the_socket_with_1011(
    live_server: LiveServer, scene: KnowledgeBase, monkeypatch: pytest.MonkeyPatch
) -> None:
    def broken(*args: Any) -> tuple[str, list[str]]:
        raise RuntimeError("a bug")

    with connect(ws_url(live_server), open_timeout=5) as ws:
        real_subscribe(ws, AT_TABLE)
        monkeypatch.setattr(EventHub, "subscribe", broken)
        ws.send(json.dumps({"subscribe": {"patterns": AT_TABLE}}))

        with pytest.raises(ConnectionClosed) as closed:
            ws.recv(timeout=5)

    assert closed.value.rcvd is not None
    assert closed.value.rcvd.code == 1011
    assert scene._bus.subscriptions() == []


def test_a_failure_while_writing_closes_the_socket_with_1011(
    live_server: LiveServer, scene: KnowledgeBase, monkeypatch: pytest.MonkeyPatch
) -> None:
    def broken(message: dict[str, Any]) -> str:
        raise RuntimeError("a bug")

    with connect(ws_url(live_server), open_timeout=5) as ws:
        real_subscribe(ws, AT_TABLE)
        monkeypatch.setattr(websockets_module, "encode", broken)
        scene.add(["W_BOX isOn TABLE"])

        with pytest.raises(ConnectionClosed) as closed:
            ws.recv(timeout=5)

    assert closed.value.rcvd is not None
    assert closed.value.rcvd.code == 1011
    assert scene._bus.subscriptions() == []


# --- fan-out: many readers that keep up are all served, none closed by the queue bound --------


def test_over_real_sockets_every_subscriber_gets_every_event_in_order(
    live_server: LiveServer, scene: KnowledgeBase
) -> None:
    subscribers, revisions = 50, 20
    with contextlib.ExitStack() as stack:
        sockets = [
            stack.enter_context(connect(ws_url(live_server), open_timeout=5))
            for _ in range(subscribers)
        ]
        ids = [real_subscribe(ws, AT_TABLE) for ws in sockets]
        with httpx.Client(base_url=live_server.url, timeout=5) as http:
            numbers = [
                http.post(
                    "/models/myself/statements", json={"add": [f"OBJ_{r} isOn TABLE"]}
                ).json()["revision"]
                for r in range(revisions)
            ]

        for ws, subscription in zip(sockets, ids, strict=True):
            got = [real_receive(ws) for _ in range(revisions)]
            assert [(m["event"], m["revision"]) for m in got] == [
                (subscription, n) for n in numbers
            ]
            assert [m["bindings"] for m in got] == [[{"x": f"OBJ_{r}"}] for r in range(revisions)]
