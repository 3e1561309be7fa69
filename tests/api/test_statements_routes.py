"""Changing models over the wire: one atomic revision per request, in one or several models."""

from __future__ import annotations

from typing import Any

import pytest
from fastapi.testclient import TestClient

from contracts.enums import Memory
from oro_server.kb import KnowledgeBase
from tests.api.rest import (
    SCENE,
    add,
    change,
    error,
    facts,
    find,
    holds,
    models,
    ok,
    revision,
    values,
)


def snapshot(client: TestClient) -> tuple[list[str], dict[str, set[str]], int]:
    """Everything a refused change must leave as it was: the models, their facts, the revision."""
    names = models(client)
    return names, {m: facts(client, m) for m in names}, revision(client)


@pytest.fixture
def scene(client: TestClient) -> TestClient:
    add(client, SCENE)
    return client


# --- adding, and what follows -----------------------------------------------------------------


def test_a_box_put_on_the_table_is_at_the_table(client: TestClient) -> None:
    result = add(client, ["W_BOX isOn TABLE"])

    mine = result["changes"]["myself"]
    assert mine["added"] == ["W_BOX isOn TABLE"]
    assert {"W_BOX isAt TABLE", "TABLE isUnder W_BOX"} <= set(mine["inferred_added"])
    assert mine["removed"] == mine["inferred_removed"] == []
    assert find(client, ["?x isAt TABLE"]) == [{"x": "W_BOX"}]
    assert find(client, ["TABLE isUnder ?x"]) == [{"x": "W_BOX"}]


def test_a_change_answers_its_revision_number(client: TestClient) -> None:
    before = revision(client)

    result = add(client, ["W_BOX isOn TABLE"])

    assert result["revision"] == before + 1 == revision(client)
    assert result["created_models"] == []


def test_adding_what_is_already_there_is_no_revision(client: TestClient) -> None:
    first = add(client, ["W_BOX isOn TABLE"])

    again = add(client, ["W_BOX isOn TABLE"])

    assert again == {"revision": first["revision"], "created_models": [], "changes": {}}


def test_an_empty_change_changes_nothing(client: TestClient) -> None:
    before = snapshot(client)

    result = change(client)

    assert result["changes"] == {}
    assert snapshot(client) == before


def test_facts_without_inferences_are_what_was_asserted(client: TestClient) -> None:
    add(client, ["W_BOX isOn TABLE"])

    asserted = facts(client, inferred=False)

    assert asserted == {"myself owl:sameAs ROBOT", "W_BOX isOn TABLE"}
    assert "W_BOX isAt TABLE" in facts(client)


# --- atomic batches and bad input -------------------------------------------------------------


@pytest.mark.parametrize(
    ("field", "statements", "kind", "index"),
    [
        ("add", ["W_BOX isOn TABLE", "B_BOX isOn", "GREY_BOX isOn TABLE"], "parse_error", 1),
        ("add", ["W_BOX isOn TABLE", "foo:B_BOX isOn TABLE"], "unknown_prefix", 1),
        ("add", ["W_BOX isOn TABLE", "?x isOn TABLE"], "invalid_statement", 1),
        ("remove", ["W_BOX isOn ?x", 'B_BOX isOn "unterminated'], "parse_error", 1),
        ("update", ["B_BOX hasKnownLocation ?v"], "invalid_statement", 0),
    ],
)
def test_one_bad_statement_changes_nothing_and_is_named(
    scene: TestClient, field: str, statements: list[str], kind: str, index: int
) -> None:
    client = scene
    add(client, ["B_BOX isOn TABLE"])
    before = snapshot(client)
    found_before = find(client, ["?x isAt ?y"])

    response = client.post("/models/all/statements", json={field: statements})

    body = error(response, 400, kind)
    assert body["detail"]["field"] == field
    assert body["detail"]["index"] == index
    assert repr(statements[index]) in body["message"] or statements[index] in body["message"]
    assert snapshot(client) == before
    assert find(client, ["?x isAt ?y"]) == found_before


def test_a_parse_error_names_the_statement_and_the_column(client: TestClient) -> None:
    response = client.post(
        "/models/myself/statements", json={"add": ["W_BOX isOn TABLE", "B_BOX isOn"]}
    )

    detail = error(response, 400, "parse_error")["detail"]
    assert detail["statement"] == "B_BOX isOn"
    assert detail["index"] == 1
    assert detail["column"] == 11
    assert find(client, ["?x isOn TABLE"]) == []


