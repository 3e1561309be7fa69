"""A body is checked before any route reads it: its size (413), on a JSON route its media type
(415), its encoding (400) and its depth (400)."""

from __future__ import annotations

from fastapi.testclient import TestClient

from serving.body_limit import encoding_error, is_json_media_type, media_type_error
from tests.serving.conftest import MAX_BYTES, MAX_DEPTH

JSON = {"content-type": "application/json"}


def test_a_body_over_the_limit_is_413_naming_the_limit_and_the_size(client: TestClient) -> None:
    response = client.post("/notes", content=b'{"text": "' + b"x" * MAX_BYTES + b'"}', headers=JSON)

    assert response.status_code == 413
    assert response.json()["error"] == "too_large"
    assert response.json()["detail"] == {"limit_bytes": MAX_BYTES, "size_bytes": MAX_BYTES + 12}


def test_a_body_within_the_limits_reaches_the_route(client: TestClient) -> None:
    response = client.post("/notes", json={"text": "hello"})

    assert (response.status_code, response.json()) == (200, {"got": "hello"})


def test_a_body_not_sent_as_json_to_a_json_route_is_415_naming_its_type(
    client: TestClient,
) -> None:
    response = client.post(
        "/notes", content=b'{"text": "hi"}', headers={"content-type": "text/plain"}
    )

    assert response.status_code == 415
    assert response.json()["error"] == "unsupported_media_type"
    assert response.json()["detail"] == {
        "content_type": "text/plain",
        "accepted": ["application/json", "application/*+json"],
    }


def test_a_route_that_takes_no_json_keeps_its_own_media_types(client: TestClient) -> None:
    response = client.put("/raw", content=b"anything", headers={"content-type": "text/plain"})

    assert (response.status_code, response.json()) == (200, {"raw": "taken"})


def test_a_json_body_that_is_not_text_is_400_naming_the_byte(client: TestClient) -> None:
    response = client.post("/notes", content=b'{"text": "\xff"}', headers=JSON)

    assert response.status_code == 400
    assert response.json()["error"] == "invalid_encoding"
    assert response.json()["detail"]["encoding"] == "UTF-8"
    assert response.json()["detail"]["byte_offset"] == 10


def test_a_json_body_nested_past_the_depth_is_400_naming_the_limit(client: TestClient) -> None:
    deep = "[" * (MAX_DEPTH + 1) + "]" * (MAX_DEPTH + 1)
    response = client.post("/notes", content=deep.encode(), headers=JSON)

    assert response.status_code == 400
    assert response.json()["error"] == "json_too_deep"
    assert response.json()["detail"] == {"max_json_depth": MAX_DEPTH}


def test_json_media_types_are_json_and_others_not() -> None:
    assert is_json_media_type(b"application/json; charset=utf-8")
    assert is_json_media_type(b"application/ld+json")
    assert not is_json_media_type(b"application/x-www-form-urlencoded")
    assert not is_json_media_type(None)
    assert media_type_error(None).detail["content_type"] is None
    assert encoding_error(b'{"a": "\xc3\xa9"}') is None
