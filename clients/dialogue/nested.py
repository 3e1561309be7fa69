"""Questions about what one agent believes another believes, answered from the chain's model.

"Where does Patrick think Bob thinks the box is?" is answered from the model of the chain
``("PATRICK", "BOB")`` (:func:`contracts.chains.model_id`: ``PATRICK~BOB``), which the geometry
worker writes up to its belief depth: the box's ``isIn`` / ``isOn`` / ``isNextTo`` there, or
that Patrick believes Bob knows he does not know (``hasKnownLocation false``). "Does Patrick
know where the box is?" compares the chain's model with its parent's (the robot's, for a chain
of one): the last believer *knows*, as the others believe him, when his chain places the thing
where his parent chain does (the same ``isIn``, ``isOn`` and ``isNextTo``).

The believers are named as the robot's model knows the humans: a name said matches a ``Human``
case-insensitively, and ``you`` is the robot (``I`` in the answers). A believer named twice in
a row counts once (Patrick's beliefs about his own are his), and the robot at the head of a
chain is dropped (what the robot believes it believes is what it believes).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

from clients.beliefs import LOCATION_PREDICATES
from clients.dialogue.descriptions import Describer
from clients.dialogue.phrases import (
    ROBOT_SELF,
    Placement,
    believed_sentence,
    do_not_know_what,
    do_not_know_whether,
    knows_sentence,
    not_known_sentence,
)
from clients.errors import UnknownModel
from clients.knowledge import MYSELF, KnowledgeClient
from contracts.chains import Chain, model_id

__all__ = ["Believers", "ChainAnswer", "believed", "believers", "does_know", "where_thinks"]


@dataclass(frozen=True, slots=True)
class Believers:
    """A question's believers: the ``chain`` of agent ids, and how the robot names each (the
    empty chain, the robot's own beliefs: ``I``)."""

    chain: Chain
    names: tuple[str, ...]


@dataclass(frozen=True, slots=True)
class ChainAnswer:
    """What the robot says, and whether it answers (``False``: it does not know)."""

    text: str
    answered: bool


def believers(robot_kb: KnowledgeClient, said: Sequence[str]) -> Believers | str:
    """The chain the names ``said`` (lower case) make, or the name that is nobody's."""
    humans = {str(b["h"]) for b in robot_kb.find(["?h rdf:type Human"])}
    robots = sorted({str(b["r"]) for b in robot_kb.find(["?r rdf:type Robot"])} - {MYSELF})
    by_name = {human.lower(): human for human in humans}
    if len(robots) == 1:
        by_name["you"] = robots[0]
    chain: list[str] = []
    for name in said:
        agent = by_name.get(name)
        if agent is None:
            return name
        if chain and chain[-1] == agent:
            continue
        chain.append(agent)
    while chain and robots and chain[0] == robots[0]:
        chain.pop(0)  # (its beliefs about its own beliefs: its beliefs)
    names = tuple(
        ROBOT_SELF if robots and agent == robots[0] else _name(robot_kb, agent) for agent in chain
    )
    return Believers(tuple(chain), names or (ROBOT_SELF,))


def _name(robot_kb: KnowledgeClient, agent: str) -> str:
    if robot_kb.find([f"{agent} rdfs:label ?label"]):
        return robot_kb.label(agent)
    return agent.capitalize()


def believed(
    kb: KnowledgeClient, chain: Chain, term: str, describer: Describer
) -> list[Placement] | None:
    """Where the chain's model puts ``term`` (``[]``: it says nothing, or the chain has no
    model, deeper than the worker's belief depth; ``None``: it knows it does not know,
    ``hasKnownLocation false``)."""
    name = model_id(chain)
    if name not in kb.models():
        return []
    model = kb.model(name)
    if model.check([f"{term} hasKnownLocation false"]):
        return None
    found: list[Placement] = []
    for predicate in LOCATION_PREDICATES:
        landmarks = sorted(
            {str(b["where"]) for b in model.find([f"{term} {predicate} ?where"])} - {term}
        )
        found.extend(Placement(predicate, describer.name(landmark)) for landmark in landmarks)
    return found


def where_thinks(
    kb: KnowledgeClient, who: Believers, term: str, describer: Describer
) -> ChainAnswer:
    """ "Where does Patrick think Bob thinks it is?", from the chain's model."""
    try:
        where = believed(kb, who.chain, term, describer)
    except UnknownModel:
        return ChainAnswer(do_not_know_what(who.names), answered=False)
    if where is None:
        return ChainAnswer(not_known_sentence(who.names), answered=True)
    if not where:
        return ChainAnswer(do_not_know_what(who.names), answered=False)
    return ChainAnswer(believed_sentence(who.names, where), answered=True)


def does_know(kb: KnowledgeClient, who: Believers, term: str, describer: Describer) -> ChainAnswer:
    """ "Does Bob think Patrick knows where it is?": the chain's model against its parent's."""
    try:
        where = believed(kb, who.chain, term, describer)
        parent = believed(kb, who.chain[:-1], term, describer)
    except UnknownModel:
        return ChainAnswer(do_not_know_whether(who.names), answered=False)
    if where is None:
        return ChainAnswer(not_known_sentence(who.names, "No"), answered=True)
    if not where or not parent:
        return ChainAnswer(do_not_know_whether(who.names), answered=False)
    if set(where) == set(parent):
        return ChainAnswer(knows_sentence(who.names), answered=True)
    return ChainAnswer(believed_sentence(who.names, where, "No"), answered=True)