def test_a_change_to_an_unknown_model_is_404_and_changes_nothing(scene: TestClient) -> None:
    client = scene
    before = snapshot(client)

    for target in ("NOBODY", "myself,NOBODY"):
        response = client.post(f"/models/{target}/statements", json={"add": ["W_BOX isOn TABLE"]})
        body = error(response, 404, "unknown_model")
        assert body["detail"] == {"model": "NOBODY"}

    assert snapshot(client) == before
    assert find(client, ["?x isOn TABLE"]) == []


def test_a_refused_inconsistency_is_409_with_the_rule_and_changes_nothing(
    scene: TestClient,
) -> None:
    client = scene
    before = snapshot(client)

    response = client.post(
        "/models/myself/statements",
        json={"add": ["X rdf:type Human", "X rdf:type Table"], "refuse_inconsistent": True},
    )

    detail = error(response, 409, "inconsistent")["detail"]
    assert detail["model"] == "myself"
    assert {p["rule"] for p in detail["inconsistencies"]} == {"cax-dw"}
    named = {s for p in detail["inconsistencies"] for s in p["statements"]}
    assert {"X rdf:type Human", "X rdf:type Table"} <= named
    assert snapshot(client) == before
    assert "X" not in models(client)
    assert find(client, ["X ?p ?o"]) == []


def test_an_inconsistency_not_refused_is_kept_and_reported(client: TestClient) -> None:
    assert ok_consistency(client) == {"consistent": True, "inconsistencies": []}

    add(client, ["X rdf:type Human", "X rdf:type Table"])

    report = ok_consistency(client)
    assert report["consistent"] is False
    assert {p["rule"] for p in report["inconsistencies"]} == {"cax-dw"}
    assert any(
        p["statements"] == ["X rdf:type Human", "X rdf:type Table"] and p["message"]
        for p in report["inconsistencies"]
    )
    assert holds(client, ["X rdf:type Human", "X rdf:type Table"])
    # X is a human in the robot's model, so X has a model of their own, consistent
    assert ok_consistency(client, "X") == {"consistent": True, "inconsistencies": []}


def ok_consistency(client: TestClient, model: str = "myself") -> Any:
    response = client.get(f"/models/{model}/consistency")
    assert response.status_code == 200, response.text
    return response.json()


@pytest.mark.parametrize(
    ("body", "field"),
    [
        ({"ad": ["W_BOX isOn TABLE"]}, "body.ad"),
        ({"add": "W_BOX isOn TABLE"}, "body.add"),
        ({"add": ["W_BOX isOn TABLE", 42]}, "body.add.1"),
        ({"add": ["W_BOX isOn TABLE"], "lifespan": "10"}, "body.lifespan"),
        ({"add": ["W_BOX isOn TABLE"], "lifespan": True}, "body.lifespan"),
        ({"add": ["W_BOX isOn TABLE"], "memory": "forever"}, "body.memory"),
        ({"add": ["W_BOX isOn TABLE"], "refuse_inconsistent": "yes"}, "body.refuse_inconsistent"),
    ],
)
def test_a_misspelled_field_or_a_wrong_type_is_422_naming_it(
    client: TestClient, body: dict[str, Any], field: str
) -> None:
    before = snapshot(client)

    response = client.post("/models/myself/statements", json=body)

    problems = error(response, 422, "schema")["detail"]
    assert field in [p["field"] for p in problems]
    assert field in response.json()["message"]
    assert snapshot(client) == before


def test_a_negative_lifespan_is_refused_by_name(client: TestClient) -> None:
    response = client.post(
        "/models/myself/statements", json={"add": ["W_BOX isOn TABLE"], "lifespan": -1}
    )

    assert error(response, 400, "invalid_argument")["detail"]["field"] == "lifespan"
    assert find(client, ["?x isOn TABLE"]) == []


# --- several models at once -------------------------------------------------------------------


