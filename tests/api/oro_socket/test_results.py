"""A one-column find's JSON built at once from its terms reads as the rows, encoded, read."""

from __future__ import annotations

import json

import pytest
from hypothesis import given
from hypothesis import strategies as st

from api.oro_socket import framing, results
from oro_server.namespaces import XSD
from oro_server.types import BlankNode, Literal, NamedNode, Term

ORO = "http://kb.openrobots.org#"

#: quotes, escapes, control and non-ASCII characters (an alphabet: no Unicode table to build)
_text = st.text(alphabet='ab é"\\\n\t\x00💡\u2028#', max_size=12)
_XSD = {name: NamedNode(XSD + name) for name in ("integer", "double", "boolean", "date")}
_terms: st.SearchStrategy[Term] = st.one_of(
    st.sampled_from(["ball", "W_BOX", "a1", "x_y"]).map(lambda n: NamedNode(ORO + n)),
    st.sampled_from(
        [NamedNode("http://www.w3.org/2002/07/owl#Thing"), NamedNode("http://x.org/b")]
    ),
    _text.map(Literal),
    st.tuples(_text, st.sampled_from(["en", "fr"])).map(lambda t: Literal(t[0], language=t[1])),
    st.integers(-(10**20), 10**20).map(lambda i: Literal(str(i), datatype=_XSD["integer"])),
    st.floats(allow_nan=False, allow_infinity=False).map(
        lambda f: Literal(repr(f), datatype=_XSD["double"])
    ),
    st.sampled_from(["true", "false", "1", "0"]).map(
        lambda b: Literal(b, datatype=_XSD["boolean"])
    ),
    st.just(Literal("2024-01-02", datatype=_XSD["date"])),
    st.builds(BlankNode),
)
_keys = st.sampled_from(["x", "__abc", "y"])
_bindings = st.lists(st.dictionaries(_keys, _terms, max_size=2), max_size=8)


@given(_bindings, st.sampled_from(["x", "__abc"]))
def test_the_json_of_one_column_reads_as_its_rows(
    bindings: list[dict[str, Term]], variable: str
) -> None:
    shape = results.projection([variable])
    text = results.rows_json(shape, bindings)
    assert text is not None
    assert text == framing._ENCODER.encode(shape.rows(bindings))  # the same text, byte for byte
    line = framing.ok(framing.Json(text)).split(b"\n")[1]
    assert json.loads(line) == shape.rows(bindings)


def test_several_columns_are_left_to_the_rows() -> None:
    assert results.rows_json(results.projection(["x", "y"]), [{}]) is None


def test_a_memo_full_of_keys_starts_again_and_answers_alike(
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    # each variable a client names is a key of the memo: a client naming ever new ones must
    # not grow the server without end
    monkeypatch.setattr(results, "_ROW_TEXTS_KEPT", 2)
    bindings: list[dict[str, Term]] = [{f"v{i}": NamedNode(ORO + "ball")} for i in range(7)]
    for i, binding in enumerate(bindings):
        shape = results.projection([f"v{i}"])
        assert results.rows_json(shape, [binding]) == framing._ENCODER.encode(shape.rows([binding]))
    assert len(results._ROW_TEXTS) <= 2
