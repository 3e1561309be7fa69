"""Lookup, labels, classes, instances and ``about`` over the paper's scene (two boxes on a table,
a grey box and a pink trashbin on the ground, Patrick looking at the white box)."""

from __future__ import annotations

from collections.abc import Iterable

import pytest
from pyoxigraph import Literal, NamedNode

from contracts.enums import LookupKind
from oro_server.exceptions import UnknownTerm
from oro_server.facts import SetFacts
from oro_server.lookup import (
    about,
    classes_of,
    instances_of,
    label,
    lookup,
    subclasses_of,
    superclasses_of,
)
from oro_server.namespaces import V, oro
from oro_server.settings import CoreSettings
from oro_server.types import Triple

BOX, CONTAINER, TRASHBIN, PHYSICAL = (
    oro("Box"),
    oro("Container"),
    oro("Trashbin"),
    oro("PhysicalObject"),
)
TABLE_CLASS, FURNITURE, HUMAN, AGENT, ACTOR = (
    oro("Table"),
    oro("Furniture"),
    oro("Human"),
    oro("Agent"),
    oro("Actor"),
)
IS_ON, IS_AT, HAS_COLOR, SEES = oro("isOn"), oro("isAt"), oro("hasColor"), oro("sees")
W_BOX, B_BOX, GREY_BOX, PINK_TRASHBIN = (
    oro("W_BOX"),
    oro("B_BOX"),
    oro("GREY_BOX"),
    oro("PINK_TRASHBIN"),
)
TABLE, GROUND, PATRICK = oro("TABLE"), oro("GROUND"), oro("PATRICK")

TBOX: list[Triple] = [
    (BOX, V.subClassOf, CONTAINER),
    (TRASHBIN, V.subClassOf, CONTAINER),
    (CONTAINER, V.subClassOf, PHYSICAL),
    (TABLE_CLASS, V.subClassOf, FURNITURE),
    (FURNITURE, V.subClassOf, PHYSICAL),
    (HUMAN, V.subClassOf, AGENT),
    (AGENT, V.equivalentClass, ACTOR),
    (IS_ON, V.subPropertyOf, IS_AT),
    (IS_ON, V.type, V.ObjectProperty),
    (IS_AT, V.type, V.ObjectProperty),
    (HAS_COLOR, V.type, V.DatatypeProperty),
]

ABOX: list[Triple] = [
    (W_BOX, V.type, BOX),
    (W_BOX, HAS_COLOR, Literal("white")),
    (W_BOX, IS_ON, TABLE),
    (W_BOX, V.label, Literal("white box", language="en")),
    (B_BOX, V.type, BOX),
    (B_BOX, HAS_COLOR, Literal("black")),
    (B_BOX, IS_ON, TABLE),
    (B_BOX, V.label, Literal("black box", language="en")),
    (B_BOX, V.label, Literal("boîte noire", language="fr")),
    (GREY_BOX, V.type, BOX),
    (GREY_BOX, HAS_COLOR, Literal("grey")),
    (GREY_BOX, IS_ON, GROUND),
    (GREY_BOX, V.label, Literal("grey box")),
    (PINK_TRASHBIN, V.type, TRASHBIN),
    (PINK_TRASHBIN, HAS_COLOR, Literal("pink")),
    (PINK_TRASHBIN, IS_ON, GROUND),
    (PINK_TRASHBIN, V.label, Literal("pink trashbin", language="en")),
    (TABLE, V.type, TABLE_CLASS),
    (TABLE, V.label, Literal("table", language="en")),
    (PATRICK, V.type, HUMAN),
    (PATRICK, V.label, Literal("Patrick", language="en")),
    (PATRICK, SEES, W_BOX),
]


