"""The sync client over the real app in-process: the ORO sugar, every method's typed result
against the server's knowledge base, model views, and errors mapped from the wire."""

from __future__ import annotations

import time
from collections.abc import Iterator

import httpx
import pytest
from fastapi.testclient import TestClient

from api.app import create_app
from api.settings import ServerSettings
from clients import (
    BadRequest,
    Change,
    ChangeKind,
    Consistency,
    Difference,
    Discrimination,
    Find,
    Found,
    Health,
    HistoryEntry,
    Inconsistent,
    KnowledgeClient,
    LookupKind,
    LookupResult,
    Memory,
    ParseError,
    Revision,
    Similarity,
    TooLarge,
    TransportError,
    Unauthorized,
    UnknownModel,
    UnknownTerm,
)
from oro_server.kb import KnowledgeBase
from tests.api.conftest import AppTransport
from tests.clients.conftest import SCENE


@pytest.fixture
def kb(client: TestClient) -> Iterator[KnowledgeClient]:
    with KnowledgeClient(transport=AppTransport(client)) as knowledge:
        yield knowledge


@pytest.fixture
def scene(kb: KnowledgeClient, server_kb: KnowledgeBase) -> KnowledgeClient:
    server_kb.add(SCENE)
    return kb


def values(server_kb: KnowledgeBase, pattern: str, var: str, model: str = "myself") -> set[str]:
    return {str(row[var].value) for row in server_kb.find([pattern], model=model)}


# -- the sugar (pykb's meaning) ---------------------------------------------------------------


def test_plus_equals_updates_the_servers_model(
    kb: KnowledgeClient, server_kb: KnowledgeBase
) -> None:
    kb += ["W_BOX isOn TABLE"]
    kb += "B_BOX isOn TABLE"  # one statement, not its characters

    assert server_kb.check(["W_BOX isOn TABLE", "B_BOX isOn TABLE", "W_BOX isAt TABLE"])


def test_plus_equals_replaces_a_functional_propertys_value(
    kb: KnowledgeClient, server_kb: KnowledgeBase
) -> None:
    kb += ["B_BOX hasKnownLocation true"]
    kb += ["B_BOX hasKnownLocation false"]

    assert values(server_kb, "B_BOX hasKnownLocation ?v", "v") == {"false"}
    assert kb["B_BOX hasKnownLocation ?v"] == [{"v": False}]


def test_getitem_finds_with_one_pattern_or_several(scene: KnowledgeClient) -> None:
    assert sorted(map(str, scene["?x isOn TABLE"])) == [str({"x": "B_BOX"}), str({"x": "W_BOX"})]
    assert scene[["?x isOn TABLE", '?x hasColor "white"']] == [{"x": "W_BOX"}]  # quotes kept
    assert scene[["?x isOn ?y", "?y rdf:type Table"]] == scene.find(
        ["?x isOn ?y", "?y rdf:type Table"]
    )
    assert scene["?x isOn SHELF"] == []


def test_getitem_numbers_the_stars_when_every_variable_is_one(scene: KnowledgeClient) -> None:
    found = scene["* isOn TABLE"]
    assert sorted(str(r) for r in found) == [str({"var1": "B_BOX"}), str({"var1": "W_BOX"})]
    assert {"var1": "W_BOX", "var2": "isAt"} in scene["* * TABLE"]
    assert scene["?x isOn *"] == scene.find("?x isOn TABLE")  # a named one: stars left out


def test_getitem_without_variables_is_the_pattern_if_it_holds(scene: KnowledgeClient) -> None:
    assert scene["W_BOX isAt TABLE"] == ["W_BOX isAt TABLE"]  # inferred
    assert scene["W_BOX isOn PINK_TRASHBIN"] == []


def test_getitem_of_another_text_looks_up_ids_and_labels(scene: KnowledgeClient) -> None:
    assert scene["white box"] == ["W_BOX"]
    assert scene["W_BOX"] == ["W_BOX"]
    assert scene["box"] == ["Box"]  # a class, by its label
    assert scene["no such thing at all"] == []


