"""The SPARQL 1.1 Protocol endpoint: forms of request, results by Accept, the dataset being the
model, what it refuses (updates, SERVICE, another model's graphs), its time limit, and standard
clients (SPARQLWrapper, rdflib's SPARQLStore) against a live server."""

from __future__ import annotations

import csv
import http.server
import io
import json
import random
import threading
import xml.etree.ElementTree as ET
from collections.abc import Iterator
from typing import Any, ClassVar

import pyoxigraph
import pytest
import rdflib
from fastapi.testclient import TestClient
from rdflib.plugins.stores.sparqlstore import SPARQLStore
from SPARQLWrapper import JSON, POST, POSTDIRECTLY, TURTLE, XML, SPARQLWrapper

from api.settings import ServerSettings
from oro_server.kb import KnowledgeBase
from oro_server.sparql import query_form, service_position
from tests.api.conftest import LiveServer
from tests.api.rest import SCENE, error, facts

ORO = "http://kb.openrobots.org#"
RDF = "http://www.w3.org/1999/02/22-rdf-syntax-ns#"
XSD = "http://www.w3.org/2001/XMLSchema#"
SR = "{http://www.w3.org/2005/sparql-results#}"
PREFIX = f"PREFIX oro: <{ORO}>\n"
ON_TABLE = PREFIX + "SELECT ?x WHERE { ?x oro:isAt oro:TABLE } ORDER BY ?x"
URL = "/models/myself/sparql"


@pytest.fixture
def scene(server_kb: KnowledgeBase) -> KnowledgeBase:
    """The robot sees the white box on the table; PATRICK believes the black one is."""
    server_kb.add([*SCENE, "W_BOX isOn TABLE", "W_BOX weighs 1.5"])
    server_kb.add(["B_BOX isOn TABLE"], models="PATRICK")
    return server_kb


def get(client: TestClient, query: str, accept: str | None = None, model: str = "myself") -> Any:
    headers = {"Accept": accept} if accept is not None else {}
    return client.get(f"/models/{model}/sparql", params={"query": query}, headers=headers)


def select_json(response: Any) -> list[dict[str, Any]]:
    assert response.status_code == 200, response.text
    assert response.headers["content-type"] == "application/sparql-results+json"
    bindings: list[dict[str, Any]] = response.json()["results"]["bindings"]
    return bindings


def xs(bindings: list[dict[str, Any]], var: str = "x") -> list[str]:
    return [b[var]["value"] for b in bindings]


# --- SELECT results by Accept ------------------------------------------------------------------


@pytest.mark.usefixtures("scene")
@pytest.mark.parametrize(
    "accept", [None, "*/*", "application/sparql-results+json", "application/json"]
)
def test_select_answers_sparql_json_by_default(client: TestClient, accept: str | None) -> None:
    response = get(client, ON_TABLE, accept)

    body = response.json()
    assert body["head"] == {"vars": ["x"]}
    # full IRIs, as the protocol has them; the inferred isAt is there
    assert select_json(response) == [{"x": {"type": "uri", "value": ORO + "W_BOX"}}]
    assert response.headers["vary"] == "Accept"


@pytest.mark.usefixtures("scene")
def test_select_as_xml(client: TestClient) -> None:
    response = get(client, ON_TABLE, "application/sparql-results+xml")

    assert response.status_code == 200, response.text
    assert response.headers["content-type"] == "application/sparql-results+xml"
    root = ET.fromstring(response.content)
    assert [v.get("name") for v in root.iter(f"{SR}variable")] == ["x"]
    assert [u.text for u in root.iter(f"{SR}uri")] == [ORO + "W_BOX"]


