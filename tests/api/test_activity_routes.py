"""``/activity``: what the robot's programs say and do, appended over REST, read over REST and
live over the websocket; bad entries refused naming the field; the token where there is one."""

from __future__ import annotations

from typing import Any

from fastapi.testclient import TestClient

from api.app import create_app
from api.send_queue import OVERFLOW, SendQueue
from api.settings import ServerSettings
from tests.api.rest import error, ok

SAID = {"kind": "said", "who": "BOB", "to": "ROBOT", "text": "Where is the white box?"}
PLAN = {"kind": "plan", "text": "1. ROBOT pick W_BOX\n2. ROBOT throw W_BOX in PINK_TRASHBIN"}


def post(client: TestClient, *entries: dict[str, Any]) -> dict[str, Any]:
    answer: dict[str, Any] = ok(client.post("/activity", json={"entries": list(entries)}))
    return answer


def test_entries_are_numbered_in_order_and_read_after_a_number(client: TestClient) -> None:
    first = post(client, SAID, PLAN)
    second = post(client, {"kind": "step", "who": "ROBOT", "text": "ROBOT pick W_BOX: done"})

    assert [e["number"] for e in first["entries"]] == [1, 2]
    assert first["entries"][0] | {"time": None} == SAID | {"number": 1, "time": None}
    assert first["entries"][1]["who"] is None  # a plan is nobody's line
    assert second["last"] == 3
    kept = ok(client.get("/activity"))
    assert [e["kind"] for e in kept["entries"]] == ["said", "plan", "step"]
    assert kept["last"] == 3
    after = ok(client.get("/activity", params={"after": 2}))["entries"]
    assert [e["number"] for e in after] == [3]


def test_the_socket_sends_what_is_kept_then_each_post(client: TestClient) -> None:
    post(client, SAID)
    with client.websocket_connect("/activity") as socket:
        kept = socket.receive_json()
        post(client, PLAN)
        new = socket.receive_json()
        socket.send_text("{}")
        refused = socket.receive_json()

    assert [e["text"] for e in kept["entries"]] == [SAID["text"]]
    assert kept["last"] == 1
    assert [e["text"] for e in new["entries"]] == [PLAN["text"]]
    assert new["last"] == 2
    assert refused["error"] == "invalid_argument"


def test_a_bad_entry_is_refused_naming_it_and_nothing_is_kept(client: TestClient) -> None:
    bad_kind = client.post("/activity", json={"entries": [SAID, {"kind": "sang", "text": "la"}]})
    empty = client.post("/activity", json={"entries": [{"kind": "said", "text": ""}]})
    none = client.post("/activity", json={"entries": []})

    assert "body.entries.1.kind" in str(error(bad_kind, 422, "schema"))
    assert "body.entries.0.text" in str(error(empty, 422, "schema"))
    assert "entries" in str(error(none, 422, "schema"))
    assert ok(client.get("/activity")) == {"entries": [], "last": 0}


def test_with_a_token_every_route_needs_it() -> None:
    with TestClient(create_app(ServerSettings(memory=True, token="s3cret"))) as client:
        assert client.get("/activity").status_code == 401
        assert client.post("/activity", json={"entries": [SAID]}).status_code == 401
        given = {"Authorization": "Bearer s3cret"}
        assert client.post("/activity", json={"entries": [SAID]}, headers=given).is_success
        with client.websocket_connect("/activity", headers=given) as socket:
            assert socket.receive_json()["last"] == 1


def test_a_reader_that_falls_behind_gets_the_close_after_its_queue() -> None:
    reader = SendQueue(limit=2)
    for n in range(4):
        reader.put({"last": n})

    queued = [reader.queue.get_nowait() for _ in range(reader.queue.qsize())]
    assert queued[:2] == [{"last": 0}, {"last": 1}]
    assert queued[2] is OVERFLOW  # the sender closes with 1008 there; nothing after it
    assert len(queued) == 3
