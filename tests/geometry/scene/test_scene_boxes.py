"""The scene's boxes as arrays: the same world boxes as placing each entity on its own."""

from __future__ import annotations

import math

import numpy as np
import pytest

from contracts.facts import Fact, Predicate
from geometry.relations.spatial import place
from geometry.scene.scene_boxes import PlacedBoxes, SceneBoxes
from geometry.types import BoxShape, ContainerState, Entity, Pose

BOX = Entity("BOX", "Box", BoxShape((0.2, 0.1, 0.3)), movable=True)
BIN = Entity("BIN", "Trashbin", BoxShape((0.4, 0.4, 0.5)), False, ContainerState.OPEN)
TABLE = Entity("TABLE", "Table", BoxShape((1.6, 0.8, 0.75)), movable=False)
ENTITIES = {e.id: e for e in (BOX, BIN, TABLE)}


def turned(degrees: float) -> tuple[float, float, float, float]:
    half = math.radians(degrees) / 2
    return (0.0, 0.0, math.sin(half), math.cos(half))


def test_placed_boxes_are_the_boxes_of_each_entity_placed_alone() -> None:
    poses = {
        "BOX": Pose((1.0, 2.0, 0.9), turned(30)),
        "BIN": Pose((-1.0, 0.5, 0.25)),
        "TABLE": Pose((0.0, 0.0, 0.375), turned(90)),
    }
    placed = SceneBoxes(ENTITIES).place(poses)
    assert placed.ids == ["BIN", "BOX", "TABLE"]
    for k, ident in enumerate(placed.ids):
        alone = place(ENTITIES[ident], poses[ident])
        assert tuple(placed.lo[k].tolist()) == alone.lo
        assert tuple(placed.hi[k].tolist()) == alone.hi


def test_only_what_has_a_pose_is_placed_and_roles_follow_the_entities() -> None:
    placed = SceneBoxes(ENTITIES).place({"BOX": Pose((0, 0, 1)), "BIN": Pose((1, 0, 0.25))})
    assert placed.ids == ["BIN", "BOX"]
    assert placed.objects.tolist() == [1]  # BOX moves
    assert placed.containers.tolist() == [0]  # BIN holds things


def test_nothing_placed_gives_empty_arrays() -> None:
    placed = SceneBoxes(ENTITIES).place({"GHOST": Pose((0, 0, 0))})
    assert placed.ids == []
    assert placed.lo.shape == (0, 3)
    assert len(placed.objects) == 0


def test_a_zero_quaternion_is_refused() -> None:
    with pytest.raises(ValueError, match="zero quaternion"):
        SceneBoxes(ENTITIES).place({"BOX": Pose((0, 0, 0), (0.0, 0.0, 0.0, 0.0))})


def test_a_turned_box_gets_the_box_around_its_turned_footprint() -> None:
    placed = SceneBoxes(ENTITIES).place({"BOX": Pose((0, 0, 0), turned(90))})
    assert placed.hi[0] - placed.lo[0] == pytest.approx(np.array([0.1, 0.2, 0.3]))


def test_static_facts_are_computed_again_only_when_a_static_entity_moves() -> None:
    table = Entity("TABLE", "Table", BoxShape((1.6, 0.8, 0.75)), movable=False)
    bin_ = Entity("BIN", "Trashbin", BoxShape((0.3, 0.3, 0.45)), False, ContainerState.OPEN)
    cup = Entity("CUP", "Cup", BoxShape((0.1, 0.1, 0.1)), movable=True)
    scene = SceneBoxes({e.id: e for e in (table, bin_, cup)})
    calls: list[list[str]] = []

    def compute(placed: PlacedBoxes) -> frozenset[Fact]:
        calls.append(placed.ids)
        return frozenset({(f"{len(calls)}", Predicate.IS_ON, "TABLE")})

    poses = {
        "TABLE": Pose((0.0, 0.0, 0.375)),
        "BIN": Pose((0.5, 0.0, 0.975)),
        "CUP": Pose((0.0, 0.0, 0.8)),
    }
    assert scene.static_facts(poses, compute) == {("1", Predicate.IS_ON, "TABLE")}
    assert calls == [["BIN", "TABLE"]]  # the static entities only
    moved_cup = {**poses, "CUP": Pose((0.2, 0.0, 0.8))}
    assert scene.static_facts(moved_cup, compute) == {
        ("1", Predicate.IS_ON, "TABLE")
    }  # a movable moved: remembered
    moved_bin = {**poses, "BIN": Pose((1.2, 0.0, 0.225))}
    assert scene.static_facts(moved_bin, compute) == {("2", Predicate.IS_ON, "TABLE")}
    assert scene.static_facts(moved_bin, compute) == {("2", Predicate.IS_ON, "TABLE")}
    assert len(calls) == 2
