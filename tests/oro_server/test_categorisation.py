"""Similarities, differences and discrimination over the paper's scene: "which box? the black
one or the white one?"."""

from __future__ import annotations

import pytest
from pyoxigraph import Literal

from oro_server.categorisation import differences, discriminate, similarities
from oro_server.exceptions import InvalidArgument, UnknownTerm
from oro_server.namespaces import V, oro
from tests.oro_server.test_lookup import (
    B_BOX,
    BOX,
    CONTAINER,
    GREY_BOX,
    GROUND,
    HAS_COLOR,
    HUMAN,
    IS_AT,
    IS_ON,
    PATRICK,
    PINK_TRASHBIN,
    SEES,
    TABLE,
    TRASHBIN,
    W_BOX,
    scene,
)

SMALL_BOX = oro("SMALL_BOX")
CRATE = oro("CRATE")
WHITE, BLACK = Literal("white"), Literal("black")


# --- similarities ---------------------------------------------------------------------------


def test_similarities_of_two_boxes_on_the_table() -> None:
    assert similarities(scene(), W_BOX, B_BOX) == [
        (IS_AT, TABLE),
        (IS_ON, TABLE),
        (V.type, BOX),
    ]


def test_similarities_keep_only_the_most_specific_shared_class() -> None:
    assert similarities(scene(), B_BOX, PINK_TRASHBIN) == [(V.type, CONTAINER)]
    assert (V.type, CONTAINER) in similarities(scene(), GREY_BOX, PINK_TRASHBIN)
    assert (IS_ON, GROUND) in similarities(scene(), GREY_BOX, PINK_TRASHBIN)


def test_similarities_leave_out_identity_and_labels() -> None:
    facts = scene(
        (W_BOX, V.differentFrom, B_BOX),
        (B_BOX, V.differentFrom, W_BOX),
        (W_BOX, V.comment, Literal("a box")),
        (B_BOX, V.comment, Literal("a box")),
    )
    predicates = {p for p, _ in similarities(facts, W_BOX, B_BOX)}
    assert predicates == {IS_AT, IS_ON, V.type}


def test_similarities_of_an_unknown_term_raise() -> None:
    with pytest.raises(UnknownTerm):
        similarities(scene(), W_BOX, oro("ZEPPELIN"))


# --- differences ----------------------------------------------------------------------------


def test_differences_compare_types_below_the_common_superclass() -> None:
    found = {d.property: dict(d.values) for d in differences(scene(), B_BOX, PINK_TRASHBIN)}
    assert found[V.type] == {B_BOX: frozenset({BOX}), PINK_TRASHBIN: frozenset({TRASHBIN})}
    assert found[HAS_COLOR] == {B_BOX: frozenset({BLACK}), PINK_TRASHBIN: {Literal("pink")}}
    assert found[IS_ON] == {B_BOX: frozenset({TABLE}), PINK_TRASHBIN: frozenset({GROUND})}
    assert V.label not in found
    assert V.sameAs not in found


def test_differences_of_two_boxes_are_their_colours() -> None:
    found = differences(scene(), W_BOX, B_BOX)
    assert [d.property for d in found] == [HAS_COLOR]
    assert found[0].values == {W_BOX: frozenset({WHITE}), B_BOX: frozenset({BLACK})}


def test_differences_show_the_shared_class_of_the_less_specific_side() -> None:
    facts = scene((CRATE, V.type, CONTAINER))
    found = {d.property: dict(d.values) for d in differences(facts, B_BOX, CRATE)}
    assert found[V.type] == {B_BOX: frozenset({BOX}), CRATE: frozenset({CONTAINER})}


def test_differences_are_sorted_by_property_name() -> None:
    found = differences(scene(), B_BOX, PINK_TRASHBIN)
    assert [d.property for d in found] == [HAS_COLOR, IS_AT, IS_ON, V.type]


# --- discriminate ---------------------------------------------------------------------------


def test_the_colour_tells_the_white_box_from_the_black_one() -> None:
    result = discriminate(scene(), [W_BOX, B_BOX])
    assert result.complete == (HAS_COLOR,)
    assert result.partial == ()
    assert result.values[HAS_COLOR] == {W_BOX: frozenset({WHITE}), B_BOX: frozenset({BLACK})}


def test_a_shared_colour_only_discriminates_partially() -> None:
    facts = scene(
        (SMALL_BOX, V.type, BOX), (SMALL_BOX, HAS_COLOR, WHITE), (SMALL_BOX, IS_ON, TABLE)
    )
    result = discriminate(facts, [W_BOX, B_BOX, SMALL_BOX])
    assert HAS_COLOR not in result.complete
    assert result.partial == (HAS_COLOR,)
    assert result.values[HAS_COLOR] == {
        W_BOX: frozenset({WHITE}),
        B_BOX: frozenset({BLACK}),
        SMALL_BOX: frozenset({WHITE}),
    }


def test_partial_discriminants_come_best_first() -> None:
    result = discriminate(scene(), [W_BOX, B_BOX, GREY_BOX, PINK_TRASHBIN])
    assert result.complete == (HAS_COLOR,)
    # the type singles out the trashbin; where they are splits them in two, singling none out
    assert result.partial == (V.type, IS_AT, IS_ON)
    assert result.values[V.type][PINK_TRASHBIN] == frozenset({TRASHBIN})


def test_a_property_only_some_candidates_have_discriminates_partially() -> None:
    result = discriminate(scene(), [PATRICK, W_BOX])
    assert result.complete == (V.type,)
    assert result.values[V.type] == {PATRICK: frozenset({HUMAN}), W_BOX: frozenset({BOX})}
    assert set(result.partial) == {HAS_COLOR, IS_AT, IS_ON, SEES}
    assert result.values[SEES] == {PATRICK: frozenset({W_BOX}), W_BOX: frozenset()}


def test_names_and_identity_never_discriminate() -> None:
    result = discriminate(scene(), [W_BOX, B_BOX, GREY_BOX])
    listed = set(result.complete) | set(result.partial)
    assert not listed & {V.label, V.comment, V.sameAs, V.differentFrom}


def test_only_facts_about_the_candidates_count() -> None:
    # Patrick sees the white box, but "sees" is not a property of the box
    result = discriminate(scene(), [W_BOX, B_BOX])
    assert SEES not in result.partial


def test_discriminate_needs_two_distinct_candidates() -> None:
    with pytest.raises(InvalidArgument):
        discriminate(scene(), [W_BOX])
    with pytest.raises(InvalidArgument):
        discriminate(scene(), [W_BOX, W_BOX])


def test_discriminate_an_unknown_candidate_raises() -> None:
    with pytest.raises(UnknownTerm):
        discriminate(scene(), [W_BOX, oro("ZEPPELIN")])
