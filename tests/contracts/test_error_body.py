"""The error body: ``{"error", "message", "detail"}``, always encodable as JSON in UTF-8."""

from __future__ import annotations

import json

from contracts.error_body import body, body_of, schema_body, wire_safe, wire_text
from contracts.errors import NotFound


def test_an_error_body_writes_out_what_utf8_json_cannot_carry() -> None:
    made = body(
        "parse_error",
        "cannot parse 'x\ud800'",
        {"statement": "x\ud800", "\udfff": ["\ud800", 1.5, float("nan")], "ok": "été"},
    )

    assert made == {
        "error": "parse_error",
        "message": "cannot parse 'x\\ud800'",
        "detail": {"statement": "x\\ud800", "\\udfff": ["\\ud800", 1.5, "nan"], "ok": "été"},
    }
    json.dumps(made, ensure_ascii=False).encode("utf-8")


def test_the_body_of_an_error_is_its_kind_message_and_detail() -> None:
    error = NotFound("no model named 'BOB'", model="BOB")

    assert body_of(error) == {
        "error": "not_found",
        "message": "no model named 'BOB'",
        "detail": {"model": "BOB"},
    }


def test_text_that_utf8_can_carry_is_left_as_it_is() -> None:
    assert wire_text("été ✓") == "été ✓"
    assert wire_safe({"a": (1, "b", float("inf"), None)}) == {"a": [1, "b", "inf", None]}


def test_a_schema_error_names_each_field_dotted_and_its_problem() -> None:
    made = schema_body(
        [
            {"loc": ("body", "add", 0), "msg": "Input should be a valid string"},
            {"loc": ("query", "direct"), "msg": "Input should be a valid boolean"},
        ]
    )

    assert made["error"] == "schema"
    assert made["detail"] == [
        {"field": "body.add.0", "problem": "Input should be a valid string"},
        {"field": "query.direct", "problem": "Input should be a valid boolean"},
    ]
    assert made["message"] == (
        "invalid request: body.add.0: Input should be a valid string; "
        "query.direct: Input should be a valid boolean"
    )