def close(triples: Iterable[Triple]) -> set[Triple]:
    """A small stand-in for the reasoner's closure, enough for these operations: transitive and
    reflexive ``rdfs:subClassOf`` (equivalence as two-way subclassing, every class under
    ``owl:Thing`` and over ``owl:Nothing``), types and sub-properties propagated, classes typed
    ``owl:Class``, individuals ``owl:NamedIndividual`` and ``owl:sameAs`` themselves."""
    facts = set(triples)
    for s, _, o in [t for t in facts if t[1] == V.equivalentClass]:
        facts |= {(s, V.subClassOf, o), (o, V.subClassOf, s)}
    classes = {t[0] for t in facts if t[1] == V.subClassOf}
    classes |= {t[2] for t in facts if t[1] in (V.subClassOf, V.type)} - {
        V.ObjectProperty,
        V.DatatypeProperty,
    }
    above = {c: {c, V.Thing} for c in classes}
    for s, _, o in [t for t in facts if t[1] == V.subClassOf]:
        above[s].add(o)
    changed = True
    while changed:
        changed = False
        for supers in above.values():
            more = set().union(*(above.get(d, {d}) for d in supers)) - supers
            if more:
                supers.update(more)
                changed = True
    for c, supers in above.items():
        facts |= {(c, V.subClassOf, d) for d in supers}
        facts |= {(V.Nothing, V.subClassOf, c), (c, V.type, V.OwlClass)}
    super_properties = {t[0]: t[2] for t in facts if t[1] == V.subPropertyOf}
    for s, p, o in list(facts):
        if p in super_properties:
            facts.add((s, super_properties[p], o))
    individuals = {t[0] for t in facts if t[1] == V.type and t[2] not in (V.OwlClass,)} - set(
        classes
    )
    individuals -= {t[0] for t in facts if t[2] in (V.ObjectProperty, V.DatatypeProperty)}
    for x in individuals:
        for _, _, c in [t for t in facts if t[0] == x and t[1] == V.type]:
            facts |= {(x, V.type, d) for d in above.get(c, {c})}
        facts |= {(x, V.type, V.NamedIndividual), (x, V.sameAs, x)}
    return facts


def scene(*extra: Triple) -> SetFacts:
    return SetFacts(close([*TBOX, *ABOX, *extra]))


SETTINGS = CoreSettings()


# --- lookup ---------------------------------------------------------------------------------


def test_lookup_by_exact_id_finds_the_instance() -> None:
    assert lookup(scene(), "W_BOX", SETTINGS) == [(W_BOX, LookupKind.INSTANCE)]


def test_lookup_by_exact_id_accepts_prefixed_and_full_iris() -> None:
    facts = scene()
    assert lookup(facts, "rdf:type", SETTINGS) == [(V.type, LookupKind.PROPERTY)]
    assert lookup(facts, f"<{W_BOX.value}>", SETTINGS) == [(W_BOX, LookupKind.INSTANCE)]


def test_lookup_by_exact_label_ignores_case() -> None:
    facts = scene()
    assert lookup(facts, "white box", SETTINGS) == [(W_BOX, LookupKind.INSTANCE)]
    assert lookup(facts, "  White BOX ", SETTINGS) == [(W_BOX, LookupKind.INSTANCE)]
    assert lookup(facts, "boîte noire", SETTINGS) == [(B_BOX, LookupKind.INSTANCE)]


def test_lookup_of_a_class_id_returns_the_class() -> None:
    assert lookup(scene(), "Box", SETTINGS) == [(BOX, LookupKind.CLASS)]


def test_lookup_falls_back_to_approximate_matches_best_first() -> None:
    found = lookup(scene(), "box", SETTINGS)
    assert found[0] == (BOX, LookupKind.CLASS)
    assert {term for term, _ in found} == {BOX, W_BOX, B_BOX, GREY_BOX}
    assert all(kind is LookupKind.INSTANCE for term, kind in found if term != BOX)


def test_an_exact_label_match_hides_approximate_ones() -> None:
    facts = scene((BOX, V.label, Literal("box", language="en")))
    assert lookup(facts, "box", SETTINGS) == [(BOX, LookupKind.CLASS)]


def test_lookup_finds_misspelt_labels_by_similarity() -> None:
    found = lookup(scene(), "whte box", SETTINGS)
    assert found[0] == (W_BOX, LookupKind.INSTANCE)


def test_lookup_similarity_threshold_comes_from_settings() -> None:
    strict = CoreSettings(lookup_min_similarity=0.99)
    assert lookup(scene(), "whte box", strict) == []


def test_lookup_returns_at_most_the_configured_number_of_approximate_matches() -> None:
    assert len(lookup(scene(), "box", CoreSettings(lookup_max_results=2))) == 2


def test_lookup_never_returns_literals() -> None:
    found = lookup(scene(), "white", SETTINGS)
    assert (W_BOX, LookupKind.INSTANCE) in found
    assert all(isinstance(term, NamedNode) for term, _ in found)


def test_lookup_of_nothing_known_is_empty() -> None:
    assert lookup(scene(), "ZEPPELIN", SETTINGS) == []
    assert lookup(scene(), "   ", SETTINGS) == []


@pytest.mark.parametrize(
    ("query", "kind"),
    [
        ("hasColor", LookupKind.DATATYPE_PROPERTY),
        ("isOn", LookupKind.OBJECT_PROPERTY),
        ("sees", LookupKind.PROPERTY),
        ("Container", LookupKind.CLASS),
        ("PATRICK", LookupKind.INSTANCE),
        ("GROUND", LookupKind.INSTANCE),
    ],
)
def test_lookup_reports_what_the_id_names(query: str, kind: LookupKind) -> None:
    assert lookup(scene(), query, SETTINGS) == [(oro(query), kind)]


# --- label ----------------------------------------------------------------------------------


