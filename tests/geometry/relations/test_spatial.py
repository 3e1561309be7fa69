"""Spatial facts from boxes, on the paper's table scene: isOn, isIn, isNextTo, and their
hysteresis (the table scene and the hysteresis helpers serve test_agent_relations too)."""

from __future__ import annotations

import math
import random
from collections.abc import Callable, Iterable

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from contracts.facts import ModelFact, Predicate
from geometry.relations.spatial import (
    Placed,
    _near_in_x,
    place,
    place_all,
    spatial_facts,
)
from geometry.scene.scene_boxes import PlacedBoxes
from geometry.settings import GeometrySettings
from geometry.types import BoxShape, ContainerState, Entity, Pose, Quat
from tests.geometry.texts import fact, texts
from tests.geometry.texts import facts as parsed

SETTINGS = GeometrySettings()
TABLE_TOP = 0.75
NOTHING: frozenset[ModelFact] = frozenset()


def yaw(degrees: float) -> Quat:
    half = math.radians(degrees) / 2
    return (0.0, 0.0, math.sin(half), math.cos(half))


def entity(
    id: str,
    size: tuple[float, float, float],
    *,
    cls: str = "Box",
    movable: bool = True,
    container: ContainerState | None = None,
) -> Entity:
    return Entity(id, cls, BoxShape(size), movable, container)


def at(e: Entity, x: float, y: float, bottom: float, turn_deg: float = 0.0) -> Placed:
    """``e`` with its box's centre at ``(x, y)`` and its bottom at height ``bottom``."""
    assert isinstance(e.shape, BoxShape)
    return place(e, Pose((x, y, bottom + e.shape.size[2] / 2), yaw(turn_deg)))


TABLE = at(entity("TABLE", (1.6, 0.8, 0.75), cls="Table", movable=False), 0.0, 0.0, 0.0)
W_BOX = entity("W_BOX", (0.2, 0.2, 0.15))
B_BOX = entity("B_BOX", (0.2, 0.2, 0.15))
SMALL = entity("SMALL_BOX", (0.1, 0.1, 0.1))
#: open, 30 cm, standing on the table with its centre at x = 0.5
PINK_TRASHBIN = at(
    entity(
        "PINK_TRASHBIN",
        (0.3, 0.3, 0.3),
        cls="Trashbin",
        movable=False,
        container=ContainerState.OPEN,
    ),
    0.5,
    0.0,
    TABLE_TOP,
)


def facts(*placed: Placed, previous: Iterable[str] = ()) -> set[str]:
    """The spatial facts' texts (``previous``: texts too)."""
    return texts(spatial_facts(placed, parsed(previous), SETTINGS))


# -- isOn ------------------------------------------------------------------------------------------


def test_a_box_resting_on_the_table_is_on_it() -> None:
    assert facts(TABLE, at(W_BOX, 0.0, 0.0, TABLE_TOP)) == {"W_BOX isOn TABLE"}


def test_a_box_sunk_slightly_into_the_table_is_still_on_it() -> None:
    assert "W_BOX isOn TABLE" in facts(TABLE, at(W_BOX, 0.0, 0.0, TABLE_TOP - 0.02))


def test_a_box_sunk_deeper_than_the_allowed_penetration_is_not_on_the_table() -> None:
    assert facts(TABLE, at(W_BOX, 0.0, 0.0, TABLE_TOP - 0.05)) == set()


def test_a_box_lifted_5cm_stays_on_the_table_only_if_it_was_on_it_before() -> None:
    lifted = at(W_BOX, 0.0, 0.0, TABLE_TOP + 0.05)
    assert facts(TABLE, lifted, previous={"W_BOX isOn TABLE"}) == {"W_BOX isOn TABLE"}
    assert facts(TABLE, lifted) == set()


def test_a_box_lifted_10cm_is_not_on_the_table_even_if_it_was() -> None:
    lifted = at(W_BOX, 0.0, 0.0, TABLE_TOP + 0.10)
    assert facts(TABLE, lifted, previous={"W_BOX isOn TABLE"}) == set()


