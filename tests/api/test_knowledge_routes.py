"""Describing resources over the wire: about, lookup, labels, the class hierarchy, and the
categorisation that tells objects apart ("which box? the white one")."""

from __future__ import annotations

from urllib.parse import quote

import pytest
from fastapi.testclient import TestClient

from tests.api.rest import SCENE, add, error, ok


@pytest.fixture
def scene(client: TestClient) -> TestClient:
    add(client, SCENE)
    add(client, ["W_BOX isOn TABLE", "B_BOX isOn TABLE", 'W_BOX rdfs:label "boîte blanche"@fr'])
    return client


# --- about ------------------------------------------------------------------------------------


def test_about_lists_every_fact_in_which_the_term_appears(scene: TestClient) -> None:
    body = ok(scene.get("/models/myself/about/W_BOX"))

    assert body["term"] == "W_BOX"
    statements = body["statements"]
    assert statements == sorted(statements)
    assert {
        "W_BOX isOn TABLE",
        "W_BOX isAt TABLE",
        "TABLE isUnder W_BOX",
        "W_BOX rdf:type Container",
        'W_BOX hasColor "white"',
    } <= set(statements)
    assert not any("B_BOX" in s for s in statements)


def test_about_takes_a_full_iri(scene: TestClient) -> None:
    iri = quote("<http://kb.openrobots.org#W_BOX>", safe="")

    body = ok(scene.get(f"/models/myself/about/{iri}"))

    assert "W_BOX isOn TABLE" in body["statements"]


def test_about_in_an_agents_model_knows_only_what_the_agent_believes(scene: TestClient) -> None:
    error(scene.get("/models/PATRICK/about/W_BOX"), 404, "unknown_term")

    add(scene, ["W_BOX isOn TABLE"], model="PATRICK")

    assert "W_BOX isOn TABLE" in ok(scene.get("/models/PATRICK/about/W_BOX"))["statements"]
    assert (
        'W_BOX hasColor "white"' not in ok(scene.get("/models/PATRICK/about/W_BOX"))["statements"]
    )


def test_about_an_unknown_term_is_404(scene: TestClient) -> None:
    body = error(scene.get("/models/myself/about/NOTHING"), 404, "unknown_term")

    assert body["detail"] == {"term": "NOTHING"}


def test_about_a_term_that_is_no_term_is_400(scene: TestClient) -> None:
    error(scene.get(f"/models/myself/about/{quote('?x', safe='')}"), 400, "invalid_statement")
    error(scene.get(f"/models/myself/about/{quote('<W BOX', safe='')}"), 400, "parse_error")


def test_about_in_an_unknown_model_is_404(scene: TestClient) -> None:
    error(scene.get("/models/NOBODY/about/W_BOX"), 404, "unknown_model")


# --- lookup and labels ------------------------------------------------------------------------


def test_lookup_by_label_gives_the_id_the_kind_and_the_label(scene: TestClient) -> None:
    body = ok(scene.get("/models/myself/lookup", params={"q": "white box"}))

    assert body == {"results": [{"id": "W_BOX", "kind": "instance", "label": "white box"}]}


def test_lookup_by_id(scene: TestClient) -> None:
    rows = ok(scene.get("/models/myself/lookup", params={"q": "isOn"}))["results"]

    assert rows == [{"id": "isOn", "kind": "object_property", "label": "is on"}]


def test_lookup_of_a_class_and_of_a_datatype_property(scene: TestClient) -> None:
    box = ok(scene.get("/models/myself/lookup", params={"q": "Box"}))["results"]
    color = ok(scene.get("/models/myself/lookup", params={"q": "hasColor"}))["results"]

    assert box == [{"id": "Box", "kind": "class", "label": "box"}]
    assert color == [{"id": "hasColor", "kind": "datatype_property", "label": "has color"}]


def test_lookup_with_a_typo_finds_close_matches(scene: TestClient) -> None:
    rows = ok(scene.get("/models/myself/lookup", params={"q": "whte box"}))["results"]

    assert rows[0]["id"] == "W_BOX"


def test_lookup_of_nothing_known_is_empty(scene: TestClient) -> None:
    rows = ok(scene.get("/models/myself/lookup", params={"q": "zzzzqqqq"}))["results"]

    assert rows == []


def test_lookup_needs_q(scene: TestClient) -> None:
    problems = error(scene.get("/models/myself/lookup"), 422, "schema")["detail"]

    assert [p["field"] for p in problems] == ["query.q"]


def test_label_in_the_asked_language(scene: TestClient) -> None:
    english = ok(scene.get("/models/myself/label/W_BOX"))
    french = ok(scene.get("/models/myself/label/W_BOX", params={"lang": "fr"}))

    assert english == {"term": "W_BOX", "label": "white box"}
    assert french == {"term": "W_BOX", "label": "boîte blanche"}


def test_label_of_a_term_without_one_is_its_short_name(scene: TestClient) -> None:
    assert ok(scene.get("/models/myself/label/TABLE")) == {"term": "TABLE", "label": "TABLE"}


def test_label_of_an_unknown_term_is_404(scene: TestClient) -> None:
    error(scene.get("/models/myself/label/NOTHING"), 404, "unknown_term")


# --- the class hierarchy ----------------------------------------------------------------------


