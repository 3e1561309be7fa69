"""What each agent believes about where the movable objects are: a snapshot read from the server.

The geometry worker writes, in each agent's model, the facts *that agent* believes: where it
thinks each movable object is (``isOn``, ``isIn``, ``isNextTo``) and, when it knows that it does
not know, ``OBJ hasKnownLocation false``. Comparing an agent's model with the robot's
(``myself``) tells, for every movable object, which of the paper's cases holds
(:class:`Knowledge`):

- :attr:`Knowledge.SHARED`: the agent believes the robot's position;
- :attr:`Knowledge.UNKNOWN`: the agent knows it does not know where it is (a lack of belief);
- :attr:`Knowledge.DISTINCT`: the agent believes another position (a false belief);
- :attr:`Knowledge.ROBOT_UNKNOWN`: the robot itself does not know where it is.

An object's *location* in a model is what places it relative to what stays put: its ``isOn``,
``isIn`` and ``isNextTo`` statements whose other end is not itself a movable object (``W_BOX
isNextTo B_BOX`` says as much about the black box as about the white one, so it is left out).

:func:`read_beliefs` reads one snapshot over HTTP (a few finds per model), all of it at one
revision of the server: the finds are not one request, so it reads the server's last revision
before and after them and reads again when a change came in between (a frame that moved a box
in every model at once is never seen half applied: the robot's model before it, Patrick's
after). Everything else here is pure, so the planner, the dialogue and the executive reason over
the same immutable value::

    with KnowledgeClient() as kb:
        beliefs = read_beliefs(kb)
        beliefs.knowledge("PATRICK", "W_BOX")      # Knowledge.DISTINCT
        beliefs.location("W_BOX")                  # robot: {("isNextTo", "PINK_TRASHBIN"), ...}
        beliefs.location("W_BOX", "PATRICK")       # what Patrick believes
"""

from __future__ import annotations

import enum
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass
from types import MappingProxyType

from clients.errors import Conflict, UnknownAgent, client_error
from clients.knowledge import MYSELF, KnowledgeClient

__all__ = [
    "LOCATION_PREDICATES",
    "BeliefSnapshot",
    "Knowledge",
    "Location",
    "read_beliefs",
]

#: the predicates that place an object, in the order descriptions use them
LOCATION_PREDICATES: tuple[str, ...] = ("isIn", "isOn", "isNextTo")

#: how many times :func:`read_beliefs` reads before it gives up on the models ever standing still
MAX_READS = 8

#: an object's location in one model: (predicate, landmark) pairs
Location = frozenset[tuple[str, str]]


class Knowledge(enum.StrEnum):
    """What an agent believes about an object's position, against the robot's belief."""

    SHARED = "shared"
    UNKNOWN = "unknown"
    DISTINCT = "distinct"
    ROBOT_UNKNOWN = "robot_unknown"


@dataclass(frozen=True, slots=True)
class BeliefSnapshot:
    """Every agent's beliefs about the movable objects' positions, at one moment."""

    #: the robot's id (its model is ``myself``)
    robot: str
    #: the humans the robot knows of
    humans: tuple[str, ...]
    #: the movable (belief-tracked) objects
    objects: tuple[str, ...]
    #: per agent (the robot included), per object: its location in that agent's model
    locations: Mapping[str, Mapping[str, Location]]
    #: per agent: the objects it knows it does not know the position of
    unknown: Mapping[str, frozenset[str]]
    #: per agent (the robot included): the objects it can reach, in the robot's model
    reachable: Mapping[str, frozenset[str]]

    @property
    def agents(self) -> tuple[str, ...]:
        """The robot, then the humans."""
        return (self.robot, *self.humans)

    def location(self, obj: str, agent: str | None = None) -> Location:
        """Where ``agent`` (default: the robot) believes ``obj`` is (empty: nowhere known)."""
        return self.locations.get(agent or self.robot, {}).get(obj, frozenset())

    def knowledge(self, agent: str, obj: str) -> Knowledge:
        """Which of the paper's cases holds for ``agent`` and ``obj``."""
        if agent not in self.locations:
            raise KeyError(f"{agent} is not an agent of this snapshot ({', '.join(self.agents)})")
        robots = self.location(obj)
        if not robots:
            return Knowledge.ROBOT_UNKNOWN
        if agent == self.robot:
            return Knowledge.SHARED
        if obj in self.unknown.get(agent, frozenset()):
            return Knowledge.UNKNOWN
        theirs = self.location(obj, agent)
        if not theirs:
            return Knowledge.UNKNOWN
        return Knowledge.SHARED if theirs == robots else Knowledge.DISTINCT

    def reaches(self, agent: str, obj: str) -> bool:
        """Whether ``obj isReachableBy agent`` holds in the robot's model."""
        return obj in self.reachable.get(agent, frozenset())

    def with_shared(self, agent: str, obj: str) -> BeliefSnapshot:
        """The snapshot once ``agent`` has been told the robot's position of ``obj``."""
        locations = {a: dict(per) for a, per in self.locations.items()}
        locations.setdefault(agent, {})[obj] = self.location(obj)
        unknown = dict(self.unknown)
        unknown[agent] = unknown.get(agent, frozenset()) - {obj}
        return BeliefSnapshot(
            robot=self.robot,
            humans=self.humans,
            objects=self.objects,
            locations=_freeze(locations),
            unknown=MappingProxyType(unknown),
            reachable=self.reachable,
        )