def test_label_prefers_the_requested_language() -> None:
    facts = scene()
    assert label(facts, W_BOX) == "white box"
    assert label(facts, B_BOX) == "black box"
    assert label(facts, B_BOX, "fr") == "boîte noire"


def test_label_accepts_a_regional_variant_of_the_language() -> None:
    x = oro("X")
    facts = SetFacts(
        [
            (x, V.label, Literal("couleur", language="fr")),
            (x, V.label, Literal("colour", language="en-GB")),
        ]
    )
    assert label(facts, x, "en") == "colour"


def test_label_falls_back_to_a_plain_label_then_any_label() -> None:
    facts = scene()
    assert label(facts, GREY_BOX, "fr") == "grey box"
    assert label(facts, B_BOX, "de") == "black box"


def test_label_falls_back_to_the_short_name() -> None:
    assert label(scene(), GROUND) == "GROUND"
    assert label(scene(), V.type) == "rdf:type"


def test_label_of_an_unknown_term_raises() -> None:
    with pytest.raises(UnknownTerm) as raised:
        label(scene(), oro("ZEPPELIN"))
    assert raised.value.detail["term"] == "ZEPPELIN"
    assert "ZEPPELIN" in str(raised.value)


# --- classes and instances ------------------------------------------------------------------


def test_classes_of_lists_every_named_class_but_the_uninformative_ones() -> None:
    assert classes_of(scene(), W_BOX) == [BOX, CONTAINER, PHYSICAL]


def test_classes_of_direct_keeps_the_most_specific() -> None:
    assert classes_of(scene(), W_BOX, direct=True) == [BOX]
    assert classes_of(scene(), PATRICK, direct=True) == [HUMAN]


def test_classes_of_direct_keeps_equivalent_classes_both() -> None:
    someone = oro("SOMEONE")
    assert classes_of(scene((someone, V.type, AGENT)), someone, direct=True) == [ACTOR, AGENT]


def test_classes_of_an_untyped_term_is_empty_and_of_an_unknown_one_raises() -> None:
    assert classes_of(scene(), GROUND) == []
    with pytest.raises(UnknownTerm):
        classes_of(scene(), oro("ZEPPELIN"))


def test_instances_of_includes_inferred_instances() -> None:
    assert instances_of(scene(), CONTAINER) == [B_BOX, GREY_BOX, PINK_TRASHBIN, W_BOX]


def test_instances_of_direct_leaves_out_instances_of_subclasses() -> None:
    facts = scene()
    assert instances_of(facts, CONTAINER, direct=True) == []
    assert instances_of(facts, BOX, direct=True) == [B_BOX, GREY_BOX, W_BOX]
    assert instances_of(facts, AGENT, direct=True) == []
    with pytest.raises(UnknownTerm):
        instances_of(facts, oro("Zeppelin"))


def test_superclasses_of_are_strict() -> None:
    facts = scene()
    assert superclasses_of(facts, BOX) == [CONTAINER, PHYSICAL]
    assert superclasses_of(facts, BOX, direct=True) == [CONTAINER]
    assert superclasses_of(facts, PHYSICAL) == []


def test_equivalent_classes_are_superclasses_but_not_direct_ones() -> None:
    facts = scene()
    assert superclasses_of(facts, AGENT) == [ACTOR]
    assert superclasses_of(facts, AGENT, direct=True) == []
    assert superclasses_of(facts, HUMAN, direct=True) == [ACTOR, AGENT]


def test_subclasses_of_are_strict_and_leave_out_nothing() -> None:
    facts = scene()
    assert subclasses_of(facts, CONTAINER) == [BOX, TRASHBIN]
    assert subclasses_of(facts, PHYSICAL, direct=True) == [CONTAINER, FURNITURE]
    assert subclasses_of(facts, AGENT) == [ACTOR, HUMAN]
    assert subclasses_of(facts, AGENT, direct=True) == [HUMAN]
    assert subclasses_of(facts, BOX) == []


# --- about ----------------------------------------------------------------------------------


def test_about_lists_every_fact_mentioning_the_term_sorted() -> None:
    facts = scene()
    found = about(facts, TABLE)
    assert (W_BOX, IS_ON, TABLE) in found
    assert (TABLE, V.type, TABLE_CLASS) in found
    assert (TABLE, V.label, Literal("table", language="en")) in found
    assert set(found) == {t for t in facts.match() if TABLE in t}
    assert len(found) == len(set(found))
    assert about(facts, TABLE) == found


def test_about_a_property_lists_its_uses() -> None:
    found = about(scene(), SEES)
    assert found == [(PATRICK, SEES, W_BOX)]


def test_about_an_unknown_term_raises() -> None:
    with pytest.raises(UnknownTerm):
        about(scene(), oro("ZEPPELIN"))
