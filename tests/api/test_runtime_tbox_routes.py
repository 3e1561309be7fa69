"""Schema axioms told to a model over the wire reason as the loaded ontology's do (scm-sco)."""

from __future__ import annotations

from fastapi.testclient import TestClient

from tests.api.rest import add, change, facts, holds, values


def test_a_subclass_chain_told_over_http_is_closed_and_withdrawn(client: TestClient) -> None:
    told = add(client, ["Ball rdfs:subClassOf Toy", "Toy rdfs:subClassOf Thing_made"])

    assert "Ball rdfs:subClassOf Thing_made" in told["changes"]["myself"]["inferred_added"]
    add(client, ["ball1 rdf:type Ball"])
    assert holds(client, ["Ball rdfs:subClassOf Thing_made", "ball1 rdf:type Thing_made"])
    assert values(client, "Ball rdfs:subClassOf ?c", "c") == {"Toy", "Thing_made"}
    assert "Ball rdfs:subClassOf Thing_made" not in facts(client, inferred=False)

    withdrawn = change(client, remove=["Toy rdfs:subClassOf Thing_made"])

    assert "Ball rdfs:subClassOf Thing_made" in withdrawn["changes"]["myself"]["inferred_removed"]
    assert not holds(client, ["Ball rdfs:subClassOf Thing_made"])
    assert not holds(client, ["ball1 rdf:type Thing_made"])
    assert values(client, "ball1 rdf:type ?c", "c") >= {"Ball", "Toy"}