@pytest.mark.usefixtures("scene")
def test_select_as_csv_and_tsv(client: TestClient) -> None:
    query = PREFIX + "SELECT ?x ?c WHERE { ?x oro:hasColor ?c } ORDER BY ?x"

    response = get(client, query, "text/csv")
    assert response.status_code == 200, response.text
    assert response.headers["content-type"].startswith("text/csv")
    rows = list(csv.reader(io.StringIO(response.text)))
    assert rows == [["x", "c"], [ORO + "B_BOX", "black"], [ORO + "W_BOX", "white"]]

    response = get(client, query, "text/tab-separated-values")
    assert response.status_code == 200, response.text
    assert response.headers["content-type"].startswith("text/tab-separated-values")
    lines = [line.split("\t") for line in response.text.splitlines()]
    assert lines == [
        ["?x", "?c"],
        [f"<{ORO}B_BOX>", '"black"'],
        [f"<{ORO}W_BOX>", '"white"'],
    ]


@pytest.mark.usefixtures("scene")
@pytest.mark.parametrize(
    ("accept", "media_type"),
    [
        ("application/sparql-results+json;q=0.5, text/csv", "text/csv"),
        ("text/csv;q=0.1, application/sparql-results+xml;q=0.9", "application/sparql-results+xml"),
        ("text/csv, */*", "text/csv"),  # named beats reached by */*
        ("text/*", "text/csv"),
        ("text/tab-separated-values;q=0.8, */*;q=0.1", "text/tab-separated-values"),
        ("application/sparql-results+json;q=0, */*;q=0.5", "application/sparql-results+xml"),
        (
            "text/html,application/xhtml+xml,application/xml;q=0.9,*/*;q=0.8",
            "application/sparql-results+xml",
        ),
        ("garbage", "application/sparql-results+json"),
    ],
)
def test_accept_q_values_are_respected(client: TestClient, accept: str, media_type: str) -> None:
    response = get(client, ON_TABLE, accept)

    assert response.status_code == 200, response.text
    assert response.headers["content-type"].split(";")[0] == media_type


@pytest.mark.usefixtures("scene")
def test_terms_in_solutions_keep_their_kind(client: TestClient) -> None:
    query = PREFIX + (
        "PREFIX rdfs: <http://www.w3.org/2000/01/rdf-schema#>\n"
        "SELECT ?label ?color ?weight ?n ?b ?unbound WHERE {"
        " oro:W_BOX rdfs:label ?label ; oro:hasColor ?color ; oro:weighs ?weight ."
        " BIND(42 AS ?n) BIND(BNODE() AS ?b) OPTIONAL { oro:W_BOX oro:nothing ?unbound } }"
    )

    (row,) = select_json(get(client, query))

    assert row["label"] == {"type": "literal", "value": "white box", "xml:lang": "en"}
    assert row["color"] == {"type": "literal", "value": "white"}
    assert row["weight"]["type"] == "literal"
    assert row["weight"]["datatype"].startswith(XSD)
    assert float(row["weight"]["value"]) == 1.5
    assert row["n"] == {"type": "literal", "value": "42", "datatype": XSD + "integer"}
    assert row["b"]["type"] == "bnode"
    assert "unbound" not in row


@pytest.mark.usefixtures("scene")
def test_default_prefixes_are_declared(client: TestClient) -> None:
    bindings = select_json(get(client, "SELECT ?x WHERE { ?x :isAt oro:TABLE }"))

    assert xs(bindings) == [ORO + "W_BOX"]


# --- ASK, CONSTRUCT, DESCRIBE ------------------------------------------------------------------


@pytest.mark.usefixtures("scene")
def test_ask(client: TestClient) -> None:
    yes = get(client, PREFIX + "ASK { oro:W_BOX oro:isAt oro:TABLE }")
    no = get(client, PREFIX + "ASK { oro:B_BOX oro:isAt oro:TABLE }")

    assert yes.status_code == 200, yes.text
    assert yes.headers["content-type"] == "application/sparql-results+json"
    assert yes.json() == {"head": {}, "boolean": True}
    assert no.json() == {"head": {}, "boolean": False}
    xml = get(
        client, PREFIX + "ASK { oro:W_BOX oro:isAt oro:TABLE }", "application/sparql-results+xml"
    )
    assert ET.fromstring(xml.content).find(f"{SR}boolean").text == "true"  # type: ignore[union-attr]


