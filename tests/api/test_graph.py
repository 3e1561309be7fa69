"""``GET /models/{model}/graph``: a model as RDF, by Accept; asserted facts, inferences on demand,
the T-box only when asked for."""

from __future__ import annotations

from typing import Any

import pytest
import rdflib
from fastapi.testclient import TestClient
from rdflib import RDF, RDFS, URIRef

from api.settings import ServerSettings
from oro_server.kb import KnowledgeBase
from tests.api.rest import SCENE, error

ORO = rdflib.Namespace("http://kb.openrobots.org#")
W_ON_TABLE = (ORO.W_BOX, ORO.isOn, ORO.TABLE)
W_AT_TABLE = (ORO.W_BOX, ORO.isAt, ORO.TABLE)  # inferred: isOn is a sub-property of isAt
B_ON_TABLE = (ORO.B_BOX, ORO.isOn, ORO.TABLE)
BOX_IS_A_CONTAINER = (ORO.Box, RDFS.subClassOf, ORO.Container)  # the T-box


@pytest.fixture
def scene(server_kb: KnowledgeBase) -> KnowledgeBase:
    server_kb.add([*SCENE, "W_BOX isOn TABLE"])
    server_kb.add(["B_BOX isOn TABLE"], models="PATRICK")
    return server_kb


def export(
    client: TestClient, model: str = "myself", accept: str | None = None, **params: str
) -> Any:
    headers = {"Accept": accept} if accept is not None else {}
    return client.get(f"/models/{model}/graph", params=params, headers=headers)


def graph_of(response: Any, fmt: str = "turtle") -> rdflib.Graph:
    assert response.status_code == 200, response.text
    return rdflib.Graph().parse(data=response.content, format=fmt)


@pytest.mark.usefixtures("scene")
def test_turtle_by_default_with_asserted_facts_only(client: TestClient) -> None:
    response = export(client)

    assert response.headers["content-type"].startswith("text/turtle")
    assert response.headers["vary"] == "Accept"
    assert "@prefix oro: <http://kb.openrobots.org#>" in response.text
    graph = graph_of(response)
    assert W_ON_TABLE in graph
    assert (ORO.W_BOX, ORO.hasColor, rdflib.Literal("white")) in graph
    assert (ORO.W_BOX, RDFS.label, rdflib.Literal("white box", lang="en")) in graph
    assert W_AT_TABLE not in graph
    assert (ORO.W_BOX, RDF.type, ORO.Container) not in graph
    assert BOX_IS_A_CONTAINER not in graph


@pytest.mark.usefixtures("scene")
def test_inferred_adds_what_the_reasoner_derives(client: TestClient) -> None:
    graph = graph_of(export(client, inferred="true"))

    assert W_ON_TABLE in graph
    assert W_AT_TABLE in graph
    assert (ORO.W_BOX, RDF.type, ORO.Container) in graph
    assert BOX_IS_A_CONTAINER not in graph
    assert len(graph) > len(graph_of(export(client, inferred="false")))


@pytest.mark.usefixtures("scene")
def test_the_tbox_only_when_asked_for(client: TestClient) -> None:
    asserted = graph_of(export(client, tbox="true"))
    inferred = graph_of(export(client, tbox="true", inferred="true"))

    assert BOX_IS_A_CONTAINER in asserted
    assert W_AT_TABLE not in asserted
    assert W_AT_TABLE in inferred
    assert set(asserted) < set(inferred)


@pytest.mark.usefixtures("scene")
@pytest.mark.parametrize(
    ("accept", "media_type", "fmt"),
    [
        ("text/turtle", "text/turtle", "turtle"),
        ("*/*", "text/turtle", "turtle"),
        ("application/n-triples", "application/n-triples", "nt"),
        ("application/ld+json", "application/ld+json", "json-ld"),
        ("application/json", "application/ld+json", "json-ld"),
        ("application/rdf+xml", "application/rdf+xml", "xml"),
        (
            "text/csv;q=1, application/n-triples;q=0.5, text/turtle;q=0.2",
            "application/n-triples",
            "nt",
        ),
    ],
)
def test_formats_by_accept(client: TestClient, accept: str, media_type: str, fmt: str) -> None:
    response = export(client, accept=accept, inferred="true")

    assert response.headers["content-type"].split(";")[0] == media_type
    graph = graph_of(response, fmt)
    assert W_ON_TABLE in graph
    assert W_AT_TABLE in graph
    assert graph.isomorphic(graph_of(export(client, inferred="true")))


@pytest.mark.usefixtures("scene")
def test_each_model_exports_its_own_beliefs(client: TestClient) -> None:
    mine = graph_of(export(client, inferred="true"))
    patricks = graph_of(export(client, "PATRICK", inferred="true"))

    assert W_AT_TABLE in mine
    assert B_ON_TABLE not in mine
    assert B_ON_TABLE in patricks
    assert W_AT_TABLE not in patricks
    # the robot's id is another name of myself
    assert graph_of(export(client, "ROBOT", inferred="true")).isomorphic(mine)


@pytest.mark.usefixtures("scene")
def test_the_export_is_stable(client: TestClient) -> None:
    assert export(client, inferred="true").content == export(client, inferred="true").content


def test_an_empty_model_is_its_seed(client: TestClient) -> None:
    graph = graph_of(export(client))

    assert set(graph) == {(ORO.myself, rdflib.OWL.sameAs, ORO.ROBOT)}


@pytest.mark.usefixtures("scene")
@pytest.mark.parametrize("accept", ["text/csv", "application/sparql-results+json", "image/*"])
def test_unacceptable_is_406(client: TestClient, accept: str) -> None:
    body = error(export(client, accept=accept), 406, "not_acceptable")

    assert "text/turtle" in body["detail"]["available"]


def test_unknown_model_is_404(client: TestClient) -> None:
    body = error(export(client, "NOBODY"), 404, "unknown_model")

    assert body["detail"]["model"] == "NOBODY"


def test_a_bad_flag_is_422(client: TestClient) -> None:
    error(export(client, inferred="maybe"), 422, "schema")


def test_blank_nodes_survive(client: TestClient, server_kb: KnowledgeBase) -> None:
    server_kb.add(["_:thing rdf:type Box", "_:thing isOn TABLE"])

    graph = graph_of(export(client, accept="application/n-triples"), "nt")

    (thing,) = graph.subjects(ORO.isOn, ORO.TABLE)
    assert isinstance(thing, rdflib.BNode)
    assert (thing, RDF.type, ORO.Box) in graph


class TestToken:
    TOKEN = "s3cret"

    @pytest.fixture
    def server_settings(self) -> ServerSettings:
        return ServerSettings(memory=True, token=self.TOKEN)

    def test_the_token_is_needed(self, client: TestClient) -> None:
        error(export(client), 401, "unauthorized")
        response = client.get(
            "/models/myself/graph", headers={"Authorization": f"Bearer {self.TOKEN}"}
        )
        assert response.status_code == 200, response.text
        assert URIRef(ORO.ROBOT) in set(graph_of(response).objects())
