"""The SPARQL endpoint by the W3C SPARQL 1.1 Protocol's own test cases (the protocol test
suite's query-* and bad-* cases, on one model's graphs): the three ways of sending a query,
the dataset chosen by ``default-graph-uri`` / ``named-graph-uri``, relative IRIs against the
request's URL, and bad requests answered 400 (or 415) with a message naming what is wrong."""

from __future__ import annotations

from typing import Any

import pytest
import rdflib
from fastapi.testclient import TestClient

from oro_server.kb import KnowledgeBase
from tests.api.rest import error

ORO = "http://kb.openrobots.org#"
URL = "/models/myself/sparql"
ASSERTED = "urn:oro:model/myself"
INFERRED = "urn:oro:model/myself/inferred"
TBOX = "urn:oro:tbox"
#: W_BOX isOn TABLE is asserted; W_BOX isAt TABLE is inferred (isOn ⊑ isAt)
ON = "SELECT ?p WHERE { oro:W_BOX ?p oro:TABLE } ORDER BY ?p"
GRAPHS = "SELECT DISTINCT ?g WHERE { GRAPH ?g { oro:W_BOX ?p oro:TABLE } } ORDER BY ?g"


@pytest.fixture(autouse=True)
def scene(server_kb: KnowledgeBase) -> None:
    server_kb.add(["W_BOX rdf:type Box", "W_BOX isOn TABLE"])


def values(response: Any, var: str) -> list[str]:
    assert response.status_code == 200, response.text
    assert response.headers["content-type"] == "application/sparql-results+json"
    return [b[var]["value"] for b in response.json()["results"]["bindings"] if var in b]


def predicates(response: Any) -> set[str]:
    return {p.removeprefix(ORO) for p in values(response, "p")}


# --- query-get, query-post-form, query-post-direct ----------------------------------------------


def test_the_three_ways_of_sending_a_query_answer_alike(client: TestClient) -> None:
    by_get = client.get(URL, params={"query": ON})
    by_form = client.post(URL, data={"query": ON})
    direct = client.post(URL, content=ON, headers={"Content-Type": "application/sparql-query"})
    assert predicates(by_get) == predicates(by_form) == predicates(direct)
    assert {"isOn", "isAt"} <= predicates(by_get)


# --- the dataset: query-dataset-default-graph(s), -named-graphs, -full ---------------------------


def test_no_dataset_is_every_graph_of_the_model(client: TestClient) -> None:
    assert values(client.get(URL, params={"query": GRAPHS}), "g") == [ASSERTED, INFERRED]


def test_default_graph_uri_selects_the_asserted_facts(client: TestClient) -> None:
    response = client.get(URL, params={"query": ON, "default-graph-uri": ASSERTED})
    assert predicates(response) == {"isOn"}
    response = client.get(URL, params={"query": ON, "default-graph-uri": INFERRED})
    assert "isOn" not in predicates(response) and "isAt" in predicates(response)


def test_default_graph_uri_given_twice_is_their_union(client: TestClient) -> None:
    both = {"query": ON, "default-graph-uri": [ASSERTED, INFERRED]}
    assert {"isOn", "isAt"} <= predicates(client.get(URL, params=both))
    # a default graph only: GRAPH sees no named graph
    alone = client.get(URL, params={"query": GRAPHS, "default-graph-uri": ASSERTED})
    assert values(alone, "g") == []


def test_named_graph_uri_is_what_graph_sees_and_the_default_graph_is_then_empty(
    client: TestClient,
) -> None:
    named = client.get(URL, params={"query": GRAPHS, "named-graph-uri": INFERRED})
    assert values(named, "g") == [INFERRED]
    assert predicates(client.get(URL, params={"query": ON, "named-graph-uri": INFERRED})) == set()


def test_a_full_dataset_in_a_form_post(client: TestClient) -> None:
    """query-dataset-full, posted as a form: the dataset fields go in the form."""
    query = (
        "SELECT ?p ?g WHERE { { oro:W_BOX ?p oro:TABLE } UNION"
        " { GRAPH ?g { oro:W_BOX ?p oro:TABLE } } }"
    )
    form = {"query": query, "default-graph-uri": [ASSERTED], "named-graph-uri": [INFERRED, TBOX]}
    response = client.post(URL, data=form)
    assert predicates(response) >= {"isOn", "isAt"}
    assert set(values(response, "g")) == {INFERRED}  # the T-box has no such triple
    rows = response.json()["results"]["bindings"]
    # isOn is asserted only: it comes from the default graph, never through GRAPH
    assert all("g" not in r for r in rows if r["p"]["value"] == ORO + "isOn")