CONSTRUCT = PREFIX + "CONSTRUCT { ?x oro:isAt ?y } WHERE { ?x oro:isAt ?y }"


def parsed(response: Any, fmt: str) -> rdflib.Graph:
    assert response.status_code == 200, response.text
    return rdflib.Graph().parse(data=response.content, format=fmt)


@pytest.mark.usefixtures("scene")
@pytest.mark.parametrize(
    ("accept", "media_type", "fmt"),
    [
        (None, "text/turtle", "turtle"),
        ("*/*", "text/turtle", "turtle"),
        ("text/turtle", "text/turtle", "turtle"),
        ("application/n-triples", "application/n-triples", "nt"),
        ("application/ld+json", "application/ld+json", "json-ld"),
        ("application/rdf+xml", "application/rdf+xml", "xml"),
    ],
)
def test_construct_by_accept(
    client: TestClient, accept: str | None, media_type: str, fmt: str
) -> None:
    response = get(client, CONSTRUCT, accept)

    assert response.headers["content-type"].split(";")[0] == media_type
    graph = parsed(response, fmt)
    isat = rdflib.URIRef(ORO + "isAt")
    assert set(graph) == {(rdflib.URIRef(ORO + "W_BOX"), isat, rdflib.URIRef(ORO + "TABLE"))}


@pytest.mark.usefixtures("scene")
def test_turtle_uses_the_prefixes(client: TestClient) -> None:
    response = get(client, CONSTRUCT)

    assert f"@prefix oro: <{ORO}>" in response.text
    assert "oro:W_BOX oro:isAt oro:TABLE" in response.text


@pytest.mark.usefixtures("scene")
def test_describe(client: TestClient) -> None:
    graph = parsed(get(client, PREFIX + "DESCRIBE oro:W_BOX"), "turtle")

    box = rdflib.URIRef(ORO + "W_BOX")
    assert (box, rdflib.URIRef(ORO + "hasColor"), rdflib.Literal("white")) in graph
    assert (box, rdflib.RDF.type, rdflib.URIRef(ORO + "Box")) in graph


@pytest.mark.usefixtures("scene")
@pytest.mark.parametrize(
    ("query", "accept"),
    [
        (ON_TABLE, "text/turtle"),
        (ON_TABLE, "image/png"),
        (ON_TABLE, "application/sparql-results+json;q=0"),
        (CONSTRUCT, "application/sparql-results+json"),
        (CONSTRUCT, "text/csv"),
    ],
)
def test_unacceptable_is_406(client: TestClient, query: str, accept: str) -> None:
    body = error(get(client, query, accept), 406, "not_acceptable")

    assert body["detail"]["accept"] == accept
    assert body["detail"]["available"]


# --- the protocol's forms of request -----------------------------------------------------------


@pytest.mark.usefixtures("scene")
def test_post_form(client: TestClient) -> None:
    response = client.post(URL, data={"query": ON_TABLE})

    assert xs(select_json(response)) == [ORO + "W_BOX"]


@pytest.mark.usefixtures("scene")
def test_post_query_body(client: TestClient) -> None:
    response = client.post(
        URL,
        content=ON_TABLE.encode(),
        headers={"Content-Type": "application/sparql-query; charset=utf-8", "Accept": "text/csv"},
    )

    assert response.status_code == 200, response.text
    assert response.text.splitlines() == ["x", ORO + "W_BOX"]


@pytest.mark.parametrize(
    ("content_type", "status", "kind"),
    [
        ("application/json", 415, "unsupported_media_type"),
        ("text/plain", 415, "unsupported_media_type"),
    ],
)
def test_post_of_another_media_type(
    client: TestClient, content_type: str, status: int, kind: str
) -> None:
    response = client.post(URL, content=ON_TABLE.encode(), headers={"Content-Type": content_type})

    body = error(response, status, kind)
    assert "application/sparql-query" in body["message"]


#: a SELECT whose literal is the byte 0xFF, percent-encoded: no UTF-8 text
NOT_UTF8_QUERY = "query=SELECT%20*%20WHERE%20%7B%3Fs%20%3Fp%20%22%FF%22%7D"