def test_getitem_with_a_list_of_models_asks_each(
    scene: KnowledgeClient, server_kb: KnowledgeBase
) -> None:
    scene.model("PATRICK").add(["W_BOX isOn SHELF"])

    assert scene["?x isOn SHELF", ["PATRICK"]] == [{"x": "W_BOX"}]
    assert scene["?x isOn SHELF", ["default"]] == []  # KnowledgeCore's name of the robot's
    assert scene["?x isOn SHELF", ["myself", "PATRICK"]] == [{"x": "W_BOX"}]
    assert sorted(map(str, scene["W_BOX isOn ?y", ["all"]])) == [
        str({"y": "SHELF"}),
        str({"y": "TABLE"}),
    ]
    assert scene["white box", ["PATRICK"]] == []  # his model has no label for it
    with pytest.raises(UnknownModel):
        scene["?x isOn ?y", ["NOBODY"]]


def test_in_checks_statements_and_ids_and_labels(scene: KnowledgeClient) -> None:
    assert "W_BOX isAt TABLE" in scene  # inferred from isOn
    assert ["W_BOX isOn TABLE", "B_BOX isOn TABLE"] in scene
    assert "W_BOX isOn SHELF" not in scene
    assert "?x isOn TABLE" in scene  # patterns allowed
    assert "* isOn TABLE" in scene
    assert "W_BOX" in scene
    assert "white box" in scene
    assert "NOTHING_BY_THIS_NAME" not in scene
    assert 42 not in scene


def test_minus_equals_removes_with_wildcards(
    scene: KnowledgeClient, server_kb: KnowledgeBase
) -> None:
    scene -= ["* isOn TABLE"]

    assert values(server_kb, "?x isOn ?y", "x") == set()
    assert not server_kb.check(["W_BOX isAt TABLE"])  # the inference went with it


# -- changes -----------------------------------------------------------------------------------


def test_add_answers_a_typed_revision(kb: KnowledgeClient, server_kb: KnowledgeBase) -> None:
    before = server_kb.revise().number

    revision = kb.add(["W_BOX isOn TABLE"])

    assert isinstance(revision, Revision)
    assert revision.number == before + 1
    assert revision.created_models == ()
    mine = revision.changes["myself"]
    assert isinstance(mine, Change)
    assert mine.added == ("W_BOX isOn TABLE",)
    assert {"W_BOX isAt TABLE", "TABLE isUnder W_BOX"} <= set(mine.inferred_added)
    assert mine.removed == mine.inferred_removed == ()
    assert kb.add(["W_BOX isOn TABLE"]).changes == {}  # nothing new: no change


def test_a_human_in_the_robots_model_gets_a_model(kb: KnowledgeClient) -> None:
    revision = kb.add(["PATRICK rdf:type Human"])

    assert revision.created_models == ("PATRICK",)
    assert "PATRICK" in kb.models()


def test_revise_removes_adds_and_updates_at_once(
    scene: KnowledgeClient, server_kb: KnowledgeBase
) -> None:
    scene.add(["B_BOX hasKnownLocation false"])

    revision = scene.revise(
        add=["W_BOX isOn SHELF"],
        remove=["W_BOX isOn TABLE"],
        update=["B_BOX hasKnownLocation true"],
    )

    mine = revision.changes["myself"]
    assert set(mine.added) == {"W_BOX isOn SHELF", "B_BOX hasKnownLocation true"}
    assert set(mine.removed) == {"W_BOX isOn TABLE", "B_BOX hasKnownLocation false"}
    assert values(server_kb, "B_BOX hasKnownLocation ?v", "v") == {"true"}
    assert scene.update(["B_BOX hasKnownLocation false"]).changes["myself"].removed == (
        "B_BOX hasKnownLocation true",
    )