def test_a_write_to_all_reaches_every_model(scene: TestClient) -> None:
    client = scene

    result = add(client, ["W_BOX isOn TABLE"], model="all")

    assert set(result["changes"]) == {"myself", "PATRICK", "BOB"}
    for model in ("myself", "PATRICK", "BOB"):
        assert values(client, "?x isAt TABLE", "x", model) == {"W_BOX"}


def test_a_write_to_myself_and_patrick_leaves_bob_alone(scene: TestClient) -> None:
    client = scene

    result = add(client, ["W_BOX isOn TABLE"], model="myself,PATRICK")

    assert set(result["changes"]) == {"myself", "PATRICK"}
    assert holds(client, ["W_BOX isAt TABLE"], "myself")
    assert holds(client, ["W_BOX isAt TABLE"], "PATRICK")
    assert not holds(client, ["W_BOX isAt TABLE"], "BOB")


def test_a_write_through_the_robot_id_and_myself_is_one_change(scene: TestClient) -> None:
    client = scene

    result = add(client, ["W_BOX isOn TABLE"], model="ROBOT,myself")

    assert list(result["changes"]) == ["myself"]


def test_a_false_belief_patrick_still_thinks_the_box_is_on_the_table(scene: TestClient) -> None:
    client = scene
    add(client, ["W_BOX isOn TABLE"], model="all")

    # PATRICK has left: only the robot and BOB see the box moved to the trashbin
    change(
        client,
        "myself,BOB",
        remove=["W_BOX isOn TABLE"],
        add=["W_BOX isIn PINK_TRASHBIN"],
    )

    assert values(client, "W_BOX isAt ?where", "where") == {"PINK_TRASHBIN"}
    assert values(client, "W_BOX isAt ?where", "where", "BOB") == {"PINK_TRASHBIN"}
    assert values(client, "W_BOX isAt ?where", "where", "PATRICK") == {"TABLE"}


# --- update and remove ------------------------------------------------------------------------


def test_update_replaces_the_value_of_a_functional_property(client: TestClient) -> None:
    add(client, ["B_BOX hasKnownLocation false"])

    result = change(client, update=["B_BOX hasKnownLocation true"])

    mine = result["changes"]["myself"]
    assert mine["added"] == ["B_BOX hasKnownLocation true"]
    assert mine["removed"] == ["B_BOX hasKnownLocation false"]
    assert values(client, "B_BOX hasKnownLocation ?v", "v") == {True}
    assert ok_consistency(client)["consistent"] is True


def test_update_of_a_property_that_is_not_functional_adds_a_value(client: TestClient) -> None:
    add(client, ['B_BOX hasColor "black"'])

    change(client, update=['B_BOX hasColor "dark"'])

    assert values(client, "B_BOX hasColor ?c", "c") == {"black", "dark"}


def test_remove_with_a_wildcard_takes_everything_on_the_table(scene: TestClient) -> None:
    client = scene
    add(client, ["W_BOX isOn TABLE", "B_BOX isOn TABLE", "W_BOX isIn PINK_TRASHBIN"])

    result = change(client, remove=["* isOn TABLE"])

    assert result["changes"]["myself"]["removed"] == ["B_BOX isOn TABLE", "W_BOX isOn TABLE"]
    assert "W_BOX isAt TABLE" in result["changes"]["myself"]["inferred_removed"]
    assert find(client, ["?x isAt TABLE"]) == []
    assert values(client, "W_BOX isAt ?where", "where") == {"PINK_TRASHBIN"}


def test_remove_with_variables_takes_everything_about_a_box(scene: TestClient) -> None:
    client = scene
    add(client, ["B_BOX isOn TABLE", "W_BOX isNextTo B_BOX"])

    change(client, remove=["B_BOX ?p ?o"])

    assert find(client, ["B_BOX rdf:type ?c"]) == []
    assert not holds(client, ["TABLE isUnder B_BOX"])
    assert holds(client, ["W_BOX isNextTo B_BOX", "B_BOX isNextTo W_BOX"])


def test_remove_then_add_in_one_request(scene: TestClient) -> None:
    client = scene
    add(client, ["W_BOX isOn TABLE"])
    before = revision(client)

    result = change(client, remove=["W_BOX ?p TABLE"], add=["W_BOX isIn PINK_TRASHBIN"])

    assert result["revision"] == before + 1
    assert values(client, "W_BOX isAt ?where", "where") == {"PINK_TRASHBIN"}


