"""HEAD is answered wherever GET is: the same status and headers, no body."""

from __future__ import annotations

from fastapi.testclient import TestClient


def test_head_answers_like_get_without_the_body(client: TestClient) -> None:
    got, head = client.get("/thing"), client.head("/thing")

    assert head.status_code == got.status_code == 200
    assert head.content == b""
    assert head.headers["content-length"] == got.headers["content-length"]


def test_head_on_a_path_without_get_is_405_as_get_is(client: TestClient) -> None:
    assert client.head("/notes").status_code == client.get("/notes").status_code == 405
    assert client.head("/nowhere").status_code == 404