def test_refused_inconsistency_raises_and_changes_nothing(
    kb: KnowledgeClient, server_kb: KnowledgeBase
) -> None:
    with pytest.raises(Inconsistent) as caught:
        kb.add(["X rdf:type Human", "X rdf:type Table"], refuse_inconsistent=True)

    assert caught.value.status == 409
    assert caught.value.kind == "inconsistent"
    assert not server_kb.check(["X rdf:type Human"])


def test_lifespan_and_memory_make_statements_expire(kb: KnowledgeClient) -> None:
    now = time.time()
    kb.add(["W_BOX isOn TABLE"], lifespan=60)
    kb.add(["B_BOX isOn TABLE"], memory=Memory.SHORTTERM)
    kb.add(["ROBOT sees W_BOX"], memory="episodic")

    expiry = {e.statement: e.expires_at for e in kb.history()}
    w_box = expiry["W_BOX isOn TABLE"]
    assert w_box is not None
    assert now + 59 < w_box < now + 70
    assert expiry["B_BOX isOn TABLE"] is not None
    assert expiry["ROBOT sees W_BOX"] is not None


# -- queries -----------------------------------------------------------------------------------


def test_find_with_vars_and_filters(scene: KnowledgeClient) -> None:
    rows = scene.find(["?x isOn ?y", "?x hasColor ?c"], vars=["?x", "c"])
    assert sorted(rows, key=lambda r: str(r["x"])) == [
        {"x": "B_BOX", "c": "black"},
        {"x": "W_BOX", "c": "white"},
    ]
    assert scene.find("?x isOn TABLE", filters=["?x != :W_BOX"]) == [{"x": "B_BOX"}]


def test_find_each_answers_every_model_at_the_server_s_revision(
    scene: KnowledgeClient, server_kb: KnowledgeBase
) -> None:
    server_kb.add(["W_BOX isOn SHELF"], models="PATRICK")
    patrick = scene.model("PATRICK")

    found = patrick.find_each(
        [Find("W_BOX isOn ?y"), Find(["?x isOn TABLE"], filters=["?x != :W_BOX"], model="myself")]
    )

    assert found == Found(server_kb.revision, ([{"y": "SHELF"}], [{"x": "B_BOX"}]))


def test_find_each_with_a_bad_find_raises_its_error_naming_it(scene: KnowledgeClient) -> None:
    with pytest.raises(UnknownModel, match=r"body\.finds\.1\.model: no model named 'NOBODY'") as e:
        scene.find_each([Find("?x isOn TABLE"), Find("?x isOn TABLE", model="NOBODY")])
    assert e.value.detail["find"] == 1
    with pytest.raises(ParseError) as bad:
        scene.find_each([Find("?x isOn")])
    assert bad.value.detail["field"] == "body.finds.0.patterns"


def test_find_returns_literals_as_json_values(kb: KnowledgeClient) -> None:
    kb += ["B_BOX hasKnownLocation true", "B_BOX rdf:type Box"]

    assert kb["B_BOX hasKnownLocation ?v"] == [{"v": True}]


def test_check(scene: KnowledgeClient) -> None:
    assert scene.check(["W_BOX isAt TABLE"]) is True
    assert scene.check("W_BOX isOn PINK_TRASHBIN") is False


def test_about_and_label(scene: KnowledgeClient) -> None:
    about = scene.about("W_BOX")
    assert {"W_BOX isOn TABLE", "W_BOX rdf:type Box", "TABLE isUnder W_BOX"} <= set(about)
    assert about == sorted(about)
    assert scene.about("<http://kb.openrobots.org#W_BOX>") == about  # a full IRI in the path
    assert scene.label("W_BOX") == "white box"
    assert scene.label("Box") == "box"


def test_lookup(scene: KnowledgeClient) -> None:
    assert scene.lookup("white box") == [LookupResult("W_BOX", LookupKind.INSTANCE, "white box")]
    [box] = scene.lookup("Box")
    assert (box.id, box.kind) == ("Box", LookupKind.CLASS)