def test_classes_of_an_instance(scene: TestClient) -> None:
    every = ok(scene.get("/models/myself/classes/W_BOX"))
    direct = ok(scene.get("/models/myself/classes/W_BOX", params={"direct": "true"}))

    assert every["term"] == "W_BOX"
    assert {"Box", "Container", "PhysicalObject"} <= set(every["classes"])
    assert every["classes"] == sorted(every["classes"])
    assert "owl:Thing" not in every["classes"]
    assert direct == {"term": "W_BOX", "classes": ["Box"]}


def test_instances_of_a_class(scene: TestClient) -> None:
    containers = ok(scene.get("/models/myself/instances/Container"))
    direct = ok(scene.get("/models/myself/instances/Container", params={"direct": "true"}))

    assert containers == {"class": "Container", "instances": ["B_BOX", "PINK_TRASHBIN", "W_BOX"]}
    assert direct == {"class": "Container", "instances": []}


def test_superclasses_and_subclasses(scene: TestClient) -> None:
    supers = ok(scene.get("/models/myself/superclasses/Box"))
    direct_supers = ok(scene.get("/models/myself/superclasses/Box", params={"direct": "true"}))
    subs = ok(scene.get("/models/myself/subclasses/Container"))

    assert supers["class"] == "Box"
    assert {"Container", "PhysicalObject"} <= set(supers["classes"])
    assert "owl:Thing" not in supers["classes"]
    assert direct_supers == {"class": "Box", "classes": ["Container"]}
    assert subs == {"class": "Container", "classes": ["Box", "Trashbin"]}


def test_the_hierarchy_of_an_unknown_class_is_404(scene: TestClient) -> None:
    for route in ("classes", "instances", "superclasses", "subclasses"):
        error(scene.get(f"/models/myself/{route}/NOTHING"), 404, "unknown_term")


def test_direct_must_be_a_boolean(scene: TestClient) -> None:
    response = scene.get("/models/myself/classes/W_BOX", params={"direct": "maybe"})

    assert [p["field"] for p in error(response, 422, "schema")["detail"]] == ["query.direct"]


# --- categorisation ---------------------------------------------------------------------------


def test_similarities_of_two_boxes(scene: TestClient) -> None:
    body = ok(scene.get("/models/myself/similarities", params={"a": "W_BOX", "b": "B_BOX"}))

    assert body == {
        "similarities": [
            {"property": "isAt", "value": "TABLE"},
            {"property": "isOn", "value": "TABLE"},
            {"property": "rdf:type", "value": "Box"},
        ]
    }


def test_differences_of_two_boxes(scene: TestClient) -> None:
    body = ok(scene.get("/models/myself/differences", params={"a": "W_BOX", "b": "B_BOX"}))

    assert body == {
        "differences": [
            {"property": "hasColor", "values": {"W_BOX": ["white"], "B_BOX": ["black"]}}
        ]
    }


def test_differences_of_a_box_and_a_trashbin_are_their_kinds(scene: TestClient) -> None:
    body = ok(scene.get("/models/myself/differences", params={"a": "W_BOX", "b": "PINK_TRASHBIN"}))

    assert {
        "property": "rdf:type",
        "values": {"W_BOX": ["Box"], "PINK_TRASHBIN": ["Trashbin"]},
    } in body["differences"]


def test_similarities_need_both_terms(scene: TestClient) -> None:
    response = scene.get("/models/myself/similarities", params={"a": "W_BOX"})

    assert [p["field"] for p in error(response, 422, "schema")["detail"]] == ["query.b"]


def test_similarities_with_an_unknown_term_is_404(scene: TestClient) -> None:
    response = scene.get("/models/myself/similarities", params={"a": "W_BOX", "b": "NOTHING"})

    error(response, 404, "unknown_term")


def test_discriminate_tells_the_boxes_apart_by_colour(scene: TestClient) -> None:
    body = ok(scene.post("/models/myself/discriminate", json={"candidates": ["W_BOX", "B_BOX"]}))

    assert body == {
        "complete": ["hasColor"],
        "partial": [],
        "values": {"hasColor": {"W_BOX": ["white"], "B_BOX": ["black"]}},
    }


def test_discriminate_with_partial_properties_lists_them_with_their_values(
    scene: TestClient,
) -> None:
    body = ok(
        scene.post(
            "/models/myself/discriminate",
            json={"candidates": ["W_BOX", "B_BOX", "PINK_TRASHBIN"]},
        )
    )

    assert body["complete"] == []
    assert set(body["partial"]) == {"hasColor", "rdf:type", "isOn", "isAt"}
    assert list(body["values"]) == body["complete"] + body["partial"]
    assert body["values"]["rdf:type"] == {
        "W_BOX": ["Box"],
        "B_BOX": ["Box"],
        "PINK_TRASHBIN": ["Trashbin"],
    }
    assert body["values"]["hasColor"]["PINK_TRASHBIN"] == []


def test_discriminate_needs_two_candidates(scene: TestClient) -> None:
    response = scene.post("/models/myself/discriminate", json={"candidates": ["W_BOX", "W_BOX"]})

    error(response, 400, "invalid_argument")


def test_discriminate_with_a_misspelled_field_is_422(scene: TestClient) -> None:
    response = scene.post("/models/myself/discriminate", json={"candidate": ["W_BOX", "B_BOX"]})

    fields = {p["field"] for p in error(response, 422, "schema")["detail"]}
    assert fields == {"body.candidate", "body.candidates"}
