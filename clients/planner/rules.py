"""The social rules: what each kind of action costs, which the planner minimises.

Costs are in abstract *effort points* (no physical unit); a plan's cost is the sum of its
actions' costs, and the planner returns a least-cost plan. Tuning them tunes the robot's level
of cooperation, as HATP's social rules do:

- ``human_effort > robot_effort``: the robot does the reaching it can (spare the human);
- a high ``speech``: avoid talking when another allocation of the work needs no explanation;
- a high ``walk``: take first what one reaches from where one stands.

Every cost must be finite and non-negative (the search prunes on partial costs).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, fields

from clients.planner.actions import Action, ActionKind

__all__ = ["DEFAULT_RULES", "SocialRules"]


@dataclass(frozen=True, slots=True)
class SocialRules:
    """Per-action costs, by what the action is and who does it (effort points)."""

    #: one ``pick`` or ``throw`` by the robot
    robot_effort: float = 1.0
    #: one ``pick`` or ``throw`` by a human
    human_effort: float = 1.0
    #: one ``go_to`` (only humans walk)
    walk: float = 2.0
    #: one ``inform`` or ``contradict`` (the robot speaking: needless speech is avoided)
    speech: float = 1.0

    def __post_init__(self) -> None:
        for f in fields(self):
            value = getattr(self, f.name)
            if isinstance(value, bool) or not isinstance(value, int | float):
                raise TypeError(f"SocialRules.{f.name} must be a number, not {value!r}")
            if not math.isfinite(value) or value < 0:
                raise ValueError(
                    f"SocialRules.{f.name} must be a finite, non-negative cost, not {value!r}"
                )

    def effort(self, agent: str, robot: str) -> float:
        """What one ``pick`` or ``throw`` by ``agent`` costs (``robot``: the robot's id)."""
        return self.robot_effort if agent == robot else self.human_effort

    def cost(self, action: Action, robot: str) -> float:
        """What ``action`` costs, ``robot`` being the robot's id."""
        match action.kind:
            case ActionKind.GO_TO:
                return self.walk
            case ActionKind.INFORM | ActionKind.CONTRADICT:
                return self.speech
            case ActionKind.PICK | ActionKind.THROW:
                return self.effort(action.agent, robot)


#: the rules :func:`~clients.planner.plan` uses unless told otherwise
DEFAULT_RULES = SocialRules()