def test_a_box_mostly_over_the_edge_is_not_on_the_table() -> None:
    # 20 cm wide: centred 6 cm past the edge, 20 % of it is over the table (30 % needed)
    assert facts(TABLE, at(W_BOX, 0.86, 0.0, TABLE_TOP)) == set()
    assert facts(TABLE, at(W_BOX, 0.80, 0.0, TABLE_TOP)) == {"W_BOX isOn TABLE"}


def test_a_turned_box_is_on_the_table_by_its_enclosing_box() -> None:
    assert facts(TABLE, at(W_BOX, 0.3, 0.1, TABLE_TOP, turn_deg=30)) == {"W_BOX isOn TABLE"}


def test_of_two_stacked_boxes_only_the_upper_is_on_the_lower_and_not_on_the_table() -> None:
    lower = at(B_BOX, 0.0, 0.0, TABLE_TOP)
    upper = at(W_BOX, 0.02, 0.0, TABLE_TOP + 0.15)
    assert facts(TABLE, lower, upper) == {"B_BOX isOn TABLE", "W_BOX isOn B_BOX"}


def test_furniture_is_on_furniture_but_never_next_to_it() -> None:
    # the shelf stands on the table; the stool beside the table is next to it by distance, but
    # isNextTo needs a movable object in the pair
    shelf = at(entity("SHELF", (0.5, 0.3, 0.4), cls="Shelf", movable=False), 0.0, 0.0, TABLE_TOP)
    stool = at(entity("STOOL", (0.4, 0.4, 0.45), cls="Stool", movable=False), 1.0, 0.0, 0.0)
    assert facts(TABLE, shelf, stool) == {"SHELF isOn TABLE"}


def test_furniture_is_on_furniture_by_the_same_thresholds_and_hysteresis() -> None:
    shelf = entity("SHELF", (0.5, 0.3, 0.4), cls="Shelf", movable=False)
    on = {"SHELF isOn TABLE"}
    assert facts(TABLE, at(shelf, 0.0, 0.0, TABLE_TOP - 0.02)) == on
    assert facts(TABLE, at(shelf, 0.0, 0.0, TABLE_TOP - 0.05)) == set()
    lifted = at(shelf, 0.0, 0.0, TABLE_TOP + 0.05)
    assert facts(TABLE, lifted, previous=on) == on
    assert facts(TABLE, lifted) == set()
    assert facts(TABLE, at(shelf, 0.0, 0.0, TABLE_TOP + 0.10), previous=on) == set()


def test_furniture_is_never_on_a_movable_object() -> None:
    # what does not move does not rest on what moves: the same in every agent's view
    crate = at(entity("CRATE", (0.5, 0.5, 0.2)), 0.0, 0.0, TABLE_TOP)
    lamp = at(entity("LAMP", (0.2, 0.2, 0.3), cls="Lamp", movable=False), 0.0, 0.0, TABLE_TOP + 0.2)
    assert facts(TABLE, crate, lamp) == {"CRATE isOn TABLE"}


def test_a_fixed_box_resting_in_the_open_trashbin_is_in_it_and_on_nothing() -> None:
    fixed = at(entity("FIXED_BOX", (0.1, 0.1, 0.1), movable=False), 0.5, 0.0, TABLE_TOP + 0.01)
    assert facts(TABLE, PINK_TRASHBIN, fixed) == {
        "PINK_TRASHBIN isOn TABLE",
        "FIXED_BOX isIn PINK_TRASHBIN",
    }


# -- isIn ------------------------------------------------------------------------------------------


def test_a_small_box_in_the_open_trashbin_is_in_it_and_on_nothing() -> None:
    inside = at(SMALL, 0.5, 0.0, TABLE_TOP + 0.01)
    assert facts(TABLE, PINK_TRASHBIN, inside) == {
        "PINK_TRASHBIN isOn TABLE",
        "SMALL_BOX isIn PINK_TRASHBIN",
    }


