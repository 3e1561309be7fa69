"""``WS /revisions``: every committed revision as it commits, removals and inferences included."""

from __future__ import annotations

import asyncio

import pytest
from fastapi.testclient import TestClient
from starlette.websockets import WebSocketDisconnect

from api.revision_feed import _Reader
from api.send_queue import OVERFLOW
from oro_server.kb import KnowledgeBase
from oro_server.types import Revision
from tests.api.rest import add, change


def test_the_first_message_is_the_last_revision(client: TestClient) -> None:
    revision = add(client, ["W_BOX rdf:type Box"])["revision"]

    with client.websocket_connect("/revisions") as socket:
        assert socket.receive_json() == {"revision": revision}


def test_each_revision_comes_with_its_changes(client: TestClient) -> None:
    add(client, ["W_BOX rdf:type Box", "W_BOX isOn TABLE"])
    with client.websocket_connect("/revisions") as socket:
        socket.receive_json()
        revision = change(client, remove=["W_BOX isOn TABLE"])["revision"]

        message = socket.receive_json()

    assert message["revision"] == revision
    assert message["changes"] == {
        "myself": {
            "added": [],
            "removed": ["W_BOX isOn TABLE"],
            "inferred_added": [],
            "inferred_removed": ["TABLE isUnder W_BOX", "W_BOX isAt TABLE"],
        }
    }


def test_models_filters_what_is_sent(client: TestClient) -> None:
    add(client, ["PATRICK rdf:type Human"])
    with client.websocket_connect("/revisions?models=PATRICK") as socket:
        socket.receive_json()
        add(client, ["CUP rdf:type Box"])  # the robot's model only: not sent
        revision = add(client, ["CUP isOn TABLE"], model="PATRICK")["revision"]

        message = socket.receive_json()

    assert message["revision"] == revision
    assert set(message["changes"]) == {"PATRICK"}


def test_a_bad_model_name_closes_the_socket_naming_it(client: TestClient) -> None:
    with (
        client.websocket_connect("/revisions?models=PATRICK,%2A") as socket,
        pytest.raises(WebSocketDisconnect) as closed,
    ):
        socket.receive_json()
    assert closed.value.code == 1008
    assert "'*'" in closed.value.reason


def test_a_message_from_the_client_is_an_error_and_the_socket_stays(client: TestClient) -> None:
    with client.websocket_connect("/revisions") as socket:
        socket.receive_json()
        socket.send_text("{}")
        assert socket.receive_json()["error"] == "invalid_argument"
        revision = add(client, ["W_BOX rdf:type Box"])["revision"]
        assert socket.receive_json()["revision"] == revision


def test_a_reader_that_falls_behind_gets_the_close_after_its_queue(
    server_kb: KnowledgeBase,
) -> None:
    revisions: list[Revision] = []
    server_kb.add_revision_listener(revisions.append)
    for name in ("A", "B", "C", "D"):
        server_kb.add([f"{name} rdf:type Box"])
    loop = asyncio.new_event_loop()
    try:
        reader = _Reader(loop, None, limit=2)
        for revision in revisions:
            reader._put(revision)  # what the loop runs for each, in order
    finally:
        loop.close()

    queued = [reader.queue.get_nowait() for _ in range(reader.queue.qsize())]
    assert [m["revision"] for m in queued[:2]] == [r.number for r in revisions[:2]]
    assert queued[2] is OVERFLOW  # the sender closes with 1008 there; nothing after it
    assert len(queued) == 3
