"""Chains of agents over the wire: listed with their chain, named unescaped in paths and SPARQL
endpoints, refused with the chain named."""

from __future__ import annotations

from fastapi.testclient import TestClient

from tests.api.rest import add, error, ok

SELECT = "SELECT ?x WHERE { ?x <http://kb.openrobots.org#isOn> <http://kb.openrobots.org#TABLE> }"


def test_a_chain_is_listed_with_its_chain_and_answers_its_sparql(client: TestClient) -> None:
    add(client, ["PATRICK rdf:type Human", "BOB rdf:type Human"])
    assert ok(client.put("/models/PATRICK~BOB"), 201) == {"model": "PATRICK~BOB", "created": True}
    add(client, ["W_BOX isOn TABLE"], model="PATRICK~BOB")

    listed = ok(client.get("/models"))
    assert listed["models"] == ["myself", "BOB", "PATRICK", "PATRICK~BOB"]
    assert listed["chains"] == {
        "myself": [],
        "BOB": ["BOB"],
        "PATRICK": ["PATRICK"],
        "PATRICK~BOB": ["PATRICK", "BOB"],
    }
    answer = ok(client.get("/models/PATRICK~BOB/sparql", params={"query": SELECT}))
    assert [b["x"]["value"] for b in answer["results"]["bindings"]] == [
        "http://kb.openrobots.org#W_BOX"
    ]
    empty = ok(client.get("/models/PATRICK/sparql", params={"query": SELECT}))
    assert empty["results"]["bindings"] == []


def test_a_chain_deeper_than_the_setting_is_refused_naming_it(client: TestClient) -> None:
    add(client, ["PATRICK rdf:type Human", "BOB rdf:type Human"])

    body = error(client.put("/models/PATRICK~BOB~PATRICK"), 400, "invalid_model_name")
    assert "PATRICK~BOB~PATRICK" in body["message"] and "2 deep at most" in body["message"]
    assert body["detail"]["chain"] == ["PATRICK", "BOB", "PATRICK"]
    body = error(client.put("/models/BOB~BOB"), 400, "invalid_model_name")
    assert "BOB~BOB" in body["message"] and "twice in a row" in body["message"]
    body = error(client.get("/models/PATRICK~NOBODY/facts"), 404, "unknown_model")
    assert "PATRICK~NOBODY" in body["message"] and body["detail"]["agent"] == "NOBODY"
    assert ok(client.get("/models"))["models"] == ["myself", "BOB", "PATRICK"]