def test_a_box_in_a_closed_container_is_still_in_it() -> None:
    closed = at(
        entity("BIN", (0.3, 0.3, 0.3), cls="Trashbin", container=ContainerState.CLOSED),
        0.5,
        0.0,
        TABLE_TOP,
    )
    inside = at(SMALL, 0.5, 0.0, TABLE_TOP + 0.01)
    assert facts(TABLE, closed, inside) == {"BIN isOn TABLE", "SMALL_BOX isIn BIN"}


def test_a_box_on_a_container_lid_is_on_the_container_not_in_it() -> None:
    on_lid = at(SMALL, 0.5, 0.0, TABLE_TOP + 0.3)
    assert facts(TABLE, PINK_TRASHBIN, on_lid) == {
        "PINK_TRASHBIN isOn TABLE",
        "SMALL_BOX isOn PINK_TRASHBIN",
    }


def test_a_box_larger_than_the_container_rests_on_it() -> None:
    big = at(entity("BIG_BOX", (0.4, 0.4, 0.1)), 0.5, 0.0, TABLE_TOP + 0.3)
    assert facts(TABLE, PINK_TRASHBIN, big) == {
        "PINK_TRASHBIN isOn TABLE",
        "BIG_BOX isOn PINK_TRASHBIN",
    }


def test_a_box_sticking_2cm_out_of_the_container_stays_in_only_if_it_was_in() -> None:
    # the bin spans x 0.35 .. 0.65; the box 0.57 .. 0.67
    sticking_out = at(SMALL, 0.62, 0.0, TABLE_TOP + 0.01)
    held = facts(TABLE, PINK_TRASHBIN, sticking_out, previous={"SMALL_BOX isIn PINK_TRASHBIN"})
    assert "SMALL_BOX isIn PINK_TRASHBIN" in held
    assert "SMALL_BOX isIn PINK_TRASHBIN" not in facts(TABLE, PINK_TRASHBIN, sticking_out)


def test_a_box_sticking_4cm_out_is_not_in_the_container() -> None:
    sticking_out = at(SMALL, 0.64, 0.0, TABLE_TOP + 0.01)
    held = facts(TABLE, PINK_TRASHBIN, sticking_out, previous={"SMALL_BOX isIn PINK_TRASHBIN"})
    assert "SMALL_BOX isIn PINK_TRASHBIN" not in held


def test_what_is_not_a_container_holds_nothing() -> None:
    crate = at(entity("CRATE", (0.3, 0.3, 0.3), cls="Crate"), 0.5, 0.0, TABLE_TOP)
    inside = at(SMALL, 0.5, 0.0, TABLE_TOP + 0.01)
    assert not any(" isIn " in f for f in facts(TABLE, crate, inside))


# -- isNextTo --------------------------------------------------------------------------------------


def test_two_boxes_20cm_apart_on_the_table_are_next_to_each_other_once() -> None:
    w = at(W_BOX, -0.3, 0.0, TABLE_TOP)  # x -0.4 .. -0.2
    b = at(B_BOX, 0.1, 0.0, TABLE_TOP)  # x 0.0 .. 0.2
    assert facts(TABLE, w, b) == {"W_BOX isOn TABLE", "B_BOX isOn TABLE", "B_BOX isNextTo W_BOX"}


def test_two_boxes_1m_apart_are_not_next_to_each_other() -> None:
    w = at(W_BOX, -0.6, 0.0, TABLE_TOP)
    b = at(B_BOX, 0.6, 0.0, TABLE_TOP)
    assert not any("isNextTo" in f for f in facts(TABLE, w, b))


def test_the_box_on_the_table_is_next_to_the_pink_trashbin() -> None:
    w = at(W_BOX, 0.1, 0.0, TABLE_TOP)  # 15 cm from the bin
    assert facts(TABLE, PINK_TRASHBIN, w) == {
        "PINK_TRASHBIN isOn TABLE",
        "W_BOX isOn TABLE",
        "PINK_TRASHBIN isNextTo W_BOX",
    }