def _freeze(
    locations: Mapping[str, Mapping[str, Location]],
) -> Mapping[str, Mapping[str, Location]]:
    return MappingProxyType({a: MappingProxyType(dict(per)) for a, per in locations.items()})


def _values(kb: KnowledgeClient, patterns: Sequence[str], var: str) -> list[str]:
    return sorted({str(b[var]) for b in kb.find(patterns, vars=[var])})


def _robot_id(kb: KnowledgeClient) -> str:
    robots = [r for r in _values(kb, ["?r rdf:type Robot"], "r") if r != MYSELF]
    if not robots:
        raise client_error(
            UnknownAgent, "the robot's model says of no one that it is a Robot", agent=None
        )
    return robots[0]


def _locations(
    kb: KnowledgeClient, objects: frozenset[str]
) -> tuple[dict[str, Location], frozenset[str]]:
    per: dict[str, set[tuple[str, str]]] = {}
    for predicate in LOCATION_PREDICATES:
        for b in kb.find([f"?o {predicate} ?l", "?o rdf:type MovableObject"], vars=["o", "l"]):
            obj, landmark = str(b["o"]), str(b["l"])
            if obj in objects and landmark not in objects:
                per.setdefault(obj, set()).add((predicate, landmark))
    unknown = frozenset(
        str(b["o"])
        for b in kb.find(["?o hasKnownLocation false"], vars=["o"])
        if str(b["o"]) in objects
    )
    return {obj: frozenset(loc) for obj, loc in per.items()}, unknown


def read_beliefs(kb: KnowledgeClient, humans: Iterable[str] | None = None) -> BeliefSnapshot:
    """Read every agent's beliefs from the server ``kb`` points at (any view of it), as they
    were at one revision.

    ``humans``: whose beliefs to read (default: every ``Human`` of the robot's model). Raises
    :class:`~clients.errors.UnknownModel` for a human the server has no model of, and
    :class:`~clients.errors.Conflict` when the server changed during each of
    :data:`MAX_READS` reads."""
    chosen = None if humans is None else tuple(humans)
    for _ in range(MAX_READS):
        revision = kb.health().revision
        snapshot = _read_once(kb, chosen)
        if kb.health().revision == revision:
            return snapshot
    raise client_error(
        Conflict,
        f"the models changed while their beliefs were read, {MAX_READS} times in a row",
        reads=MAX_READS,
    )


def _read_once(kb: KnowledgeClient, humans: tuple[str, ...] | None) -> BeliefSnapshot:
    robot_kb = kb.model(MYSELF)
    robot = _robot_id(robot_kb)
    known_humans = _values(robot_kb, ["?h rdf:type Human"], "h")
    chosen = tuple(known_humans if humans is None else humans)
    for human in chosen:
        if human not in known_humans:
            raise client_error(
                UnknownAgent,
                f"{human} is not a human the robot knows of "
                f"(humans: {', '.join(known_humans) or 'none'})",
                agent=human,
            )
    objects = frozenset(_values(robot_kb, ["?o rdf:type MovableObject"], "o"))
    locations: dict[str, Mapping[str, Location]] = {}
    unknown: dict[str, frozenset[str]] = {}
    for agent in (robot, *chosen):
        view = robot_kb if agent == robot else kb.model(agent)
        locations[agent], unknown[agent] = _locations(view, objects)
    reachable: dict[str, set[str]] = {agent: set() for agent in (robot, *chosen)}
    for b in robot_kb.find(["?o isReachableBy ?a", "?o rdf:type MovableObject"], vars=["o", "a"]):
        if str(b["a"]) in reachable:
            reachable[str(b["a"])].add(str(b["o"]))
    return BeliefSnapshot(
        robot=robot,
        humans=chosen,
        objects=tuple(sorted(objects)),
        locations=_freeze(locations),
        unknown=MappingProxyType(unknown),
        reachable=MappingProxyType({a: frozenset(o) for a, o in reachable.items()}),
    )