def test_a_query_string_that_is_not_utf8_is_refused_not_replaced(client: TestClient) -> None:
    body = error(client.get(f"{URL}?{NOT_UTF8_QUERY}"), 400, "bad_request")

    assert "not UTF-8" in body["message"]
    assert "0xff" in body["message"]
    assert body["detail"]["field"] == "URL's query string"


def test_a_form_that_is_not_utf8_is_refused_not_replaced(client: TestClient) -> None:
    response = client.post(
        URL,
        content=NOT_UTF8_QUERY.encode(),
        headers={"Content-Type": "application/x-www-form-urlencoded"},
    )

    body = error(response, 400, "bad_request")
    assert "not UTF-8" in body["message"]
    assert body["detail"]["field"] == "form"


def test_the_query_is_needed_once(client: TestClient) -> None:
    error(client.get(URL), 400, "bad_request")
    error(client.get(URL, params=[("query", ON_TABLE), ("query", ON_TABLE)]), 400, "bad_request")
    error(client.post(URL, data={"other": "field"}), 400, "bad_request")
    error(get(client, "  "), 400, "invalid_argument")
    posted_in_url = client.post(URL, params={"query": ON_TABLE}, data={"query": ON_TABLE})
    error(posted_in_url, 400, "bad_request")


def test_unknown_model_is_404(client: TestClient) -> None:
    body = error(get(client, ON_TABLE, model="NOBODY"), 404, "unknown_model")

    assert body["detail"]["model"] == "NOBODY"
    error(client.post("/models/NOBODY/sparql", data={"query": ON_TABLE}), 404, "unknown_model")


def test_syntax_error_names_the_line_and_column(client: TestClient) -> None:
    query = PREFIX + "SELECT ?x WHERE {\n  ?x oro:isAt }"

    body = error(get(client, query), 400, "sparql_syntax")

    # the object is missing: the parser stops at the brace
    assert body["detail"]["line"] == 3
    assert body["detail"]["column"] == 15
    assert "line 3, column 15" in body["message"]
    assert "  ?x oro:isAt }\n              ^" in body["message"]


# --- the dataset is the model ------------------------------------------------------------------


@pytest.mark.usefixtures("scene")
def test_each_model_answers_its_own_beliefs(client: TestClient) -> None:
    assert xs(select_json(get(client, ON_TABLE))) == [ORO + "W_BOX"]
    assert xs(select_json(get(client, ON_TABLE, model="ROBOT"))) == [ORO + "W_BOX"]
    assert xs(select_json(get(client, ON_TABLE, model="PATRICK"))) == [ORO + "B_BOX"]


@pytest.mark.usefixtures("scene")
def test_from_and_graph_cannot_escape_the_model(client: TestClient) -> None:
    escape = PREFIX + "SELECT ?x FROM <urn:oro:model/PATRICK> WHERE { ?x oro:isAt oro:TABLE }"
    graphs = "SELECT DISTINCT ?g WHERE { GRAPH ?g { ?s ?p ?o } }"

    assert xs(select_json(get(client, escape))) == [ORO + "W_BOX"]
    seen = set(xs(select_json(get(client, graphs)), "g"))
    assert "urn:oro:model/PATRICK" not in seen
    assert "urn:oro:model/myself" in seen
    assert all(g.startswith(("urn:oro:tbox", "urn:oro:model/myself")) for g in seen)


@pytest.mark.parametrize("param", ["default-graph-uri", "named-graph-uri"])
def test_another_models_graph_is_refused(client: TestClient, param: str) -> None:
    response = client.get(URL, params={"query": ON_TABLE, param: "urn:oro:model/PATRICK"})
    body = error(response, 400, "unknown_graph")
    assert param in body["message"] and "<urn:oro:model/PATRICK>" in body["message"]
    assert "<urn:oro:model/myself>" in body["message"]  # the graphs it may choose among
    assert body["detail"]["parameter"] == param

    form = client.post(URL, data={"query": ON_TABLE, param: "urn:oro:model/PATRICK"})
    error(form, 400, "unknown_graph")


