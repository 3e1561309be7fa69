"""Hand-made belief snapshots: a robot, humans, a few movable objects, who reaches what and who
believes what of each object's position (against the robot's)."""

from __future__ import annotations

from collections.abc import Mapping
from types import MappingProxyType

from clients.beliefs import BeliefSnapshot, Knowledge, Location

ROBOT = "ROBOT"
PATRICK = "PATRICK"
BOB = "BOB"
BIN = "PINK_TRASHBIN"
TABLE = "TABLE"


def _near(landmark: str) -> Location:
    return frozenset({("isOn", TABLE), ("isNextTo", landmark)})


def snapshot(
    objects: tuple[str, ...] = ("B_BOX", "W_BOX"),
    *,
    humans: tuple[str, ...] = (PATRICK,),
    reaches: Mapping[str, set[str]] | None = None,
    knows: Mapping[str, Mapping[str, Knowledge]] | None = None,
) -> BeliefSnapshot:
    """Every object next to the trashbin in the robot's model; each human shares that belief
    unless ``knows`` says otherwise (``ROBOT_UNKNOWN``: the robot does not know it either)."""
    reaches = reaches or {}
    knows = knows or {}
    robot_unknown = {
        obj for per in knows.values() for obj, k in per.items() if k is Knowledge.ROBOT_UNKNOWN
    }
    locations: dict[str, dict[str, Location]] = {
        ROBOT: {obj: _near(BIN) for obj in objects if obj not in robot_unknown}
    }
    unknown: dict[str, frozenset[str]] = {ROBOT: frozenset()}
    for human in humans:
        mine = knows.get(human, {})
        locations[human] = {}
        for obj in objects:
            case = mine.get(obj, Knowledge.SHARED)
            if case is Knowledge.SHARED:
                locations[human][obj] = _near(BIN)
            elif case in (Knowledge.DISTINCT, Knowledge.ROBOT_UNKNOWN):
                locations[human][obj] = _near("GREY_BOX")
        unknown[human] = frozenset(o for o, k in mine.items() if k is Knowledge.UNKNOWN)
    return BeliefSnapshot(
        robot=ROBOT,
        humans=humans,
        objects=objects,
        locations=MappingProxyType({a: MappingProxyType(per) for a, per in locations.items()}),
        unknown=MappingProxyType(unknown),
        reachable=MappingProxyType({a: frozenset(reaches.get(a, set())) for a in (ROBOT, *humans)}),
    )