def test_the_class_hierarchy(scene: KnowledgeClient) -> None:
    assert scene.classes_of("W_BOX", direct=True) == ["Box"]
    assert {"Box", "Container", "PhysicalObject"} <= set(scene.classes_of("W_BOX"))
    assert sorted(scene.instances_of("Box")) == ["B_BOX", "W_BOX"]
    assert sorted(map(str, scene.instances_of("Container"))) == [
        "B_BOX",
        "PINK_TRASHBIN",
        "W_BOX",
    ]
    assert scene.instances_of("Container", direct=True) == []
    assert scene.superclasses_of("Box", direct=True) == ["Container"]
    assert {"Box", "Trashbin"} <= set(scene.subclasses_of("Container", direct=True))


def test_categorisation(scene: KnowledgeClient) -> None:
    similar = scene.similarities("W_BOX", "B_BOX")
    assert Similarity("isOn", "TABLE") in similar
    assert Similarity("rdf:type", "Box") in similar

    assert scene.differences("W_BOX", "B_BOX") == [
        Difference("hasColor", {"W_BOX": ("white",), "B_BOX": ("black",)})
    ]

    found = scene.discriminate(["W_BOX", "B_BOX"])
    assert isinstance(found, Discrimination)
    assert found.complete == ("hasColor",)
    assert found.values["hasColor"] == {"W_BOX": ("white",), "B_BOX": ("black",)}


def test_consistency(kb: KnowledgeClient) -> None:
    assert kb.consistency() == Consistency(consistent=True)

    kb += ["X rdf:type Human", "X rdf:type Table"]

    report = kb.consistency()
    assert not report
    assert {p.rule for p in report.inconsistencies} == {"cax-dw"}
    assert any("X rdf:type Human" in p.statements for p in report.inconsistencies)


def test_facts(scene: KnowledgeClient) -> None:
    asserted = scene.facts(inferred=False)
    assert "W_BOX isOn TABLE" in asserted
    assert "W_BOX isAt TABLE" not in asserted
    assert "W_BOX isAt TABLE" in scene.facts()


def test_history_and_find_at(kb: KnowledgeClient) -> None:
    first = kb.add(["W_BOX isOn TABLE"]).number
    second = kb.revise(add=["W_BOX isOn SHELF"], remove=["W_BOX isOn TABLE"]).number

    entries = kb.history(about="W_BOX")
    assert isinstance(entries[0], HistoryEntry)
    assert sorted((e.revision, e.change, e.statement) for e in entries) == [
        (first, ChangeKind.ADDED, "W_BOX isOn TABLE"),
        (second, ChangeKind.ADDED, "W_BOX isOn SHELF"),
        (second, ChangeKind.REMOVED, "W_BOX isOn TABLE"),
    ]
    assert [e.revision for e in entries] == [first, second, second]  # oldest first
    then = entries[0].time
    assert kb.history(about="W_BOX", until=then) == entries[:1]
    assert len(kb.history(since=entries[-1].time)) == 2

    assert kb.find_at(then, "W_BOX isAt ?where") == [{"where": "TABLE"}]  # inferences re-derived
    assert kb.find_at(then - 3600, "W_BOX isAt ?where") == []
    assert kb["W_BOX isAt ?where"] == [{"where": "SHELF"}]


def test_sparql_answers_the_json_results_document(scene: KnowledgeClient) -> None:
    oro = "http://kb.openrobots.org#"
    found = scene.sparql(f"SELECT ?x WHERE {{ ?x <{oro}isAt> <{oro}TABLE> }} ORDER BY ?x")
    assert found["results"] == {
        "bindings": [
            {"x": {"type": "uri", "value": f"{oro}B_BOX"}},
            {"x": {"type": "uri", "value": f"{oro}W_BOX"}},
        ]
    }
    assert scene.sparql(f"ASK {{ <{oro}W_BOX> <{oro}isAt> <{oro}TABLE> }}")["boolean"] is True

    with pytest.raises(BadRequest) as syntax:
        scene.sparql("SELEKT ?x")
    assert (syntax.value.status, syntax.value.kind) == (400, "sparql_syntax")
    with pytest.raises(BadRequest) as read_only:
        scene.sparql(f"INSERT DATA {{ <{oro}a> <{oro}b> <{oro}c> }}")
    assert read_only.value.kind == "read_only"