def test_a_direct_post_takes_the_dataset_from_the_url(client: TestClient) -> None:
    response = client.post(
        f"{URL}?default-graph-uri={ASSERTED}",
        content=ON,
        headers={"Content-Type": "application/sparql-query"},
    )
    assert predicates(response) == {"isOn"}


def test_the_tbox_graph_alone(client: TestClient) -> None:
    query = "ASK { oro:Box rdfs:subClassOf ?c }"
    response = client.get(URL, params={"query": query, "default-graph-uri": TBOX})
    assert response.json()["boolean"] is True
    response = client.get(URL, params={"query": query, "default-graph-uri": ASSERTED})
    assert response.json()["boolean"] is False


# --- relative IRIs: the request's URL is the base ------------------------------------------------


def test_relative_iris_resolve_against_the_request_url(client: TestClient) -> None:
    construct = "CONSTRUCT { <s> <p> <#o> } WHERE {}"
    response = client.get(URL, params={"query": construct}, headers={"Accept": "text/turtle"})
    assert response.status_code == 200, response.text
    graph = rdflib.Graph().parse(data=response.text, format="turtle")
    base = "http://testserver/models/myself/"
    assert set(graph) == {
        (rdflib.URIRef(base + "s"), rdflib.URIRef(base + "p"), rdflib.URIRef(base + "sparql#o"))
    }


def test_a_base_in_the_query_wins(client: TestClient) -> None:
    construct = "BASE <http://example.org/x/> CONSTRUCT { <s> <p> <o> } WHERE {}"
    response = client.post(
        URL,
        content=construct,
        headers={"Content-Type": "application/sparql-query", "Accept": "application/n-triples"},
    )
    assert response.status_code == 200, response.text
    assert response.text.strip() == (
        "<http://example.org/x/s> <http://example.org/x/p> <http://example.org/x/o> ."
    )


def test_a_relative_iri_in_a_pattern_matches_nothing_stored(client: TestClient) -> None:
    assert values(client.get(URL, params={"query": "SELECT ?o WHERE { <W_BOX> ?p ?o }"}), "o") == []


# --- bad requests: bad-query-method, bad-multiple-queries, bad-query-wrong-media-type, ... --------


@pytest.mark.parametrize(
    ("request_args", "status", "words"),
    [
        ({"method": "GET", "params": {}}, 400, "a SPARQL query is needed"),
        ({"method": "GET", "params": [("query", ON), ("query", ON)]}, 400, "one SPARQL query"),
        ({"method": "GET", "params": {"query": "SELECT ?x WHERE { ?x"}}, 400, "line 1"),
        (
            {"method": "POST", "content": ON, "headers": {"Content-Type": "text/plain"}},
            415,
            "text/plain",
        ),
        ({"method": "POST", "content": ON}, 415, "without Content-Type"),
        (
            {"method": "GET", "params": {"query": ON, "default-graph-uri": "urn:nowhere"}},
            400,
            "<urn:nowhere> is not one of the model's graphs",
        ),
        (
            {"method": "GET", "params": {"query": ON, "named-graph-uri": ""}},
            400,
            "named-graph-uri must be a graph IRI",
        ),
        (
            {"method": "POST", "url": f"{URL}?named-graph-uri={ASSERTED}", "data": {"query": ON}},
            400,
            "in the form, not in the URL",
        ),
        (
            {"method": "GET", "params": {"update": "INSERT DATA { <a> <b> <c> }"}},
            400,
            "read-only",
        ),
    ],
)
def test_bad_requests_say_what_is_wrong(
    client: TestClient, request_args: dict[str, Any], status: int, words: str
) -> None:
    args = dict(request_args)
    method = args.pop("method")
    url = args.pop("url", URL)
    response = client.request(method, url, **args)
    assert response.status_code == status, response.text
    assert words in response.json()["message"], response.text


def test_an_unknown_graph_names_the_ones_there_are(client: TestClient) -> None:
    body = error(
        client.get(URL, params={"query": ON, "default-graph-uri": "urn:oro:model/BOB"}),
        400,
        "unknown_graph",
    )
    assert body["detail"]["known"] == [TBOX, "urn:oro:tbox/inferred", ASSERTED, INFERRED]