# --- lifespans --------------------------------------------------------------------------------


def history_of(client: TestClient, about: str) -> list[dict[str, Any]]:
    response = client.get("/models/myself/history", params={"about": about})
    assert response.status_code == 200, response.text
    entries: list[dict[str, Any]] = response.json()["entries"]
    return entries


def test_a_lifespan_sets_when_the_statements_expire(
    client: TestClient, server_kb: KnowledgeBase
) -> None:
    add(client, ["W_BOX isOn TABLE", "B_BOX isOn TABLE"], lifespan=600)

    entries = history_of(client, "TABLE")
    assert len(entries) == 2
    for entry in entries:
        assert entry["change"] == "added"
        assert entry["expires_at"] == pytest.approx(entry["time"] + 600)
    assert server_kb.next_expiry() == entries[0]["expires_at"]
    # until then it holds, inferences included
    assert values(client, "?x isAt TABLE", "x") == {"W_BOX", "B_BOX"}


def test_a_memory_profile_sets_the_lifespan(client: TestClient, server_kb: KnowledgeBase) -> None:
    add(client, ["W_BOX isOn TABLE"], memory="episodic")

    (entry,) = history_of(client, "W_BOX")
    lifespan = server_kb.settings.memory_lifespans_s[Memory.EPISODIC]
    assert lifespan is not None
    assert entry["expires_at"] == pytest.approx(entry["time"] + lifespan)
    assert server_kb.next_expiry() == entry["expires_at"]


def test_an_explicit_lifespan_wins_over_the_memory_profile(
    client: TestClient, server_kb: KnowledgeBase
) -> None:
    add(client, ["W_BOX isOn TABLE"], memory="shortterm", lifespan=1000)

    (entry,) = history_of(client, "W_BOX")
    assert entry["expires_at"] == pytest.approx(entry["time"] + 1000)
    assert server_kb.next_expiry() == entry["expires_at"]


def test_longterm_statements_never_expire(client: TestClient, server_kb: KnowledgeBase) -> None:
    add(client, ["W_BOX isOn TABLE"], memory="longterm")

    (entry,) = history_of(client, "W_BOX")
    assert entry["expires_at"] is None
    assert server_kb.next_expiry() is None


def test_a_revision_gives_each_model_its_own_edit(client: TestClient) -> None:
    ok(client.post("/models/myself/statements", json={"add": ["PATRICK rdf:type Human"]}))
    response = client.post(
        "/revisions",
        json={
            "changes": {
                "myself": {"add": ["W_BOX isIn PINK_TRASHBIN"]},
                "PATRICK": {"add": ["W_BOX isOn TABLE", "B_BOX hasKnownLocation false"]},
            }
        },
    )
    body = ok(response)
    assert set(body["changes"]) == {"myself", "PATRICK"}
    assert find(client, ["W_BOX isAt ?w"]) == [{"w": "PINK_TRASHBIN"}]
    assert find(client, ["W_BOX isAt ?w"], model="PATRICK") == [{"w": "TABLE"}]


def test_a_revision_with_one_bad_statement_changes_no_model(client: TestClient) -> None:
    ok(client.post("/models/myself/statements", json={"add": ["PATRICK rdf:type Human"]}))
    before = (facts(client), facts(client, "PATRICK"))
    response = client.post(
        "/revisions",
        json={"changes": {"myself": {"add": ["A isOn B"]}, "PATRICK": {"add": ["A isOn"]}}},
    )
    body = error(response, 400, "parse_error")
    assert body["detail"]["field"] == "PATRICK.add"
    assert (facts(client), facts(client, "PATRICK")) == before


# --- ill-typed literals -----------------------------------------------------------------------

