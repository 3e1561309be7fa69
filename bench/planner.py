"""What planning "clean the table" costs: the search's nodes and its time, by table size.

Run ``taskset -c 1 python -m bench.planner``. It prints the machine, a speed reference (a
2M-step Python loop: compare figures from one run only, the machine's load moves them), then one
table: per scene, the agents and objects, the plan's makespan and cost, the search nodes
visited, and the best of five plannings' time.

The scenes are belief snapshots made by hand, as the tests' crowded table: every object next to
the trashbin in the robot's model; the robot reaches every third object, Patrick every third
from the second, Bob one; Patrick believes every other object elsewhere, Bob does not know where
every other one from the second is.
"""

from __future__ import annotations

import time
from types import MappingProxyType

from bench._table import Table, format_duration, machine_line
from clients.beliefs import BeliefSnapshot, Location
from clients.planner import CleanTheTable, SharedPlan, plan

_RUNS = 5
ROBOT, PATRICK, BOB, BIN, TABLE = "ROBOT", "PATRICK", "BOB", "PINK_TRASHBIN", "TABLE"


def _near(landmark: str) -> Location:
    return frozenset({("isOn", TABLE), ("isNextTo", landmark)})


def crowded(n: int, humans: tuple[str, ...]) -> tuple[BeliefSnapshot, CleanTheTable]:
    """``n`` objects, the robot and ``humans`` (Patrick first, then Bob)."""
    objects = tuple(f"BOX_{i}" for i in range(n))
    reaches = {ROBOT: set(objects[::3]), PATRICK: set(objects[1::3]), BOB: set(objects[2:3])}
    locations: dict[str, dict[str, Location]] = {ROBOT: {o: _near(BIN) for o in objects}}
    unknown: dict[str, frozenset[str]] = {ROBOT: frozenset()}
    for human in humans:
        if human == PATRICK:
            locations[human] = {
                o: _near("GREY_BOX" if i % 2 == 0 else BIN) for i, o in enumerate(objects)
            }
            unknown[human] = frozenset()
        else:
            locations[human] = {o: _near(BIN) for i, o in enumerate(objects) if i % 2 == 0}
            unknown[human] = frozenset(objects[1::2])
    agents = (ROBOT, *humans)
    beliefs = BeliefSnapshot(
        robot=ROBOT,
        humans=humans,
        objects=objects,
        locations=MappingProxyType({a: MappingProxyType(p) for a, p in locations.items()}),
        unknown=MappingProxyType(unknown),
        reachable=MappingProxyType({a: frozenset(reaches[a]) for a in agents}),
    )
    return beliefs, CleanTheTable(agents=agents, table=TABLE, container=BIN, objects=objects)


def _best(beliefs: BeliefSnapshot, task: CleanTheTable) -> tuple[SharedPlan, float]:
    best, shared = float("inf"), None
    for _ in range(_RUNS):
        start = time.perf_counter()
        shared = plan(beliefs, task)
        best = min(best, time.perf_counter() - start)
    assert shared is not None
    return shared, best


def _reference() -> float:
    start = time.perf_counter()
    total = 0
    for i in range(2_000_000):
        total += i
    return time.perf_counter() - start


def main() -> None:
    print(machine_line())
    print(f"reference: a 2M-step Python loop takes {format_duration(_reference())}")
    table = Table(["agents", "objects", "makespan", "cost", "nodes", "time"], "lrrrrr")
    for humans in ((PATRICK,), (PATRICK, BOB)):
        for n in (2, 4, 6, 8, 10):
            shared, took = _best(*crowded(n, humans))
            table.add_row(
                str(1 + len(humans)),
                str(n),
                f"{shared.makespan:g} s",
                f"{shared.cost:g}",
                f"{shared.explored:,}",
                format_duration(took),
            )
    print(table.render())


if __name__ == "__main__":
    main()