def test_big_boxes_33cm_apart_stay_next_to_each_other_only_if_they_were() -> None:
    big_a = at(entity("A", (0.3, 0.3, 0.3)), -0.315, 0.0, TABLE_TOP)
    big_b = at(entity("B", (0.3, 0.3, 0.3)), 0.315, 0.0, TABLE_TOP)  # 33 cm apart
    assert "A isNextTo B" not in facts(TABLE, big_a, big_b)
    assert "A isNextTo B" in facts(TABLE, big_a, big_b, previous={"A isNextTo B"})
    # the knowledge base holds the inferred reverse too: either direction counts as held
    assert "A isNextTo B" in facts(TABLE, big_a, big_b, previous={"B isNextTo A"})


def test_big_boxes_40cm_apart_are_not_next_to_each_other_even_if_they_were() -> None:
    big_a = at(entity("A", (0.3, 0.3, 0.3)), -0.35, 0.0, TABLE_TOP)
    big_b = at(entity("B", (0.3, 0.3, 0.3)), 0.35, 0.0, TABLE_TOP)
    assert "A isNextTo B" not in facts(TABLE, big_a, big_b, previous={"A isNextTo B"})


def test_small_objects_are_next_to_each_other_within_twice_their_size() -> None:
    cube = entity("CUBE", (0.05, 0.05, 0.05))
    die = entity("DIE", (0.05, 0.05, 0.05))

    def pair(gap: float, previous: Iterable[str] = ()) -> bool:
        placed = (TABLE, at(cube, 0.0, 0.0, TABLE_TOP), at(die, 0.05 + gap, 0.0, TABLE_TOP))
        return "CUBE isNextTo DIE" in facts(*placed, previous=previous)

    assert pair(0.08)
    assert not pair(0.11)  # beyond 2 x 5 cm
    assert pair(0.11, previous={"CUBE isNextTo DIE"})  # within the loosened 12 cm
    assert not pair(0.13, previous={"CUBE isNextTo DIE"})


def test_a_box_on_the_table_is_not_next_to_the_table() -> None:
    assert facts(TABLE, at(W_BOX, 0.7, 0.0, TABLE_TOP)) == {"W_BOX isOn TABLE"}


def test_a_box_on_the_floor_beside_the_table_is_next_to_it() -> None:
    assert facts(TABLE, at(W_BOX, 1.0, 0.0, 0.0)) == {"TABLE isNextTo W_BOX"}


def test_a_box_on_the_table_is_not_next_to_a_lower_stool_beside_it() -> None:
    stool = at(entity("STOOL", (0.4, 0.4, 0.45), cls="Stool", movable=False), 1.05, 0.0, 0.0)
    assert facts(TABLE, stool, at(W_BOX, 0.75, 0.0, TABLE_TOP)) == {"W_BOX isOn TABLE"}


def test_a_box_in_the_trashbin_is_next_to_neither_the_bin_nor_the_table() -> None:
    inside = at(SMALL, 0.5, 0.0, TABLE_TOP + 0.01)
    w = at(W_BOX, 0.1, 0.0, TABLE_TOP)
    assert facts(TABLE, PINK_TRASHBIN, inside, w) == {
        "PINK_TRASHBIN isOn TABLE",
        "SMALL_BOX isIn PINK_TRASHBIN",
        "W_BOX isOn TABLE",
        "PINK_TRASHBIN isNextTo W_BOX",
    }


def test_two_boxes_in_the_same_trashbin_are_next_to_each_other() -> None:
    one = at(entity("ONE", (0.1, 0.1, 0.1)), 0.44, 0.0, TABLE_TOP + 0.01)
    two = at(entity("TWO", (0.1, 0.1, 0.1)), 0.56, 0.0, TABLE_TOP + 0.01)
    assert facts(TABLE, PINK_TRASHBIN, one, two) == {
        "PINK_TRASHBIN isOn TABLE",
        "ONE isIn PINK_TRASHBIN",
        "TWO isIn PINK_TRASHBIN",
        "ONE isNextTo TWO",
    }