# --- read-only ---------------------------------------------------------------------------------

INSERT = PREFIX + "INSERT DATA { oro:B_BOX oro:isOn oro:TABLE }"


@pytest.mark.usefixtures("scene")
def test_updates_are_refused(client: TestClient) -> None:
    before = facts(client)
    attempts = [
        client.get(URL, params={"update": INSERT}),
        client.get(URL, params={"query": INSERT}),
        client.get(URL, params={"query": PREFIX + "DELETE WHERE { ?s ?p ?o }"}),
        client.get(URL, params={"query": "# hello\nCLEAR ALL"}),
        client.post(URL, data={"update": INSERT}),
        client.post(URL, data={"query": INSERT}),
        client.post(
            URL, content=INSERT.encode(), headers={"Content-Type": "application/sparql-update"}
        ),
    ]

    for response in attempts:
        body = error(response, 400, "read_only")
        assert "read-only" in body["message"]
    assert facts(client) == before


# --- SERVICE -----------------------------------------------------------------------------------


class _Recorder(http.server.BaseHTTPRequestHandler):
    hits: ClassVar[list[str]] = []

    def do_GET(self) -> None:
        self.hits.append(self.path)
        self.send_response(500)
        self.end_headers()

    do_POST = do_GET

    def log_message(self, *args: object) -> None:
        pass


@pytest.fixture
def remote() -> Iterator[tuple[str, list[str]]]:
    """A SPARQL "endpoint" on loopback that records whoever calls it."""
    server = http.server.ThreadingHTTPServer(("127.0.0.1", 0), _Recorder)
    hits: list[str] = []
    _Recorder.hits = hits
    thread = threading.Thread(target=server.serve_forever, args=(0.05,), daemon=True)
    thread.start()
    try:
        yield f"http://127.0.0.1:{server.server_address[1]}/sparql", hits
    finally:
        server.shutdown()
        server.server_close()


@pytest.mark.usefixtures("scene")
def test_service_is_refused_and_never_called(
    client: TestClient, remote: tuple[str, list[str]]
) -> None:
    url, hits = remote
    queries = [
        f"SELECT * WHERE {{ SERVICE <{url}> {{ ?s ?p ?o }} }}",
        f"SELECT * WHERE {{ ?s ?p ?o . service silent <{url}> {{ ?s ?p ?o }} }}",
        f"SELECT * WHERE {{ {{}}SERVICE<{url}>{{}} }}",
        f"SELECT * WHERE {{ ?s ?p ?o.SERVICE<{url}>{{}} }}",
        f'SELECT * WHERE {{ ?s ?p "x"SERVICE<{url}>{{}} }}',
        f"PREFIX ex: <http://e/> SELECT * WHERE {{ ?s ?p ex:.SERVICE<{url}>{{}} }}",
        # a less-than that looks like an IRI holding a quote: the rest is code, not a string
        f"SELECT * WHERE {{ ?s ?p ?o FILTER(?s<'x>')SERVICE<{url}>{{}}#'\n}}",
        f"SELECT * WHERE {{ BIND(<{url}> AS ?u) SERVICE ?u {{ ?s ?p ?o }} }}",
        f"ASK {{ FILTER EXISTS {{ SERVICE <{url}> {{}} }} }}",
    ]

    for query in queries:
        body = error(get(client, query), 400, "service_refused")
        assert body["detail"]["line"] >= 1
        assert "SERVICE" in body["message"]
    assert hits == []


