"""What the executive checks against the current models before an action, and what tells it
that the world changed under the plan: pure functions over belief snapshots.

- :func:`precondition`: why a physical action cannot be done now (``None``: it can): a ``pick``
  needs its agent's hands free, the object on the table, not in anyone's hand and within the
  agent's reach in the robot's model (``OBJ isReachableBy AGENT``); a ``throw`` needs the object
  in the agent's hand; a ``go_to`` needs the object on the table;
- :func:`needed_communication`: what the robot must tell a human first for him to act on the
  robot's belief (the human does not know, or believes another position, now);
- :func:`moved`: the first object still to be handled whose place in the robot's model is not
  the one the plan was made with (someone moved it during the execution).
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping

from clients.beliefs import BeliefSnapshot, Knowledge, Location
from clients.planner import Action, ActionKind

__all__ = ["describe", "moved", "needed_communication", "precondition"]

#: the physical actions that need the agent to know where their object is
NEEDS_POSITION = frozenset({ActionKind.GO_TO, ActionKind.PICK})


def describe(location: Location) -> str:
    """A place in words: ``next to PINK_TRASHBIN, on TABLE`` (``nowhere known``: empty)."""
    words = {"isNextTo": "next to", "isIn": "in", "isOn": "on"}
    order = list(words)
    ranked = sorted(location, key=lambda pl: (order.index(pl[0]) if pl[0] in order else 9, pl))
    parts = [f"{words.get(p, p)} {landmark}" for p, landmark in ranked]
    return ", ".join(parts) or "nowhere known"


def _on_table(beliefs: BeliefSnapshot, obj: str, container: str | None) -> bool:
    location = beliefs.location(obj)
    return bool(location) and ("isIn", container) not in location


def precondition(
    beliefs: BeliefSnapshot,
    action: Action,
    holding: Mapping[str, str],
    container: str | None = None,
) -> str | None:
    """Why ``action`` (physical) cannot be done now, in words; ``None`` when it can.
    ``holding``: what each agent holds (agent -> object)."""
    agent, obj = action.agent, action.object
    held = holding.get(agent)
    if action.kind is ActionKind.THROW:
        if held != obj:
            hands = "empty-handed" if held is None else f"holding {held}"
            return f"{agent} does not hold {obj} ({hands})"
        return None
    holder = next((a for a, o in holding.items() if o == obj), None)
    if holder is not None and holder != agent:
        return f"{obj} is in {holder}'s hand"
    if not _on_table(beliefs, obj, container):
        return f"{obj} is not on the table any more ({describe(beliefs.location(obj))})"
    if action.kind is ActionKind.PICK:
        if held is not None:
            return f"{agent} already holds {held}"
        if not beliefs.reaches(agent, obj):
            return (
                f"{obj} is not within {agent}'s reach: the robot's model has no "
                f"{obj} isReachableBy {agent}"
            )
    return None


def needed_communication(beliefs: BeliefSnapshot, action: Action) -> Action | None:
    """The ``inform`` / ``contradict`` a human needs now before ``action`` (``None``: none)."""
    if action.kind not in NEEDS_POSITION or action.agent not in beliefs.humans:
        return None
    knowledge = beliefs.knowledge(action.agent, action.object)
    if knowledge is Knowledge.UNKNOWN:
        return Action(ActionKind.INFORM, beliefs.robot, action.object, action.agent)
    if knowledge is Knowledge.DISTINCT:
        return Action(ActionKind.CONTRADICT, beliefs.robot, action.object, action.agent)
    return None


def moved(before: BeliefSnapshot, now: BeliefSnapshot, objects: Iterable[str]) -> str | None:
    """Why the plan made over ``before`` no longer fits ``now``: the first of ``objects``
    (sorted) whose place in the robot's model changed, in words; ``None``: none did."""
    for obj in sorted(objects):
        then, place = before.location(obj), now.location(obj)
        if then != place:
            return f"{obj} moved: it was {describe(then)}, it is {describe(place)}"
    return None
