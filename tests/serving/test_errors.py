"""Every error a server raises is answered at its class's status, in the one error body; an
unknown path is 404 and a wrong method 405 naming the methods the path takes."""

from __future__ import annotations

import logging

import pytest
from fastapi.testclient import TestClient

from contracts.errors import OroError, Unauthorized
from serving.errors import response_of


@pytest.mark.parametrize(
    ("which", "status", "kind"),
    [("conflict", 409, "conflict"), ("later", 503, "unavailable"), ("plain", 500, "error")],
)
def test_an_error_is_answered_at_its_classs_status_with_its_body(
    client: TestClient, which: str, status: int, kind: str
) -> None:
    response = client.get(f"/refused/{which}")

    assert response.status_code == status
    assert response.json()["error"] == kind
    assert set(response.json()) == {"error", "message", "detail"}


def test_an_errors_detail_is_in_its_body(client: TestClient) -> None:
    assert client.get("/refused/conflict").json() == {
        "error": "conflict",
        "message": "the thing is taken",
        "detail": {"thing": "T"},
    }


def test_a_server_error_is_logged_with_the_request(
    client: TestClient, caplog: pytest.LogCaptureFixture
) -> None:
    with caplog.at_level(logging.ERROR, logger="serving.errors"):
        client.get("/refused/later")
        client.get("/refused/conflict")

    assert [record.getMessage() for record in caplog.records] == ["GET /refused/later: not now"]


def test_a_401_names_the_scheme_it_takes() -> None:
    response = response_of(Unauthorized("a token, please"))

    assert response.status_code == 401
    assert response.headers["www-authenticate"] == "Bearer"
    assert response_of(OroError("x")).headers.get("www-authenticate") is None


def test_a_request_that_does_not_fit_its_schema_is_422_naming_the_field(
    client: TestClient,
) -> None:
    response = client.post("/notes", json={"text": 3})

    assert response.status_code == 422
    assert response.json()["error"] == "schema"
    assert [p["field"] for p in response.json()["detail"]] == ["body.text"]


def test_an_unknown_path_is_404_naming_it(client: TestClient) -> None:
    response = client.get("/nowhere")

    assert response.status_code == 404
    assert (response.json()["error"], response.json()["detail"]) == (
        "not_found",
        {"path": "/nowhere"},
    )


def test_a_wrong_method_is_405_with_allow_naming_every_method_of_the_path(
    client: TestClient,
) -> None:
    response = client.delete("/thing")

    assert response.status_code == 405
    assert response.headers["allow"] == "GET, HEAD"
    assert response.json()["detail"]["allowed"] == ["GET", "HEAD"]
    assert "DELETE" in response.json()["message"]
