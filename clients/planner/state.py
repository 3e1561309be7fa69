"""The planning state: where the task's objects are, who holds what, who reaches what, what
each agent believes of each object's position, and each agent's stream so far (when it is free
again, how much physical work it has done).

It starts from a :class:`~clients.beliefs.BeliefSnapshot` and changes only through the
operators' effects, each a method returning a new state (states are values: hashable, compared
by what they say, so the search recognises a state it has reached before). Beliefs are the
snapshot's, read once into a table (``initially``), but for what the robot has told someone:
since the search starts from one snapshot, *whom the robot has told what* (``told``) determines
them, and is what the state compares.
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping
from dataclasses import dataclass, field, replace

from clients.beliefs import BeliefSnapshot, Knowledge

__all__ = ["PlanningState"]


@dataclass(frozen=True, slots=True)
class PlanningState:
    """One moment of the plan, as the planner imagines it."""

    #: the robot's id (it does not walk; it speaks)
    robot: str
    #: the agents doing the task, in the task's order
    agents: tuple[str, ...]
    #: the agents that can walk (the humans among ``agents``)
    walkers: frozenset[str]
    #: where the objects go
    container: str
    #: the task's objects still on the table
    on_table: frozenset[str]
    #: the task's objects in the container
    thrown: frozenset[str]
    #: (agent, object) it holds; an agent holds one object at most
    holding: frozenset[tuple[str, str]]
    #: (agent, object) it reaches from where it stands
    reach: frozenset[tuple[str, str]]
    #: (agent, object) whose position the robot has told the agent
    told: frozenset[tuple[str, str]] = frozenset()
    #: per agent (in ``agents``' order): when its stream is free again, seconds from the start
    clock: tuple[float, ...] = ()
    #: per agent (in ``agents``' order): the seconds of physical work it has done
    work: tuple[float, ...] = ()
    #: per (agent, object) of the task, what the agent believed before anything was told
    initially: Mapping[tuple[str, str], Knowledge] = field(
        compare=False, hash=False, repr=False, kw_only=True
    )

    @classmethod
    def initial(
        cls,
        beliefs: BeliefSnapshot,
        agents: Iterable[str],
        objects: Iterable[str],
        container: str,
        holding: Mapping[str, str] | None = None,
    ) -> PlanningState:
        """The state ``beliefs`` describe, for ``agents`` taking ``objects`` to ``container``:
        the objects on the table but those ``holding`` says an agent holds (agent -> object),
        each agent reaching what the robot's model says it reaches, every stream empty."""
        agents = tuple(agents)
        held = dict(holding or {})
        objects = frozenset(objects) | frozenset(held.values())
        return cls(
            robot=beliefs.robot,
            agents=agents,
            walkers=frozenset(a for a in agents if a in beliefs.humans),
            container=container,
            on_table=objects - frozenset(held.values()),
            thrown=frozenset(),
            holding=frozenset(held.items()),
            reach=frozenset((a, o) for a in agents for o in objects if beliefs.reaches(a, o)),
            clock=tuple(0.0 for _ in agents),
            work=tuple(0.0 for _ in agents),
            initially={(a, o): beliefs.knowledge(a, o) for a in agents for o in objects},
        )

    # -- what holds ------------------------------------------------------------------------

    def held_by(self, agent: str) -> str | None:
        """What ``agent`` holds (``None``: nothing)."""
        return next((o for a, o in self.holding if a == agent), None)

    def reaches(self, agent: str, obj: str) -> bool:
        return (agent, obj) in self.reach

    def can_walk(self, agent: str) -> bool:
        return agent in self.walkers

    def knowledge(self, agent: str, obj: str) -> Knowledge:
        """What ``agent`` believes of ``obj``'s position, against the robot (now)."""
        if (agent, obj) in self.told:
            return Knowledge.SHARED
        return self.initially[(agent, obj)]

    def free_at(self, agent: str) -> float:
        """When ``agent``'s stream is free again."""
        return self.clock[self.agents.index(agent)]

    @property
    def makespan(self) -> float:
        """When the last stream ends."""
        return max(self.clock, default=0.0)

    @property
    def busiest(self) -> float:
        """The most physical work any agent has done, seconds."""
        return max(self.work, default=0.0)

    @property
    def done(self) -> bool:
        """Whether every object is in the container."""
        return not self.on_table and not self.holding

    # -- effects ---------------------------------------------------------------------------

    def scheduled(self, agents: Iterable[str], end: float, physical: float = 0.0) -> PlanningState:
        """``agents`` are busy until ``end``; the first of them did ``physical`` seconds of
        physical work."""
        busy = list(agents)
        clock = tuple(end if a in busy else t for a, t in zip(self.agents, self.clock, strict=True))
        work = tuple(
            w + physical if a == busy[0] else w for a, w in zip(self.agents, self.work, strict=True)
        )
        return replace(self, clock=clock, work=work)

    def walked(self, agent: str, obj: str) -> PlanningState:
        """``agent`` has walked to ``obj``: it reaches that, and nothing it reached before."""
        reach = frozenset(pair for pair in self.reach if pair[0] != agent) | {(agent, obj)}
        return replace(self, reach=reach)

    def picked(self, agent: str, obj: str) -> PlanningState:
        """``agent`` holds ``obj``, which has left the table."""
        return replace(self, on_table=self.on_table - {obj}, holding=self.holding | {(agent, obj)})

    def thrown_away(self, agent: str, obj: str) -> PlanningState:
        """``agent`` has thrown ``obj``, which it held, into the container."""
        return replace(self, holding=self.holding - {(agent, obj)}, thrown=self.thrown | {obj})

    def told_of(self, agent: str, obj: str) -> PlanningState:
        """The robot has told ``agent`` where ``obj`` is: the agent now shares its belief."""
        return replace(self, told=self.told | {(agent, obj)})