#: literals whose text is no value of their XSD datatype (the ontology's ranges among them:
#: hasKnownLocation is an xsd:boolean)
ILL_TYPED = [
    ('W_BOX hasKnownLocation "maybe"^^xsd:boolean', "xsd:boolean"),
    ('W_BOX hasKnownLocation "TRUE"^^xsd:boolean', "xsd:boolean"),
    ('W_BOX hasWeight "heavy"^^xsd:integer', "xsd:integer"),
    ('W_BOX hasWeight "1.5"^^xsd:integer', "xsd:integer"),
    ('W_BOX hasWeight " 1"^^xsd:integer', "xsd:integer"),
    ('W_BOX hasWeight "300"^^xsd:unsignedByte', "xsd:unsignedByte"),
    ('W_BOX hasWeight "-1"^^xsd:nonNegativeInteger', "xsd:nonNegativeInteger"),
    ('W_BOX hasWeight "99999999999"^^xsd:int', "xsd:int"),
    ('W_BOX hasWeight "1e3"^^xsd:decimal', "xsd:decimal"),
    ('W_BOX hasWeight "one"^^xsd:double', "xsd:double"),
    ('W_BOX hasWeight "nan"^^xsd:float', "xsd:float"),
    ('W_BOX seenAt "2012-02-30T10:00:00"^^xsd:dateTime', "xsd:dateTime"),
    ('W_BOX seenAt "yesterday"^^xsd:dateTime', "xsd:dateTime"),
    ('W_BOX seenAt "2011-02-29"^^xsd:date', "xsd:date"),
    ('W_BOX hasColor "a\\u0000b"', "xsd:string"),
    ('W_BOX hasColor "white\\u0000"@en', "rdf:langString"),
]


@pytest.mark.parametrize(("statement", "datatype"), ILL_TYPED)
def test_an_ill_typed_literal_is_400_naming_the_statement_and_the_datatype(
    scene: TestClient, statement: str, datatype: str
) -> None:
    client = scene
    before = snapshot(client)

    response = client.post(
        "/models/myself/statements", json={"add": ["B_BOX isOn TABLE", statement]}
    )

    body = error(response, 400, "ill_typed_literal")
    assert body["detail"]["statement"] == statement
    assert body["detail"]["datatype"] == datatype
    assert (body["detail"]["field"], body["detail"]["index"]) == ("add", 1)
    assert repr(statement) in body["message"] and datatype in body["message"]
    assert snapshot(client) == before
    assert ok(client.get("/models/myself/consistency"))["consistent"]


def test_an_ill_typed_update_or_revision_item_changes_no_model(scene: TestClient) -> None:
    client = scene
    add(client, ["B_BOX hasKnownLocation true"])
    before = snapshot(client)

    update = client.post(
        "/models/all/statements",
        json={"update": ['B_BOX hasKnownLocation "maybe"^^xsd:boolean']},
    )
    revised = client.post(
        "/revisions",
        json={
            "changes": {
                "myself": {"add": ["W_BOX isOn TABLE"]},
                "PATRICK": {"update": ['B_BOX hasKnownLocation "maybe"^^xsd:boolean']},
            }
        },
    )

    error(update, 400, "ill_typed_literal")
    body = error(revised, 400, "ill_typed_literal")
    assert body["detail"]["field"] == "PATRICK.update"
    assert snapshot(client) == before
    assert values(client, "B_BOX hasKnownLocation ?v", "v") == {True}


@pytest.mark.parametrize(
    "statement",
    [
        'W_BOX hasKnownLocation "1"^^xsd:boolean',
        'W_BOX hasWeight "+042"^^xsd:integer',
        'W_BOX hasWeight "255"^^xsd:unsignedByte',
        'W_BOX hasWeight "-INF"^^xsd:double',
        'W_BOX hasWeight ".5"^^xsd:decimal',
        'W_BOX seenAt "2012-02-29T24:00:00Z"^^xsd:dateTime',
        'W_BOX seenAt "2012-09-10+02:00"^^xsd:date',
        'W_BOX hasColor "white"^^xsd:string',
        'W_BOX hasShape "anything"^^<http://example.org/shape>',  # no XSD type: any text
    ],
)
def test_a_well_typed_literal_is_taken(client: TestClient, statement: str) -> None:
    ok(client.post("/models/myself/statements", json={"add": [statement]}))
    assert len(facts(client, inferred=False)) == 2  # with the seed fact


def test_a_pattern_may_name_an_ill_typed_literal_and_matches_nothing(client: TestClient) -> None:
    pattern = 'W_BOX hasKnownLocation "maybe"^^xsd:boolean'
    assert find(client, [pattern]) == []
    assert not holds(client, [pattern])
    ok(client.post("/models/myself/statements", json={"remove": [pattern]}))