def test_an_entity_placed_twice_is_refused() -> None:
    with pytest.raises(ValueError, match="W_BOX placed twice"):
        facts(at(W_BOX, 0.0, 0.0, TABLE_TOP), at(W_BOX, 0.5, 0.0, TABLE_TOP))


def test_an_inverted_box_is_refused() -> None:
    with pytest.raises(ValueError, match="inverted"):
        Placed("X", "Box", True, None, (1.0, 0.0, 0.0), (0.0, 1.0, 1.0))


def test_place_all_places_the_entities_with_a_pose_in_id_order() -> None:
    entities = {"W_BOX": W_BOX, "B_BOX": B_BOX, "SMALL_BOX": SMALL}
    poses = {
        "W_BOX": Pose((0.0, 0.0, 1.0)),
        "B_BOX": Pose((1.0, 0.0, 1.0)),
        "GHOST": Pose((0, 0, 0)),
    }
    assert [p.id for p in place_all(entities, poses)] == ["B_BOX", "W_BOX"]


# -- properties ------------------------------------------------------------------------------------

IDS = ("A", "B", "C", "D", "E", "F", "G")


@st.composite
def scenes(draw: st.DrawFn) -> list[Placed]:
    """The table, and a few boxes and containers on it, beside it or in the air."""
    out = [TABLE]
    for k in range(draw(st.integers(1, len(IDS)))):
        side = st.floats(0.03, 0.4)
        size = (draw(side), draw(side), draw(side))
        container = draw(st.sampled_from([None, ContainerState.OPEN, ContainerState.CLOSED]))
        e = entity(IDS[k], size, movable=draw(st.booleans()), container=container)
        x, y = draw(st.floats(-1.2, 1.2)), draw(st.floats(-0.8, 0.8))
        bottom = draw(st.sampled_from([0.0, TABLE_TOP])) + draw(st.floats(-0.05, 0.4))
        out.append(at(e, x, y, bottom, draw(st.floats(0, 90))))
    return out


@settings(max_examples=80, deadline=None)
@given(scene=scenes(), seed=st.integers(0, 1000))
def test_facts_do_not_depend_on_the_input_order_nor_on_the_call(
    scene: list[Placed], seed: int
) -> None:
    shuffled = list(scene)
    random.Random(seed).shuffle(shuffled)
    first = spatial_facts(scene, NOTHING, SETTINGS)
    assert spatial_facts(shuffled, NOTHING, SETTINGS) == first
    again = spatial_facts(scene, first, SETTINGS)
    assert spatial_facts(shuffled, first, SETTINGS) == again
    assert spatial_facts(scene, first, SETTINGS) == again
    # next to: once per pair, never with something it is on or in
    pairs = [(a, b) for a, p, b in first if p is Predicate.IS_NEXT_TO]
    assert all(a < b for a, b in pairs)
    for a, b in pairs:
        for rel in (Predicate.IS_ON, Predicate.IS_IN):
            assert (a, rel, b) not in first
            assert (b, rel, a) not in first


def band(enter: float, leave: float) -> st.SearchStrategy[float]:
    """Values strictly between a hysteresis' two thresholds."""
    span = leave - enter
    return st.floats(enter + span * 1e-3, leave - span * 1e-3)


def stays(text: str, held: bool, outputs: Iterable[frozenset[ModelFact]]) -> bool:
    return all((text in texts(out)) == held for out in outputs)


Step = Callable[[float, frozenset[ModelFact]], frozenset[ModelFact]]


