"""``GET /models/{model}/state``: a model's facts, asserted and inferred apart, now or then."""

from __future__ import annotations

from fastapi.testclient import TestClient

from tests.api.rest import add, change, error, ok


def test_the_state_tells_asserted_from_inferred(client: TestClient) -> None:
    revision = add(client, ["W_BOX rdf:type Box", "W_BOX isOn TABLE"])["revision"]

    state = ok(client.get("/models/myself/state"))

    assert state["model"] == "myself"
    assert state["time"] is None
    assert state["revision"] == revision
    assert {"W_BOX rdf:type Box", "W_BOX isOn TABLE"} <= set(state["asserted"])
    assert {"W_BOX rdf:type Container", "W_BOX isAt TABLE"} <= set(state["inferred"])
    assert not set(state["asserted"]) & set(state["inferred"])
    assert state["inferred"] == sorted(state["inferred"])


def test_the_state_at_a_past_time_is_what_held_then(client: TestClient) -> None:
    then = add(client, ["W_BOX rdf:type Box", "W_BOX isOn TABLE"])
    change(client, remove=["W_BOX isOn TABLE"], add=["W_BOX isIn PINK_TRASHBIN"])
    entries = ok(client.get("/models/myself/history"))["entries"]
    at = next(e["time"] for e in entries if e["revision"] == then["revision"])
    time = entries[-1]["time"]

    past = ok(client.get("/models/myself/state", params={"time": at}))
    now = ok(client.get("/models/myself/state", params={"time": time}))

    assert past["revision"] == then["revision"]
    assert "W_BOX isOn TABLE" in past["asserted"]
    assert "W_BOX isAt TABLE" in past["inferred"]
    assert "W_BOX isIn PINK_TRASHBIN" not in past["asserted"]
    assert "W_BOX isIn PINK_TRASHBIN" in now["asserted"]
    assert "W_BOX isAt TABLE" not in now["inferred"]


def test_the_state_of_an_unknown_model_is_404(client: TestClient) -> None:
    error(client.get("/models/NOBODY/state"), 404, "unknown_model")
    error(client.get("/models/NOBODY/state", params={"time": 1.0}), 404, "unknown_model")


def test_a_time_that_is_no_number_is_422(client: TestClient) -> None:
    assert client.get("/models/myself/state", params={"time": "nan"}).status_code == 422