@pytest.mark.usefixtures("scene")
@pytest.mark.parametrize(
    "query",
    [
        "SELECT ?service WHERE { ?service ?p ?o } LIMIT 1",
        "PREFIX schema: <https://schema.org/> SELECT * WHERE { ?s a schema:Service } LIMIT 1",
        "SELECT * WHERE { ?s ?p ?o FILTER(?o != 'SERVICE <x> {}') } LIMIT 1",
        'SELECT * WHERE { ?s ?p ?o FILTER(?o != """\nservice\n""") } LIMIT 1',
        "SELECT * WHERE { ?s ?p ?o FILTER(?s != <http://e/service>) } LIMIT 1",
        "SELECT * WHERE { ?s ?p ?o } # no SERVICE here\nLIMIT 1",
        "SELECT * WHERE { ?s ?p _:service1 } LIMIT 1",
    ],
)
def test_the_word_elsewhere_is_no_service(client: TestClient, query: str) -> None:
    response = get(client, query)

    assert response.status_code == 200, response.text


def test_service_scan_agrees_with_the_parser_on_glued_keywords() -> None:
    """oxigraph reads a keyword without a boundary after it (checked against the parser in
    the module's doc); the scan refuses those and lets names be."""
    refused = ["SERVICE:x{}", "1SERVICE<u>{}", "trueSERVICE<u>{}", "SERVICEex:y {}", "ſERVICE"]
    allowed = ["?xSERVICE", "$SERVICE", "ex:a.SERVICE", "ex:a-service", ":SERVICE", "_:b.service"]

    for text in refused:
        assert service_position(f"SELECT * {{ ?s ?p ?o {text} }}") is not None, text
    for text in allowed:
        assert service_position(f"SELECT * {{ ?s ?p {text} }}") is None, text


#: where the service's IRI goes once a query is mutated (mutations never split it: an IRI of
#: another host would make oxigraph look the name up)
_SERVICE = "\N{SECTION SIGN}"
_PORT_ONE = "<http://127.0.0.1:1/>"  # oxigraph refuses to call port 1, before connecting
_PIECES = [
    *"<>'\"#\n\r (){}[].;,:-\\|/^~",
    *("'''", '"""', "?a", "?o", "ex:", "ex:a", "_:b", "1", "true", "SERVICE", "service"),
    *(_SERVICE, "{}", "&&", "<=", "<x>", '"x"', "'x'", "@en", "^^", "ex:p?", "ex:a-"),
    *("ex:a\\'", "ex:a\\#", "ex:a\\(", "<<", ">>", "<<(", ")>>", "FILTER(", "EXISTS{"),
    *("BIND(", " AS ?z)", "VALUES ?v {", "%41", "{|", "|}"),
]
_BASES = [
    f"SELECT * WHERE {{ ?s ?p ?o . FILTER(?o < 3) SERVICE {_SERVICE} {{}} }}",
    f"SELECT * WHERE {{ ?s ?p ?o FILTER(?s<'x>') SERVICE {_SERVICE} {{}} }}",
    f"SELECT * WHERE {{ ?s ?p ?o . ?s ?p ?o SERVICE {_SERVICE} {{}} }} # c",
    f"SELECT * WHERE {{ ?s ?p ?o . FILTER(EXISTS {{ SERVICE {_SERVICE} {{}} }}) }}",
    f"SELECT * WHERE {{ ?s ?p ?o . VALUES (?x) {{ (<a>) }} SERVICE {_SERVICE} {{}} }}",
    "SELECT * WHERE { ?s ?p ?o . BIND(?o AS ?x) FILTER(?o < 2 || EXISTS { ?s ?p ?o }) }",
]


def test_service_scan_never_misses_what_oxigraph_would_call() -> None:
    """Differential: mutated queries run on pyoxigraph itself; whenever one calls a service
    (an OSError about the address), the scan must have refused it."""
    store = pyoxigraph.Store()
    graph = pyoxigraph.NamedNode("urn:g")
    e = "http://e/"
    store.add(
        pyoxigraph.Quad(
            pyoxigraph.NamedNode(e + "a"),
            pyoxigraph.NamedNode(e + "p"),
            pyoxigraph.Literal("1"),
            graph,
        )
    )
    generator = random.Random(20240611)
    called = 0
    for _ in range(30_000):
        query = generator.choice(_BASES)
        for _ in range(generator.randint(1, 3)):
            at = generator.randint(0, len(query))
            query = query[:at] + generator.choice(_PIECES) + query[at:]
        query = query.replace(_SERVICE, _PORT_ONE)
        refused = service_position(query) is not None
        try:
            results = store.query(
                query, prefixes={"ex": e}, default_graph=[graph], named_graphs=[graph]
            )
            if isinstance(results, pyoxigraph.QuerySolutions):
                list(results)
        except OSError:
            called += 1
            assert refused, query
        except (SyntaxError, RuntimeError, ValueError):
            pass
    assert called > 150  # the mutations reach the service often enough to mean something