def test_graph_exports_the_model_as_rdf(scene: KnowledgeClient) -> None:
    assert scene.graph().startswith("@prefix")  # Turtle by default
    oro = "http://kb.openrobots.org#"
    asserted = scene.graph(media_type="application/n-triples").splitlines()
    inferred = scene.graph(inferred=True, media_type="application/n-triples").splitlines()
    assert f"<{oro}W_BOX> <{oro}isOn> <{oro}TABLE> ." in asserted
    assert f"<{oro}W_BOX> <{oro}isAt> <{oro}TABLE> ." not in asserted
    assert f"<{oro}W_BOX> <{oro}isAt> <{oro}TABLE> ." in inferred

    with pytest.raises(BadRequest) as refused:
        scene.graph(media_type="image/png")
    assert (refused.value.status, refused.value.kind) == (406, "not_acceptable")


# -- models and views --------------------------------------------------------------------------


def test_models_created_and_deleted(kb: KnowledgeClient) -> None:
    assert kb.models() == ["myself"]
    assert kb.create_model("PATRICK") is True
    assert kb.create_model("PATRICK") is False
    assert kb.models() == ["myself", "PATRICK"]

    kb.delete_model("PATRICK")

    assert kb.models() == ["myself"]


def test_a_view_reads_and_writes_another_model(
    kb: KnowledgeClient, server_kb: KnowledgeBase
) -> None:
    kb.create_model("PATRICK")
    patrick = kb.model("PATRICK")
    assert patrick.model_id == "PATRICK"
    assert kb.model_id == "myself"

    patrick += ["W_BOX isOn TABLE"]

    assert patrick["?x isOn TABLE"] == [{"x": "W_BOX"}]
    assert kb["?x isOn TABLE"] == []
    assert server_kb.check(["W_BOX isAt TABLE"], model="PATRICK")


def test_a_view_of_several_models_writes_them_atomically(
    kb: KnowledgeClient, server_kb: KnowledgeBase
) -> None:
    kb.create_model("PATRICK")
    kb.create_model("BOB")

    both = kb.model("myself", "PATRICK").add(["W_BOX isOn TABLE"])
    everyone = kb.model("all").add(["B_BOX isOn TABLE"])

    assert set(both.changes) == {"myself", "PATRICK"}
    assert set(everyone.changes) == {"myself", "PATRICK", "BOB"}
    assert not server_kb.check(["W_BOX isOn TABLE"], model="BOB")
    assert server_kb.check(["B_BOX isOn TABLE"], model="BOB")


def test_health(kb: KnowledgeClient, server_kb: KnowledgeBase) -> None:
    health = kb.health()
    assert health == Health("ok", models=1, revision=server_kb.revise().number, version="0.1.0")


# -- errors ------------------------------------------------------------------------------------


def test_an_unknown_model_is_unknown_model(kb: KnowledgeClient) -> None:
    with pytest.raises(UnknownModel) as caught:
        kb.model("NOBODY").facts()

    error = caught.value
    assert (error.status, error.kind, error.detail["model"]) == (404, "unknown_model", "NOBODY")
    assert "NOBODY" in error.message

    with pytest.raises(UnknownModel):
        kb.delete_model("NOBODY")


