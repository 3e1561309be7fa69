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

:func:`read_beliefs` reads one snapshot over HTTP: a few finds per model, all in one request
(``POST /finds``) that the server answers at one revision, nothing written in between (a frame
that moved a box in every model at once is never seen half applied: the robot's model before
it, Patrick's after). Everything else here is pure, so the planner, the dialogue and the
executive reason over the same immutable value::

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

from clients.errors import BadRequest, Conflict, UnknownAgent, UnknownModel, client_error
from clients.knowledge import MYSELF, KnowledgeClient
from clients.types import Binding, Find, Found, Value
from contracts.chains import SEPARATOR

__all__ = [
    "LOCATION_PREDICATES",
    "BeliefSnapshot",
    "Knowledge",
    "Location",
    "belief_finds",
    "read_beliefs",
    "snapshot_of",
]

#: the predicates that place an object, in the order descriptions use them
LOCATION_PREDICATES: tuple[str, ...] = ("isIn", "isOn", "isNextTo")

#: how many times :func:`read_beliefs` (every human's) reads before it gives up on the agents
#: ever standing still between listing the models and reading them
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


def _values(rows: Iterable[Mapping[str, Value]], var: str) -> list[str]:
    return sorted({str(b[var]) for b in rows})


#: what the batch asks the robot's model first, each once: the robot's id, the humans, the
#: movable objects, who reaches what (at these indexes of :class:`~clients.types.Found`)
_ROBOT, _HUMANS, _OBJECTS, _REACHABLE = range(4)
_ROBOT_FINDS: tuple[Find, ...] = (
    Find(["?r rdf:type Robot"], vars=["r"], model=MYSELF),
    Find(["?h rdf:type Human"], vars=["h"], model=MYSELF),
    Find(["?o rdf:type MovableObject"], vars=["o"], model=MYSELF),
    Find(["?o isReachableBy ?a", "?o rdf:type MovableObject"], vars=["o", "a"], model=MYSELF),
)


def _location_finds(model: str) -> list[Find]:
    """What places the movable objects in ``model``: one find per location predicate, then
    the objects it knows it does not know the place of."""
    placed = [
        Find([f"?o {predicate} ?l", "?o rdf:type MovableObject"], vars=["o", "l"], model=model)
        for predicate in LOCATION_PREDICATES
    ]
    return [*placed, Find(["?o hasKnownLocation false"], vars=["o"], model=model)]


def belief_finds(models: Sequence[str]) -> list[Find]:
    """The finds of one read of ``models``' beliefs (what :func:`read_beliefs` sends, for a
    reader that sends them another way): the robot's model's finds, then each model's
    locations (the robot's first, then ``models``'s, in order)."""
    return [*_ROBOT_FINDS, *(f for m in (MYSELF, *models) for f in _location_finds(m))]


def _locations(
    answers: Sequence[list[Binding]], objects: frozenset[str]
) -> tuple[dict[str, Location], frozenset[str]]:
    """One model's locations and unknowns, from its :func:`_location_finds` answers."""
    per: dict[str, set[tuple[str, str]]] = {}
    for predicate, rows in zip(LOCATION_PREDICATES, answers, strict=False):
        for b in rows:
            obj, landmark = str(b["o"]), str(b["l"])
            if obj in objects and landmark not in objects:
                per.setdefault(obj, set()).add((predicate, landmark))
    unknown = frozenset(str(b["o"]) for b in answers[-1] if str(b["o"]) in objects)
    return {obj: frozenset(loc) for obj, loc in per.items()}, unknown


def read_beliefs(kb: KnowledgeClient, humans: Iterable[str] | None = None) -> BeliefSnapshot:
    """Read every agent's beliefs from the server ``kb`` points at (any view of it), as they
    were at one revision: every find in one request (``POST /finds``), answered at one
    revision of the server, nothing written in between.

    ``humans``: whose beliefs to read (default: every ``Human`` of the robot's model). Raises
    :class:`~clients.errors.UnknownAgent` for a given one that is no human of the robot's
    model (or has no model on the server), and :class:`~clients.errors.UnknownModel` for a
    human of the robot's model that has no model on the server.

    With ``humans`` given, that is the one request. Without, the humans are those the answer
    itself names, and each human's model must be in the request: so the models are listed
    first, and the read is made again only when the answer names a human the request did not
    read (then with that human's model too) or a model listed is gone (then listed again),
    because an agent appeared or a model was deleted between two requests;
    :class:`~clients.errors.Conflict` after :data:`MAX_READS` such reads in a row."""
    if humans is not None:
        return _read_humans(kb, tuple(humans))
    listed = _agents(kb)
    named: tuple[str, ...] = ()  # humans an answer named that the listed models missed
    for _ in range(MAX_READS):
        agents = (*listed, *named)
        finds = belief_finds(agents)
        try:
            found = kb.find_each(finds)
        except UnknownModel as error:
            index = error.detail.get("find") if isinstance(error.detail, Mapping) else None
            if isinstance(index, int) and finds[index].model in named:
                raise  # a human an answer named, with no model on the server
            listed, named = _agents(kb), ()  # a model listed went before the read
            continue
        known = _values(found.results[_HUMANS], "h")
        missing = tuple(h for h in known if h not in agents)
        if not missing:
            return snapshot_of(found, agents, tuple(known))
        named = (*named, *missing)  # humans since the list: read them too
    raise client_error(
        Conflict,
        f"the agents changed between listing the models and reading their beliefs, "
        f"{MAX_READS} times in a row",
        reads=MAX_READS,
    )


def _agents(kb: KnowledgeClient) -> tuple[str, ...]:
    """The models of single agents (no chain), but the robot's."""
    return tuple(m for m in kb.models() if m != MYSELF and SEPARATOR not in m)


def _read_humans(kb: KnowledgeClient, humans: tuple[str, ...]) -> BeliefSnapshot:
    try:
        found = kb.find_each(belief_finds(humans))
    except (UnknownModel, BadRequest) as error:
        index = error.detail.get("find") if isinstance(error.detail, Mapping) else None
        first = len(_ROBOT_FINDS) + len(_location_finds(MYSELF))
        if not isinstance(index, int) or index < first:
            raise
        # a human with no model, or no model name: no human the robot knows of
        human = humans[(index - first) // len(_location_finds(MYSELF))]
        rows = kb.model(MYSELF).find(["?h rdf:type Human"], vars=["h"])
        raise _unknown_human(human, _values(rows, "h")) from error
    known = _values(found.results[_HUMANS], "h")
    for human in humans:
        if human not in known:
            raise _unknown_human(human, known)
    return snapshot_of(found, humans, humans)


def _unknown_human(human: str, known: Sequence[str]) -> UnknownAgent:
    return client_error(
        UnknownAgent,
        f"{human} is not a human the robot knows of (humans: {', '.join(known) or 'none'})",
        agent=human,
    )


def snapshot_of(found: Found, models: Sequence[str], humans: tuple[str, ...]) -> BeliefSnapshot:
    """The snapshot of the humans ``humans`` (each in ``models``), from the answers to
    :func:`belief_finds` of ``models`` (all of one revision, or the snapshot mixes them);
    :class:`~clients.errors.UnknownAgent` when the robot's model names no robot."""
    results = found.results
    robots = [r for r in _values(results[_ROBOT], "r") if r != MYSELF]
    if not robots:
        raise client_error(
            UnknownAgent, "the robot's model says of no one that it is a Robot", agent=None
        )
    robot = robots[0]
    objects = frozenset(_values(results[_OBJECTS], "o"))
    size = len(_location_finds(MYSELF))
    first = len(_ROBOT_FINDS)
    locations: dict[str, Mapping[str, Location]] = {}
    unknown: dict[str, frozenset[str]] = {}
    for position, model in enumerate((MYSELF, *models)):
        agent = robot if model == MYSELF else model
        if agent != robot and agent not in humans:
            continue
        start = first + position * size
        locations[agent], unknown[agent] = _locations(results[start : start + size], objects)
    reachable: dict[str, set[str]] = {agent: set() for agent in (robot, *humans)}
    for b in results[_REACHABLE]:
        if str(b["a"]) in reachable:
            reachable[str(b["a"])].add(str(b["o"]))
    return BeliefSnapshot(
        robot=robot,
        humans=humans,
        objects=tuple(sorted(objects)),
        locations=_freeze(locations),
        unknown=MappingProxyType(unknown),
        reachable=MappingProxyType({a: frozenset(o) for a, o in reachable.items()}),
    )
