"""safeAdd over HTTP: ``refuse_inconsistent`` on a change refuses (409, nothing changed) what
would make a model inconsistent, naming each rule and the clashing statements, the datatype
rules' included."""

from __future__ import annotations

from fastapi.testclient import TestClient

from tests.api.rest import add, error, find, holds, ok


def test_a_value_out_of_its_datatype_range_is_refused_with_the_rule(client: TestClient) -> None:
    add(client, ["hasAge rdfs:range xsd:nonNegativeInteger"])
    response = client.post(
        "/models/myself/statements",
        json={"add": ["bob hasAge -1", "bob rdf:type Human"], "refuse_inconsistent": True},
    )
    body = error(response, 409, "inconsistent")
    (clash,) = body["detail"]["inconsistencies"]
    assert clash["rule"] == "dt-not-type"
    assert clash["statements"] == ["bob hasAge -1", "hasAge rdfs:range xsd:nonNegativeInteger"]
    assert "dt-not-type" in body["message"] and "bob hasAge -1" in body["message"]
    assert not holds(client, ["bob rdf:type Human"])  # nothing of the change was made
    assert find(client, ["bob ?p ?o"]) == []

    add(client, ["bob hasAge 7"], refuse_inconsistent=True)
    assert holds(client, ["bob hasAge 7"])


def test_the_same_change_on_revisions_names_the_model(client: TestClient) -> None:
    add(client, ["Human owl:disjointWith Table"])
    ok(client.put("/models/PATRICK"), 201)
    response = client.post(
        "/revisions",
        json={
            "changes": {
                "myself": {"add": ["t rdf:type Table"]},
                "PATRICK": {"add": ["t rdf:type Human", "t rdf:type Table"]},
            },
            "refuse_inconsistent": True,
        },
    )
    body = error(response, 409, "inconsistent")
    assert body["detail"]["model"] == "PATRICK"
    assert {c["rule"] for c in body["detail"]["inconsistencies"]} == {"cax-dw"}
    assert not holds(client, ["t rdf:type Table"])


def test_an_unchecked_datatype_clash_is_kept_and_reported(client: TestClient) -> None:
    add(client, ["hasAge rdfs:range xsd:nonNegativeInteger", "bob hasAge -1"])
    report = ok(client.get("/models/myself/consistency"))
    assert report["consistent"] is False
    assert [c["rule"] for c in report["inconsistencies"]] == ["dt-not-type"]
    assert report["inconsistencies"][0]["statements"][0] == "bob hasAge -1"