def test_a_statement_that_does_not_parse_is_named(
    kb: KnowledgeClient, server_kb: KnowledgeBase
) -> None:
    before = server_kb.revise().number

    with pytest.raises(ParseError) as caught:
        kb += ["W_BOX isOn TABLE", "W_BOX isOn"]

    error = caught.value
    assert isinstance(error, BadRequest)
    assert (error.status, error.kind) == (400, "parse_error")
    assert error.detail["statement"] == "W_BOX isOn"
    assert "W_BOX isOn" in error.message
    assert server_kb.revise().number == before  # nothing changed


def test_bad_arguments_are_bad_requests(kb: KnowledgeClient) -> None:
    with pytest.raises(BadRequest) as caught:
        kb.add(["W_BOX isOn TABLE"], lifespan=-1)
    assert caught.value.kind == "invalid_argument"

    with pytest.raises(BadRequest) as schema:
        kb.add(["W_BOX isOn TABLE"], memory="forever")
    assert (schema.value.status, schema.value.kind) == (422, "schema")


def test_an_unknown_term_is_unknown_term(kb: KnowledgeClient) -> None:
    with pytest.raises(UnknownTerm) as caught:
        kb.about("NOTHING")
    assert (caught.value.status, caught.value.kind) == (404, "unknown_term")


def test_a_body_over_the_limit_is_too_large(server_kb: KnowledgeBase) -> None:
    app = create_app(ServerSettings(memory=True, max_body_bytes=200), kb=server_kb)
    with (
        TestClient(app) as http,
        KnowledgeClient(transport=AppTransport(http)) as kb,
        pytest.raises(TooLarge) as caught,
    ):
        kb.add([f"BOX_{i} isOn TABLE" for i in range(50)])
    assert (caught.value.status, caught.value.kind) == (413, "too_large")
    assert caught.value.detail["limit_bytes"] == 200


def test_a_token_is_sent_as_a_bearer(server_kb: KnowledgeBase) -> None:
    app = create_app(ServerSettings(memory=True, token="s3cret"), kb=server_kb)
    with TestClient(app) as http:
        with pytest.raises(Unauthorized) as caught:
            KnowledgeClient(transport=AppTransport(http)).models()
        assert (caught.value.status, caught.value.kind) == (401, "unauthorized")
        with pytest.raises(Unauthorized):
            KnowledgeClient(transport=AppTransport(http), token="wrong").models()
        assert KnowledgeClient(transport=AppTransport(http), token="s3cret").models() == ["myself"]


def test_an_unreachable_server_is_a_transport_error() -> None:
    with KnowledgeClient("http://127.0.0.1:1", timeout=2) as kb, pytest.raises(TransportError):
        kb.health()


def test_a_closed_client_refuses_and_leaves_a_given_http_client_open(
    client: TestClient,
) -> None:
    with httpx.Client(transport=AppTransport(client), base_url="http://testserver") as http:
        kb = KnowledgeClient(http=http)
        view = kb.model("myself")
        assert kb.base_url == "http://testserver"
        assert kb.models() == ["myself"]
        kb.close()
        kb.close()  # idempotent

        with pytest.raises(TransportError, match="closed"):
            view.models()
        assert not http.is_closed
        assert http.get("/models").status_code == 200


def test_a_transport_and_an_http_client_are_exclusive(client: TestClient) -> None:
    with httpx.Client() as http, pytest.raises(ValueError, match="not both"):
        KnowledgeClient(http=http, transport=AppTransport(client))


def test_revise_each_gives_every_model_its_own_edit(
    kb: KnowledgeClient, server_kb: KnowledgeBase
) -> None:
    server_kb.add(["PATRICK rdf:type Human"])
    revision = kb.revise_each(
        {
            "myself": {"add": ["W_BOX isIn PINK_TRASHBIN"]},
            "PATRICK": {"add": ["W_BOX isOn TABLE"], "remove": ["B_BOX ?p ?o"]},
        }
    )
    assert set(revision.changes) == {"myself", "PATRICK"}
    assert server_kb.check(["W_BOX isAt PINK_TRASHBIN"])
    assert server_kb.check(["W_BOX isAt TABLE"], model="PATRICK")
