"""The OWL 2 RL datatypes: value spaces, dt-type2 / dt-eq / dt-diff by value, dt-not-type.

Each rule's test has the premise, the conclusion and (for the inconsistencies, through the
knowledge base) the retraction that takes the clash away.
"""

from __future__ import annotations

from fractions import Fraction
from pathlib import Path

import pytest
from hypothesis import given
from hypothesis import strategies as st
from pyoxigraph import Literal, NamedNode

from oro_server.datatypes import (
    RL_DATATYPES,
    datatype_axioms,
    datatype_inconsistencies,
    has_type,
    same_value,
    value_of,
)
from oro_server.exceptions import InconsistentChange
from oro_server.index import TripleIndex
from oro_server.kb import KnowledgeBase
from oro_server.namespaces import RDF, RDFS, XSD, V, oro
from oro_server.oxigraph_store import OxigraphStore
from oro_server.settings import CoreSettings
from oro_server.store import Transaction, asserted_graph
from oro_server.tbox import CompiledTBox


def lit(text: str, datatype: str) -> Literal:
    return Literal(text, datatype=NamedNode(XSD + datatype))


def test_the_profiles_datatypes_are_recognised() -> None:
    assert len(RL_DATATYPES) == 32
    for name in ("integer", "unsignedByte", "dateTimeStamp", "NMTOKEN", "base64Binary"):
        assert XSD + name in RL_DATATYPES
    assert RDF + "PlainLiteral" in RL_DATATYPES
    # owl:real and owl:rational are OWL 2 datatypes the RL profile leaves out; xsd:date too
    assert XSD + "date" not in RL_DATATYPES
    # dt-type1
    assert (NamedNode(XSD + "integer"), V.type, NamedNode(RDFS + "Datatype")) in datatype_axioms()


@pytest.mark.parametrize(
    ("a", "b"),
    [
        (lit("1", "integer"), lit("01", "integer")),
        (lit("1", "integer"), lit("1.0", "decimal")),
        (lit("1", "byte"), lit("+1.000", "decimal")),
        (lit("1.1", "float"), lit("1.1000000001", "float")),  # one IEEE single
        (lit("NaN", "double"), lit("NaN", "double")),
        (lit("1e40", "float"), lit("INF", "float")),  # past the largest single
        (lit("-1e40", "float"), lit("-INF", "float")),
        (lit("2012-09-10T10:00:00+02:00", "dateTime"), lit("2012-09-10T08:00:00Z", "dateTime")),
        (lit("true", "boolean"), lit("1", "boolean")),
        (lit("0FB7", "hexBinary"), lit("0fb7", "hexBinary")),
        (Literal("abc"), lit("abc", "token")),
        (Literal("abc"), Literal("abc@", datatype=NamedNode(RDF + "PlainLiteral"))),
        (
            Literal("chat", language="FR"),
            Literal("chat@fr", datatype=NamedNode(RDF + "PlainLiteral")),
        ),
    ],
)
def test_dt_eq_same_values(a: Literal, b: Literal) -> None:
    assert same_value(a, b) and same_value(b, a)


@pytest.mark.parametrize(
    ("a", "b"),
    [
        (lit("1", "integer"), lit("2", "integer")),
        (lit("1", "integer"), lit("1", "float")),  # the float space is not the numbers'
        (lit("1", "float"), lit("1", "double")),
        (lit("0", "double"), lit("-0", "double")),
        (lit("2012-09-10T08:00:00", "dateTime"), lit("2012-09-10T08:00:00Z", "dateTime")),
        (Literal("abc"), lit("abc", "anyURI")),
        (Literal("abc"), Literal("abc", language="en")),
        (lit("AA", "hexBinary"), lit("qg==", "base64Binary")),
        (lit("abc", "integer"), lit("abd", "integer")),  # ill-typed: no value at all
    ],
)
def test_dt_diff_different_values(a: Literal, b: Literal) -> None:
    assert not same_value(a, b)


