"""A find's REST answer built from memoised rows is the bytes its schema's encoding gives."""

from __future__ import annotations

import json
from collections.abc import Mapping, Sequence

import pydantic_core
import pytest
from hypothesis import given
from hypothesis import strategies as st

from api import results_json, terms
from oro_server.namespaces import XSD
from oro_server.types import BlankNode, Literal, NamedNode, Term

ORO = "http://kb.openrobots.org#"

#: quotes, escapes, control and non-ASCII characters (an alphabet: no Unicode table to build)
_text = st.text(alphabet='ab é"\\\n\t\x00💡\u2028', max_size=12)
_XSD = {name: NamedNode(XSD + name) for name in ("integer", "double", "boolean", "date")}
_terms: st.SearchStrategy[Term] = st.one_of(
    st.sampled_from(["ball", "W_BOX", "a1", "é_ü"]).map(lambda n: NamedNode(ORO + n)),
    st.just(NamedNode("http://x.org/b")),
    _text.map(Literal),
    st.tuples(_text, st.sampled_from(["en", "fr"])).map(lambda t: Literal(t[0], language=t[1])),
    st.integers(-(10**20), 10**20).map(lambda i: Literal(str(i), datatype=_XSD["integer"])),
    st.floats().map(lambda f: Literal(repr(f), datatype=_XSD["double"])),  # NaN, inf included
    st.sampled_from(["true", "0"]).map(lambda b: Literal(b, datatype=_XSD["boolean"])),
    st.just(Literal("2024-01-02", datatype=_XSD["date"])),
    st.builds(BlankNode),
)
_names = st.sampled_from(["x", "y", "ünï", 'q"uote'])
_rows = st.lists(st.dictionaries(_names, _terms, max_size=2), max_size=6)


def _schema_bytes(rows: Sequence[Mapping[str, Term]]) -> bytes:
    document = {"results": [terms.binding(row) for row in rows]}
    return pydantic_core.to_json(document, inf_nan_mode="strings")


@given(_rows, _rows)
def test_the_bytes_are_the_schemas_encoding_find_after_find(
    first: list[dict[str, Term]], second: list[dict[str, Term]]
) -> None:
    for rows in (first, second, first + second):  # later finds read rows earlier ones kept
        assert results_json.results_json(rows) == _schema_bytes(rows)


def test_a_growing_one_column_find_reads_as_its_rows() -> None:
    boxes = [NamedNode(f"{ORO}box{i}") for i in range(5)]
    for n in range(1, 6):
        body = json.loads(results_json.results_json([{"x": b} for b in boxes[:n]]))
        assert body == {"results": [{"x": f"box{i}"} for i in range(n)]}


def test_a_full_memo_starts_again_and_answers_alike(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setattr(results_json, "KEPT", 2)
    rows: list[dict[str, Term]] = [{"x": NamedNode(f"{ORO}t{i}")} for i in range(7)]
    assert results_json.results_json(rows) == _schema_bytes(rows)
    assert results_json.results_json(rows[::-1]) == _schema_bytes(rows[::-1])
    assert len(results_json._ONE_COLUMN["x"]) <= 2
    assert len(results_json._VALUES) <= 2
