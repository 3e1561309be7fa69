"""The goal, "clean the table", and reading it from the robot's model (the planner's one I/O).

::

    with KnowledgeClient() as kb:
        task = read_task(kb, ["ROBOT", "PATRICK"])
        # CleanTheTable(agents=('ROBOT', 'PATRICK'), table='TABLE',
        #               container='PINK_TRASHBIN', objects=('B_BOX', 'W_BOX'))
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

from clients.errors import NoPlan, PlanningError, UnknownAgent, client_error
from clients.knowledge import MYSELF, KnowledgeClient

__all__ = ["CleanTheTable", "read_task"]


@dataclass(frozen=True, slots=True)
class CleanTheTable:
    """Take every one of ``objects`` from ``table`` into ``container``, shared among ``agents``."""

    #: who may act (the robot and humans), in the order the planner tries them
    agents: tuple[str, ...]
    table: str
    container: str
    #: the movable objects to remove (sorted)
    objects: tuple[str, ...]

    def __post_init__(self) -> None:
        if not self.agents:
            raise ValueError("cleaning the table needs at least one agent")
        if len(set(self.agents)) != len(self.agents):
            raise ValueError(f"an agent is named twice in {self.agents}")
        if self.container in self.objects:
            raise ValueError(f"{self.container} cannot be thrown into itself")


def _values(kb: KnowledgeClient, patterns: Sequence[str], var: str) -> list[str]:
    return sorted({str(b[var]) for b in kb.find(patterns, vars=[var])})


def _choose(kind: str, found: Sequence[str], chosen: str | None) -> str:
    """The one ``kind`` instance to use: ``chosen`` among ``found``, or the only one."""
    listed = ", ".join(found) or "none"
    if chosen is not None:
        if chosen not in found:
            raise client_error(
                NoPlan,
                f"{chosen} is not a {kind} in the robot's model ({kind}s: {listed})",
                reason=f"no {kind} {chosen}",
                **{kind.lower(): chosen},
            )
        return chosen
    if not found:
        raise client_error(
            NoPlan, f"the robot's model has no {kind}", reason=f"no {kind}", **{kind.lower(): None}
        )
    if len(found) > 1:
        raise client_error(
            PlanningError,
            f"the robot's model has several {kind}s ({listed}): say which one",
            **{f"{kind.lower()}s": list(found)},
        )
    return found[0]


def read_task(
    kb: KnowledgeClient,
    agents: Sequence[str],
    *,
    container: str | None = None,
    table: str | None = None,
) -> CleanTheTable:
    """The "clean the table" task for ``agents``, from the robot's model (``myself``): its
    ``Table``, its ``Trashbin`` (``container`` chooses when there are several) and the
    ``MovableObject`` instances on the table.

    Raises :class:`~clients.errors.UnknownAgent` for an agent the robot's model does not know,
    :class:`~clients.errors.NoPlan` when there is no table or no trashbin (or not the one
    named), :class:`~clients.errors.PlanningError` when several could be meant."""
    if isinstance(agents, str):
        raise TypeError(f"agents is a sequence of agent ids, not one string ({agents!r})")
    robot_kb = kb.model(MYSELF)
    known = [a for a in _values(robot_kb, ["?a rdf:type Agent"], "a") if a != MYSELF]
    for agent in agents:
        if agent not in known:
            raise client_error(
                UnknownAgent,
                f"{agent} is not an agent of the robot's model "
                f"(agents: {', '.join(known) or 'none'})",
                agent=agent,
            )
    chosen_table = _choose("Table", _values(robot_kb, ["?t rdf:type Table"], "t"), table)
    chosen_container = _choose(
        "Trashbin", _values(robot_kb, ["?c rdf:type Trashbin"], "c"), container
    )
    objects = _values(robot_kb, [f"?o isOn {chosen_table}", "?o rdf:type MovableObject"], "o")
    return CleanTheTable(
        agents=tuple(agents),
        table=chosen_table,
        container=chosen_container,
        objects=tuple(objects),
    )