@pytest.mark.parametrize(
    ("literal", "datatype", "expected"),
    [
        (lit("1.0", "decimal"), "integer", True),
        (lit("1.5", "decimal"), "integer", False),
        (lit("255", "integer"), "unsignedByte", True),
        (lit("256", "integer"), "unsignedByte", False),
        (lit("-1", "integer"), "nonNegativeInteger", False),
        (lit("0", "integer"), "positiveInteger", False),
        (lit("1", "integer"), "decimal", True),
        (lit("1", "integer"), "double", False),
        (Literal("abc"), "NCName", True),
        (Literal("a:b"), "NCName", False),
        (Literal("a:b"), "Name", True),
        (Literal("a b"), "token", True),
        (Literal(" a"), "token", False),
        (Literal("en-GB"), "language", True),
        (Literal("abc", language="en"), "string", False),
        (lit("2012-09-10T08:00:00Z", "dateTime"), "dateTimeStamp", True),
        (lit("2012-09-10T08:00:00", "dateTime"), "dateTimeStamp", False),
        (lit("abc", "integer"), "integer", False),
        (lit("abc", "integer"), RDFS + "Literal", True),
    ],
)
def test_dt_type2_by_value_space(literal: Literal, datatype: str, expected: bool) -> None:
    iri = datatype if ":" in datatype else XSD + datatype
    assert has_type(literal, iri) is expected


def test_plain_literal_types() -> None:
    assert has_type(Literal("abc", language="en"), RDF + "PlainLiteral")
    assert has_type(Literal("abc"), RDF + "PlainLiteral")
    assert not has_type(lit("1", "integer"), RDF + "PlainLiteral")


def test_ill_typed_literals_have_no_value() -> None:
    assert value_of(lit("abc", "integer")) is None
    assert value_of(lit("maybe", "boolean")) is None
    assert value_of(lit("2012-02-30T00:00:00", "dateTime")) is None
    other = Literal("x", datatype=NamedNode("http://example.org/dt"))
    assert value_of(other) is not None and same_value(other, other)


def test_dt_not_type_names_an_ill_typed_statement() -> None:
    """A literal that reached a model's facts by another way than the grammar (which refuses
    it at add): the pure checker names the statement."""
    bad = (oro("bob"), oro("age"), lit("abc", "integer"))
    good = (oro("bob"), oro("height"), lit("180", "integer"))
    facts = TripleIndex([bad, good])
    (found,) = datatype_inconsistencies(facts, CompiledTBox.compile([]))
    assert found.rule == "dt-not-type"
    assert found.triples == (bad,)
    assert "bob age" in found.message and "xsd:integer" in found.message
    assert datatype_inconsistencies(facts, CompiledTBox.compile([]), among=[good]) == []


def test_dt_not_type_by_range_through_a_super_property(kb: KnowledgeBase) -> None:
    kb.add(["hasAge rdfs:range xsd:nonNegativeInteger", "hasDeclaredAge rdfs:subPropertyOf hasAge"])
    kb.add(["bob hasDeclaredAge 42"])
    assert kb.inconsistencies() == []
    kb.add(["alice hasDeclaredAge -3"])
    (found,) = kb.inconsistencies()
    assert found.rule == "dt-not-type"
    assert "-3 is not a value of xsd:nonNegativeInteger" in found.message
    kb.remove(["alice hasDeclaredAge -3"])
    assert kb.inconsistencies() == []


def test_a_range_axiom_added_later_finds_the_statements_it_clashes_with(kb: KnowledgeBase) -> None:
    kb.add(["bob hasName 42"])
    with pytest.raises(InconsistentChange) as raised:
        kb.add(["hasName rdfs:range xsd:string"], refuse_inconsistent=True)
    (clash,) = raised.value.detail["inconsistencies"]
    assert clash["rule"] == "dt-not-type"
    assert clash["statements"] == ["bob hasName 42", "hasName rdfs:range xsd:string"]
    assert kb.check(["bob hasName 42"]) and not kb.check(["hasName rdfs:range xsd:string"])


def test_values_in_range_are_consistent(kb: KnowledgeBase) -> None:
    kb.add(["hasWeight rdfs:range xsd:decimal", "hasCount rdfs:range xsd:unsignedByte"])
    kb.add(["box hasWeight 2", "box hasWeight 1.5", "box hasCount 12"], refuse_inconsistent=True)
    assert kb.inconsistencies() == []
    with pytest.raises(InconsistentChange, match="dt-not-type"):
        kb.add(['box hasCount "300"^^xsd:integer'], refuse_inconsistent=True)
    with pytest.raises(InconsistentChange, match="dt-not-type"):
        kb.add(['box hasWeight "1.5"^^xsd:double'], refuse_inconsistent=True)