@pytest.mark.parametrize(
    ("query", "form"),
    [
        ("SELECT * {}", "select"),
        ("select*{}", "select"),
        ("PREFIX a: <http://a/> PREFIX : <http://b/>\nBASE <http://c/> ASK {}", "ask"),
        ("# CONSTRUCT\nCONSTRUCT WHERE { ?s ?p ?o }", "construct"),
        ("DESCRIBE <x>", "describe"),
        ("PREFIX a: <http://a/> INSERT DATA {}", "update"),
        ("WITH <g> DELETE { ?s ?p ?o } WHERE { ?s ?p ?o }", "update"),
        ("nonsense", None),
    ],
)
def test_query_form(query: str, form: str | None) -> None:
    found = query_form(query)

    assert (found.value if found is not None else None) == form


# --- the time limit ----------------------------------------------------------------------------


class TestTimeLimit:
    @pytest.fixture
    def server_settings(self) -> ServerSettings:
        # a limit a forked query process meets on a loaded machine too (the fork is within it)
        return ServerSettings(memory=True, query_timeout_s=0.5)

    def test_a_slow_query_is_503_and_others_are_served(self, client: TestClient) -> None:
        values = " ".join(str(i) for i in range(1000))
        # about 64 million rows to count: many seconds, far past the limit, yet it would end
        slow = (
            f"SELECT (COUNT(*) AS ?n) WHERE {{ VALUES ?a {{ {values} }} VALUES ?b {{ {values} }}"
            f" VALUES ?c {{ {' '.join(str(i) for i in range(64))} }} }}"
        )

        body = error(get(client, slow), 503, "timeout")
        assert body["detail"]["limit_s"] == 0.5

        # the slow query's process was ended at the limit; the server answers meanwhile
        health = client.get("/health")
        ask = get(client, "ASK { ?s ?p ?o }")
        assert health.status_code == 200, health.text
        assert ask.json() == {"head": {}, "boolean": True}


# --- the token ---------------------------------------------------------------------------------


class TestToken:
    TOKEN = "s3cret"

    @pytest.fixture
    def server_settings(self) -> ServerSettings:
        return ServerSettings(memory=True, token=self.TOKEN)

    def test_the_token_is_needed(self, client: TestClient) -> None:
        good = {"Authorization": f"Bearer {self.TOKEN}"}

        error(client.get(URL, params={"query": ON_TABLE}), 401, "unauthorized")
        error(
            client.get(URL, params={"query": ON_TABLE}, headers={"Authorization": "Bearer x"}),
            401,
            "unauthorized",
        )
        error(client.post(URL, data={"query": ON_TABLE}), 401, "unauthorized")
        assert client.get(URL, params={"query": ON_TABLE}, headers=good).status_code == 200
        assert client.post(URL, data={"query": ON_TABLE}, headers=good).status_code == 200


# --- standard clients, over a real socket ------------------------------------------------------


@pytest.fixture
def endpoint(scene: KnowledgeBase, live_server: LiveServer) -> str:
    return f"{live_server.url}/models/myself/sparql"


def test_sparqlwrapper_json_select(endpoint: str) -> None:
    wrapper = SPARQLWrapper(endpoint)
    wrapper.setQuery(ON_TABLE)
    wrapper.setReturnFormat(JSON)

    result = wrapper.queryAndConvert()

    assert isinstance(result, dict)
    assert [b["x"]["value"] for b in result["results"]["bindings"]] == [ORO + "W_BOX"]


