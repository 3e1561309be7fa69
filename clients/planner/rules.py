"""The social rules: how long each action takes, and what the planner minimises, HATP's way.

A plan's actions are scheduled on one stream per agent (each agent does one thing at a time; a
communication takes the robot and its listener together). Its cost is

- ``time`` per second of its *makespan* (when the last stream ends),
- plus ``walk`` per walk of a human (avoid making a human walk),
- plus ``wait`` per second a human stands idle waiting for the robot to speak to him (avoid making
  a human wait),
- plus ``balance`` per second of physical work of the busiest agent (balance the effort),
- plus ``speech`` per communication (speak only when needed).

The settings object is :class:`SocialRules` (its :class:`Durations` inside); tuning it tunes the
robot's level of cooperation. Every weight and duration must be finite and non-negative (the
search prunes on partial costs), the durations of the physical actions positive.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, fields

from clients.planner.actions import Action, ActionKind

__all__ = ["DEFAULT_RULES", "Durations", "SocialRules"]


def _check(owner: object, positive: frozenset[str] = frozenset()) -> None:
    for f in fields(owner):  # type: ignore[arg-type]
        value = getattr(owner, f.name)
        if isinstance(value, Durations):
            continue
        name = f"{type(owner).__name__}.{f.name}"
        if isinstance(value, bool) or not isinstance(value, int | float):
            raise TypeError(f"{name} must be a number, not {value!r}")
        if not math.isfinite(value) or value < 0:
            raise ValueError(f"{name} must be finite and non-negative, not {value!r}")
        if f.name in positive and value == 0:
            raise ValueError(f"{name} must be positive, not {value!r}")


@dataclass(frozen=True, slots=True)
class Durations:
    """How long each action takes, seconds (a human's; the robot's physical ones are
    ``robot_pace`` times as long)."""

    go_to: float = 3.0
    pick: float = 2.0
    throw: float = 2.0
    #: one ``inform`` or ``contradict``
    speak: float = 1.0
    #: the robot's ``pick`` and ``throw`` take this many times a human's
    robot_pace: float = 1.5

    def __post_init__(self) -> None:
        _check(self, frozenset({"go_to", "pick", "throw", "speak", "robot_pace"}))

    def of(self, action: Action, robot: str) -> float:
        """How long ``action`` takes, ``robot`` being the robot's id."""
        match action.kind:
            case ActionKind.GO_TO:
                return self.go_to
            case ActionKind.INFORM | ActionKind.CONTRADICT:
                return self.speak
            case ActionKind.PICK:
                base = self.pick
            case ActionKind.THROW:
                base = self.throw
        return base * self.robot_pace if action.agent == robot else base


@dataclass(frozen=True, slots=True)
class SocialRules:
    """The durations and the weights of the plan's cost (see the module's docstring)."""

    durations: Durations = field(default_factory=Durations)
    #: per second of makespan
    time: float = 1.0
    #: per walk of a human
    walk: float = 2.0
    #: per second a human waits for the robot to speak
    wait: float = 1.0
    #: per second of physical work of the busiest agent
    balance: float = 0.5
    #: per communication
    speech: float = 1.0

    def __post_init__(self) -> None:
        if not isinstance(self.durations, Durations):
            raise TypeError(f"SocialRules.durations must be Durations, not {self.durations!r}")
        _check(self)


#: the rules :func:`~clients.planner.plan` uses unless told otherwise
DEFAULT_RULES = SocialRules()
