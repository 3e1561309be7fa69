"""The atomic actions of a shared plan: what one agent does, and what the robot says.

An :class:`Action` is a value: its kind, who does it, what it is about and, for a throw, where
to; for a communication, to whom. ``str()`` gives the paper's notation::

    str(Action(ActionKind.THROW, "PATRICK", "W_BOX", "PINK_TRASHBIN"))
    # 'throw(PATRICK, W_BOX, PINK_TRASHBIN)'
    str(Action(ActionKind.CONTRADICT, "ROBOT", "W_BOX", "PATRICK"))
    # 'contradict(ROBOT, PATRICK, W_BOX)': the addressee before the object, as the paper writes it
"""

from __future__ import annotations

import enum
from dataclasses import dataclass

__all__ = ["COMMUNICATIONS", "Action", "ActionKind"]


class ActionKind(enum.StrEnum):
    """What an action does."""

    #: a human walks to an object (the robot's base does not move)
    GO_TO = "go_to"
    #: an agent picks up an object it reaches
    PICK = "pick"
    #: an agent throws the object it holds into a container
    THROW = "throw"
    #: the robot tells an agent where an object is (the agent did not know)
    INFORM = "inform"
    #: the robot tells an agent that an object is not where it believes (a false belief)
    CONTRADICT = "contradict"


#: the kinds that are the robot speaking to someone
COMMUNICATIONS: frozenset[ActionKind] = frozenset({ActionKind.INFORM, ActionKind.CONTRADICT})


@dataclass(frozen=True, slots=True)
class Action:
    """One atomic action of one agent."""

    kind: ActionKind
    #: who does it (the robot, for a communication)
    agent: str
    #: what it is about
    object: str
    #: the container (``THROW``), the addressee (``INFORM``, ``CONTRADICT``), else ``None``
    target: str | None = None

    def __post_init__(self) -> None:
        needs_target = self.kind is ActionKind.THROW or self.kind in COMMUNICATIONS
        if needs_target and self.target is None:
            raise ValueError(f"{self.kind} by {self.agent} on {self.object} needs a target")
        if not needs_target and self.target is not None:
            raise ValueError(f"{self.kind} takes no target (got {self.target!r})")

    @property
    def is_communication(self) -> bool:
        """Whether it is the robot speaking (``inform``, ``contradict``)."""
        return self.kind in COMMUNICATIONS

    @property
    def addressee(self) -> str | None:
        """To whom a communication speaks (``None`` for a physical action)."""
        return self.target if self.is_communication else None

    def __str__(self) -> str:
        args: tuple[str | None, ...]
        if self.is_communication:
            args = (self.agent, self.target, self.object)
        elif self.target is not None:
            args = (self.agent, self.object, self.target)
        else:
            args = (self.agent, self.object)
        return f"{self.kind}({', '.join(str(a) for a in args)})"
