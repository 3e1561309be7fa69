"""Asking models over the wire: find (solutions of patterns) and check (do statements hold)."""

from __future__ import annotations

import pytest
from fastapi.testclient import TestClient

from tests.api.rest import SCENE, add, error, find, holds, ok


@pytest.fixture
def table_scene(client: TestClient) -> TestClient:
    add(client, SCENE)
    add(client, ["W_BOX isOn TABLE", "B_BOX isOn TABLE", "myself sees W_BOX"])
    return client


def test_find_answers_the_selected_variables(table_scene: TestClient) -> None:
    rows = find(table_scene, ["?x isAt TABLE", "?x hasColor ?c"], vars=["x"])

    assert sorted(rows, key=str) == [{"x": "B_BOX"}, {"x": "W_BOX"}]


def test_find_without_vars_answers_every_named_variable(table_scene: TestClient) -> None:
    rows = find(table_scene, ["?x isAt TABLE", "?x hasColor ?c"])

    assert sorted(rows, key=str) == [{"c": "black", "x": "B_BOX"}, {"c": "white", "x": "W_BOX"}]


def test_find_never_answers_the_stars(table_scene: TestClient) -> None:
    rows = find(table_scene, ["?x isOn *"])

    assert sorted(rows, key=str) == [{"x": "B_BOX"}, {"x": "W_BOX"}]


def test_find_with_filters(table_scene: TestClient) -> None:
    rows = find(table_scene, ["?x isAt TABLE"], filters=["?x != :W_BOX"])

    assert rows == [{"x": "B_BOX"}]


def test_find_answers_literals_as_json_values(client: TestClient) -> None:
    add(client, ['W_BOX hasColor "white"', "W_BOX hasKnownLocation true", "W_BOX weighs 1.5"])

    rows = find(client, ["W_BOX ?p ?v"], filters=["?p != rdf:type"])

    assert {(r["p"], r["v"]) for r in rows} == {
        ("hasColor", "white"),
        ("hasKnownLocation", True),
        ("weighs", 1.5),
    }


def test_find_in_another_agents_model(table_scene: TestClient) -> None:
    client = table_scene
    add(client, ["W_BOX isOn TABLE"], model="PATRICK")

    assert find(client, ["?x isAt TABLE"], model="PATRICK") == [{"x": "W_BOX"}]
    assert find(client, ["?x isAt TABLE"], model="BOB") == []


def test_find_that_matches_nothing_is_empty(table_scene: TestClient) -> None:
    assert find(table_scene, ["?x isIn PINK_TRASHBIN"]) == []


def test_find_selecting_an_unknown_variable_is_named(table_scene: TestClient) -> None:
    response = table_scene.post(
        "/models/myself/find", json={"patterns": ["?x isAt TABLE"], "vars": ["y"]}
    )

    detail = error(response, 400, "invalid_argument")["detail"]
    assert detail["field"] == "vars"
    assert detail["variable"] == "y"


def test_a_bad_pattern_is_named(table_scene: TestClient) -> None:
    response = table_scene.post(
        "/models/myself/find", json={"patterns": ["?x isAt TABLE", "?x isAt"]}
    )

    detail = error(response, 400, "parse_error")["detail"]
    assert detail["field"] == "patterns"
    assert detail["index"] == 1


def test_a_bad_filter_is_named(table_scene: TestClient) -> None:
    response = table_scene.post(
        "/models/myself/find", json={"patterns": ["?x isAt TABLE"], "filters": ["?x !!= 3"]}
    )

    detail = error(response, 400, "filter_error")["detail"]
    assert detail["index"] == 0


def test_find_needs_a_pattern(table_scene: TestClient) -> None:
    response = table_scene.post("/models/myself/find", json={"patterns": []})

    assert error(response, 400, "invalid_argument")["detail"]["field"] == "patterns"


def test_find_in_an_unknown_model_is_404(table_scene: TestClient) -> None:
    response = table_scene.post("/models/NOBODY/find", json={"patterns": ["?x isAt TABLE"]})

    assert error(response, 404, "unknown_model")["detail"] == {"model": "NOBODY"}


def test_find_with_a_misspelled_field_is_422(table_scene: TestClient) -> None:
    response = table_scene.post(
        "/models/myself/find", json={"patterns": ["?x isAt TABLE"], "filter": ["?x != :A"]}
    )

    problems = error(response, 422, "schema")["detail"]
    assert [p["field"] for p in problems] == ["body.filter"]


def test_find_with_one_string_instead_of_a_list_is_422(table_scene: TestClient) -> None:
    response = table_scene.post("/models/myself/find", json={"patterns": "?x isAt TABLE"})

    assert [p["field"] for p in error(response, 422, "schema")["detail"]] == ["body.patterns"]


def test_check_of_asserted_and_inferred_statements(table_scene: TestClient) -> None:
    client = table_scene

    assert holds(client, ["W_BOX isOn TABLE"])
    assert holds(client, ["W_BOX isAt TABLE", "TABLE isUnder W_BOX", "W_BOX rdf:type Container"])
    assert holds(client, ["W_BOX isVisibleBy myself"])
    assert not holds(client, ["W_BOX isIn PINK_TRASHBIN"])
    assert not holds(client, ["W_BOX isAt TABLE", "W_BOX isIn PINK_TRASHBIN"])


def test_check_with_variables_asks_whether_anything_matches(table_scene: TestClient) -> None:
    client = table_scene

    assert holds(client, ["?x isAt TABLE", '?x hasColor "white"'])
    assert holds(client, ["* isOn TABLE"])
    assert not holds(client, ["?x isIn PINK_TRASHBIN"])


def test_check_in_an_agents_model(table_scene: TestClient) -> None:
    client = table_scene

    assert not holds(client, ["W_BOX isOn TABLE"], model="PATRICK")
    assert holds(client, ["myself owl:sameAs PATRICK"], model="PATRICK")


def test_check_of_a_bad_statement_is_named(table_scene: TestClient) -> None:
    response = table_scene.post(
        "/models/myself/check", json={"statements": ["W_BOX isOn TABLE", "W_BOX"]}
    )

    detail = error(response, 400, "parse_error")["detail"]
    assert (detail["field"], detail["index"]) == ("statements", 1)


def test_check_in_an_unknown_model_is_404(table_scene: TestClient) -> None:
    for statement in ("W_BOX isOn TABLE", "?x isOn TABLE"):
        response = table_scene.post("/models/NOBODY/check", json={"statements": [statement]})
        error(response, 404, "unknown_model")


def test_check_answers_holds(table_scene: TestClient) -> None:
    body = ok(table_scene.post("/models/myself/check", json={"statements": ["W_BOX isOn TABLE"]}))

    assert body == {"holds": True}