def run_held(step: Step, values: list[float], held: bool, text: str) -> list[frozenset[ModelFact]]:
    """Feed each frame's facts back as the next frame's ``previous``."""
    previous: frozenset[ModelFact] = frozenset({fact(text)}) if held else NOTHING
    outputs: list[frozenset[ModelFact]] = []
    for v in values:
        previous = step(v, previous)
        outputs.append(previous)
    return outputs


@settings(max_examples=60, deadline=None)
@given(gaps=st.lists(band(0.04, 0.08), min_size=1, max_size=5), held=st.booleans())
def test_hysteresis_never_flips_on_for_gaps_between_enter_and_leave(
    gaps: list[float], held: bool
) -> None:
    def step(gap: float, previous: frozenset[ModelFact]) -> frozenset[ModelFact]:
        return spatial_facts([TABLE, at(W_BOX, 0.0, 0.0, TABLE_TOP + gap)], previous, SETTINGS)

    assert stays("W_BOX isOn TABLE", held, run_held(step, gaps, held, "W_BOX isOn TABLE"))


@settings(max_examples=60, deadline=None)
@given(gaps=st.lists(band(0.30, 0.36), min_size=1, max_size=5), held=st.booleans())
def test_hysteresis_never_flips_next_to_for_distances_between_enter_and_leave(
    gaps: list[float], held: bool
) -> None:
    a, b = entity("A", (0.3, 0.3, 0.3)), entity("B", (0.3, 0.3, 0.3))

    def step(gap: float, previous: frozenset[ModelFact]) -> frozenset[ModelFact]:
        placed = [at(a, 0.0, 0.0, TABLE_TOP), at(b, 0.3 + gap, 0.0, TABLE_TOP)]
        return spatial_facts(placed, previous, SETTINGS)

    assert stays("A isNextTo B", held, run_held(step, gaps, held, "A isNextTo B"))


@settings(max_examples=60, deadline=None)
@given(outs=st.lists(band(0.01, 0.03), min_size=1, max_size=5), held=st.booleans())
def test_hysteresis_never_flips_in_for_protrusions_between_enter_and_leave(
    outs: list[float], held: bool
) -> None:
    def step(out: float, previous: frozenset[ModelFact]) -> frozenset[ModelFact]:
        box = at(SMALL, 0.65 + out - 0.05, 0.0, TABLE_TOP + 0.01)
        return spatial_facts([PINK_TRASHBIN, box], previous, SETTINGS)

    fact = "SMALL_BOX isIn PINK_TRASHBIN"
    assert stays(fact, held, run_held(step, outs, held, fact))


# -- the broad phase ---------------------------------------------------------------------------


_extent = st.floats(0.0, 2.0, allow_nan=False)
_start = st.floats(-5.0, 5.0, allow_nan=False)


@settings(max_examples=80, deadline=None)
@given(
    st.lists(st.tuples(_start, _extent, st.booleans()), min_size=1, max_size=30),
    st.floats(0.0, 1.0, allow_nan=False),
)
def test_the_broad_phase_finds_every_pair_close_enough_along_x(
    spans: list[tuple[float, float, bool]], margin: float
) -> None:
    lo = np.array([[x, 0.0, 0.0] for x, _, _ in spans])
    hi = np.array([[x + size, 1.0, 1.0] for x, size, _ in spans])
    movable = np.array([m for _, _, m in spans], dtype=bool)
    placed = PlacedBoxes(
        ids=[f"E{k:02d}" for k in range(len(spans))],
        lo=lo,
        hi=hi,
        objects=np.flatnonzero(movable).astype(np.intp),
        containers=np.zeros(0, dtype=np.intp),
    )
    rows = placed.objects
    i, j = _near_in_x(placed, rows, margin)
    found = sorted(zip(i.tolist(), j.tolist(), strict=True))
    overlap = np.minimum.outer(hi[rows, 0], hi[:, 0]) - np.maximum.outer(lo[rows, 0], lo[:, 0])
    r, c = np.nonzero(overlap >= -margin)
    assert found == sorted(zip(rows[r].tolist(), c.tolist(), strict=True))