@pytest.mark.parametrize("method", [POST, POSTDIRECTLY])
def test_sparqlwrapper_xml_select_posted(endpoint: str, method: str) -> None:
    wrapper = SPARQLWrapper(endpoint)
    wrapper.setQuery(ON_TABLE)
    wrapper.setReturnFormat(XML)
    wrapper.setMethod(POST)
    wrapper.setRequestMethod(method if method == POSTDIRECTLY else "urlencoded")

    document = wrapper.queryAndConvert()

    uris = [node.firstChild.data for node in document.getElementsByTagName("uri")]  # type: ignore[union-attr]
    assert uris == [ORO + "W_BOX"]


@pytest.mark.parametrize("method", ["GET", POST, POSTDIRECTLY])
def test_sparqlwrapper_chooses_the_asserted_graph(endpoint: str, method: str) -> None:
    """A standard client's default graph (``addDefaultGraph``: ``default-graph-uri``), sent
    each way it can: the asserted facts alone hold W_BOX isOn TABLE, not the inferred isAt."""
    wrapper = SPARQLWrapper(endpoint)
    wrapper.setQuery(PREFIX + "SELECT ?p WHERE { oro:W_BOX ?p oro:TABLE }")
    wrapper.setReturnFormat(JSON)
    wrapper.addDefaultGraph("urn:oro:model/myself")
    if method != "GET":
        wrapper.setMethod(POST)
        wrapper.setRequestMethod(method if method == POSTDIRECTLY else "urlencoded")

    result = wrapper.queryAndConvert()

    assert isinstance(result, dict)
    assert [b["p"]["value"] for b in result["results"]["bindings"]] == [ORO + "isOn"]


def test_sparqlwrapper_ask(endpoint: str) -> None:
    wrapper = SPARQLWrapper(endpoint)
    wrapper.setQuery(PREFIX + "ASK { oro:W_BOX oro:isAt oro:TABLE }")
    wrapper.setReturnFormat(JSON)

    result = wrapper.queryAndConvert()

    assert isinstance(result, dict)
    assert result["boolean"] is True


@pytest.mark.parametrize("fmt", [TURTLE, XML])
def test_sparqlwrapper_construct(endpoint: str, fmt: str) -> None:
    wrapper = SPARQLWrapper(endpoint)
    wrapper.setQuery(CONSTRUCT)
    wrapper.setReturnFormat(fmt)

    result = wrapper.queryAndConvert()

    if isinstance(result, bytes):  # Turtle comes back as the bytes
        result = rdflib.Graph().parse(data=result, format="turtle")
    assert isinstance(result, rdflib.Graph)
    isat = rdflib.URIRef(ORO + "isAt")
    assert set(result) == {(rdflib.URIRef(ORO + "W_BOX"), isat, rdflib.URIRef(ORO + "TABLE"))}


def test_rdflib_sparqlstore(endpoint: str) -> None:
    graph = rdflib.Graph(store=SPARQLStore(endpoint))

    rows = list(graph.query(ON_TABLE))
    ask = graph.query(PREFIX + "ASK { oro:B_BOX oro:isAt oro:TABLE }")
    constructed = graph.query(CONSTRUCT)

    assert [row[0] for row in rows] == [rdflib.URIRef(ORO + "W_BOX")]  # type: ignore[index]
    assert ask.askAnswer is False
    assert constructed.graph is not None
    assert len(constructed.graph) == 1


def test_rdflib_sparqlstore_on_another_model(scene: KnowledgeBase, live_server: LiveServer) -> None:
    graph = rdflib.Graph(store=SPARQLStore(f"{live_server.url}/models/PATRICK/sparql"))

    rows = list(graph.query(ON_TABLE))

    assert [row[0] for row in rows] == [rdflib.URIRef(ORO + "B_BOX")]  # type: ignore[index]


def test_json_module_reads_what_is_sent(client: TestClient) -> None:
    """The body is plain JSON (no JSONP, no BOM), the media type the SPARQL one."""
    response = get(client, "ASK {}")

    assert json.loads(response.content) == {"head": {}, "boolean": True}