def test_a_functional_property_with_one_value_in_two_spellings_is_consistent(
    kb: KnowledgeBase,
) -> None:
    """dt-eq: 1 and 1.0 are one value, so prp-fp sees one value, not two."""
    kb.add(["hasSize rdf:type owl:FunctionalProperty"])
    kb.add(["box hasSize 1", "box hasSize 1.0"], refuse_inconsistent=True)
    assert kb.inconsistencies() == []
    # dt-diff: 1 and 2 are two values of a functional property
    with pytest.raises(InconsistentChange, match="prp-fp"):
        kb.add(["box hasSize 2"], refuse_inconsistent=True)


def test_an_ill_typed_literal_in_a_stored_model_is_reported(tmp_path: Path) -> None:
    """A store written before the grammar refused ill-typed literals: the model comes back
    with the literal, and its consistency report names the statement."""
    with KnowledgeBase(CoreSettings(data_dir=tmp_path)) as kb:
        kb.add(["bob rdf:type Human"])
    bad = (oro("bob"), oro("age"), lit("abc", "integer"))
    store = OxigraphStore(tmp_path)
    tx = Transaction()
    tx.add_triples(asserted_graph("myself"), [bad])
    store.commit(tx)
    store.close()
    with KnowledgeBase(CoreSettings(data_dir=tmp_path)) as kb:
        assert kb.check(["bob age ?a"])
        (found,) = kb.inconsistencies()
        assert found.rule == "dt-not-type" and found.triples == (bad,)
        assert "bob age" in found.message and "is not a valid xsd:integer" in found.message


@st.composite
def _spellings(draw: st.DrawFn) -> tuple[int, int, str, str]:
    """Two numbers (a numerator over a power of ten), each spelt as a decimal with extra
    zeros, a sign, or (when whole) as an integer."""
    places = draw(st.integers(0, 4))
    numerator = draw(st.integers(-(10**12), 10**12))
    other = draw(st.one_of(st.just(numerator), st.integers(-(10**12), 10**12)))

    def spell(n: int) -> str:
        digits = str(abs(n)).rjust(places + 1, "0")
        whole, fraction = digits[: len(digits) - places], digits[len(digits) - places :]
        sign = "-" if n < 0 else draw(st.sampled_from(["", "+"]))
        zeros = "0" * draw(st.integers(0, 3))
        if places == 0 and draw(st.booleans()):
            return f"{sign}{zeros}{whole}"
        return f"{sign}{zeros}{whole}.{fraction}{'0' * draw(st.integers(0, 3))}"

    return numerator, other, spell(numerator), spell(other)


@given(
    _spellings(), st.sampled_from(["decimal", "integer"]), st.sampled_from(["decimal", "integer"])
)
def test_numbers_are_one_value_exactly_when_they_are_equal(
    spelt: tuple[int, int, str, str], first: str, second: str
) -> None:
    n, m, a, b = spelt
    if "." in a:
        first = "decimal"  # an integer's lexical form has no point
    if "." in b:
        second = "decimal"
    assert same_value(lit(a, first), lit(b, second)) is (n == m)
    # the value is an integer exactly when the number is whole, whatever its spelling
    assert has_type(lit(a, first), XSD + "integer") is (Fraction(a) == int(Fraction(a)))


#: XSD 1.1 Part 2's bounds of the integer types (the test's own table)
_BOUNDS = {
    "nonNegativeInteger": (0, None),
    "positiveInteger": (1, None),
    "nonPositiveInteger": (None, 0),
    "negativeInteger": (None, -1),
    "long": (-9223372036854775808, 9223372036854775807),
    "int": (-2147483648, 2147483647),
    "short": (-32768, 32767),
    "byte": (-128, 127),
    "unsignedLong": (0, 18446744073709551615),
    "unsignedInt": (0, 4294967295),
    "unsignedShort": (0, 65535),
    "unsignedByte": (0, 255),
}


@given(st.integers(-(2**65), 2**65), st.sampled_from(sorted(_BOUNDS)))
def test_integer_types_hold_the_values_within_their_bounds(value: int, name: str) -> None:
    low, high = _BOUNDS[name]
    inside = (low is None or value >= low) and (high is None or value <= high)
    assert has_type(lit(str(value), "integer"), XSD + name) is inside
