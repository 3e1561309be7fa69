"""The limits every layer shares: their defaults, and the JSON depth check every server makes
before a parser sees a document."""

from __future__ import annotations

import json

import pytest
from hypothesis import given
from hypothesis import strategies as st

from contracts.limits import DEFAULT_MAX_JSON_DEPTH, MAX_URL_BYTES, json_too_deep


def test_the_shared_limits_are_what_the_servers_document() -> None:
    assert DEFAULT_MAX_JSON_DEPTH == 64
    assert MAX_URL_BYTES == 65_535  # httptools' own: docs/http-api.md names it


def test_a_document_at_the_default_depth_passes_and_one_level_more_does_not() -> None:
    at = "[" * DEFAULT_MAX_JSON_DEPTH + "]" * DEFAULT_MAX_JSON_DEPTH

    assert json_too_deep(at, DEFAULT_MAX_JSON_DEPTH) is None
    assert json_too_deep(f"[{at}]", DEFAULT_MAX_JSON_DEPTH) is not None


@pytest.mark.parametrize(
    ("document", "too_deep"),
    [
        ("[]", False),
        ("[[[]]]", False),
        ("[[[[]]]]", True),
        ('{"a": {"b": {"c": {}}}}', True),
        ('["[[[[[[", "]]]]]]]", "\\"[[[[[["]', False),
        ('[[["\\\\"], [[]]]]', True),
        ("[[[]]][[[]]][[[]]]", False),  # siblings do not add up
        ("[[[[", True),  # not JSON: too deep all the same
        ('"[[[[[[[["', False),
        ("no json at all {{{{", True),
    ],
)
def test_json_too_deep_counts_levels_outside_strings(document: str, too_deep: bool) -> None:
    for sent in (document, document.encode(), document.encode("utf-16")):
        refused = json_too_deep(sent, 3)
        assert (refused is not None) == too_deep, sent
        if refused is not None:
            assert (refused.status, refused.kind) == (400, "json_too_deep")
            assert refused.detail["max_json_depth"] == 3


def _depth(value: object) -> int:
    if isinstance(value, dict):
        return 1 + max((_depth(v) for v in value.values()), default=0)
    if isinstance(value, list):
        return 1 + max((_depth(v) for v in value), default=0)
    return 0


_TRICKY_TEXT = st.text(alphabet='[]{}"\\\\ab:,é\ud7ff', max_size=8)
_DOCUMENTS = st.recursive(
    st.none() | st.integers() | _TRICKY_TEXT,
    lambda children: (
        st.lists(children, max_size=3) | st.dictionaries(_TRICKY_TEXT, children, max_size=3)
    ),
    max_leaves=30,
)


@given(document=_DOCUMENTS, limit=st.integers(1, 8), ascii_only=st.booleans())
def test_json_too_deep_agrees_with_the_documents_depth(
    document: object, limit: int, ascii_only: bool
) -> None:
    text = json.dumps(document, ensure_ascii=ascii_only)
    for given_as in (text, text.encode(), text.encode("utf-16")):
        assert (json_too_deep(given_as, limit) is not None) == (_depth(document) > limit)
