"""Chains of agents: whose beliefs about whose beliefs a model holds, and the model's id.

A chain is a tuple of agent ids read from the robot outwards: ``()`` is the robot's own beliefs
(the model ``myself``), ``("PATRICK",)`` what the robot believes Patrick believes (the model
``PATRICK``), ``("PATRICK", "BOB")`` what the robot believes Patrick believes Bob believes, and
``("PATRICK", "ROBOT")`` what it believes Patrick believes the robot itself believes. The robot
is the implicit first believer: a chain never starts with the robot, and never names one agent
twice in a row (Bob's beliefs about his own beliefs are his beliefs).

A chain's model id is its agents joined by :data:`SEPARATOR`, ``~``: ``PATRICK~BOB``. ``~`` is
one of RFC 3986's unreserved characters, so the id needs no escaping in a URL path segment
(``/models/PATRICK~BOB/sparql``) or query value, and it is plain text in JSON (events, the
socket protocol's model lists). No agent id holds it: agents named in statements are bare names
(letters, digits, ``_``, ``-``), scenario ids are ``[A-Za-z_][A-Za-z0-9_-]*``, and a model name
(``oro_server.models``) is letters, digits, ``_``, ``-`` and ``.``. So a model id splits into its
chain one way only.

Pure and standard-library only: the geometry worker and the knowledge core both read chains
here.
"""

from __future__ import annotations

from collections.abc import Collection, Iterator, Sequence
from typing import Final

__all__ = [
    "DEFAULT_DEPTH",
    "MYSELF",
    "SEPARATOR",
    "Chain",
    "chain_of",
    "chain_problem",
    "chains_up_to",
    "creation_order",
    "model_id",
]

#: Joins a chain's agents in its model id.
SEPARATOR: Final = "~"
#: The robot's own model: the empty chain.
MYSELF: Final = "myself"
#: How deep chains go unless a setting says otherwise (``PATRICK~BOB``: two agents).
DEFAULT_DEPTH: Final = 2

Chain = tuple[str, ...]


def model_id(chain: Sequence[str]) -> str:
    """The model id of ``chain``: ``myself`` for the empty chain, else its agents joined by
    ``~``."""
    return SEPARATOR.join(chain) if chain else MYSELF


def chain_of(model: str) -> Chain:
    """The chain a model id names: ``()`` for ``myself``, ``PATRICK~BOB`` -> ``("PATRICK",
    "BOB")``; any other name is a chain of one (its parts are not checked here:
    :func:`chain_problem`)."""
    if model == MYSELF:
        return ()
    return tuple(model.split(SEPARATOR))


def chain_problem(
    chain: Sequence[str],
    robot: str,
    depth: int,
    agents: Collection[str] | None = None,
) -> str | None:
    """What makes ``chain`` no chain the settings allow (``None``: it is one): deeper than
    ``depth`` agents, an empty agent id, an agent the robot's id starts it or repeated twice in
    a row, or (``agents`` given) an agent not among ``agents`` (the robot is always one)."""
    if len(chain) > depth:
        return f"it is {len(chain)} agents deep, and chains go {depth} deep at most"
    previous = robot
    for i, agent in enumerate(chain):
        if not agent:
            return f"its agent {i + 1} is empty"
        if agent == previous:
            if i == 0:
                return (
                    f"it starts with the robot ({robot!r}), whose own beliefs every chain "
                    "starts from"
                )
            return f"it names {agent!r} twice in a row"
        if agents is not None and agent != robot and agent not in agents:
            return f"{agent!r} is no agent"
        previous = agent
    return None


def chains_up_to(agents: Sequence[str], robot: str, depth: int) -> Iterator[Chain]:
    """Every chain of ``agents`` (the robot among them or not) up to ``depth`` agents, the
    empty one first, then by depth, each depth in the order of ``agents``."""
    everyone = list(dict.fromkeys([*agents, robot]))
    level: list[Chain] = [()]
    yield ()
    for _ in range(depth):
        level = [
            (*chain, agent)
            for chain in level
            for agent in everyone
            if agent != (chain[-1] if chain else robot)
        ]
        yield from level


def creation_order(models: Collection[str]) -> list[str]:
    """``models`` in an order that makes each chain's agents before it: by depth, then by
    name (a chain's model can only be made once each of its agents has one)."""
    return sorted(models, key=lambda model: (model.count(SEPARATOR), model))
