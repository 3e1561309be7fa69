"""The models: one per agent, the robot's own called ``myself``, and the names that reach them.

A :class:`Model` is one agent's beliefs: its reasoner (asserted facts and their closure) and its
timeline. The :class:`ModelRegistry` resolves names (``myself``, the robot's id as an alias of
it, ``all``), creates and forgets models; it stores nothing itself.

The model-name grammar, the one place it is defined (:func:`check_model_name`,
:data:`MODEL_NAME_RULE`): 1 to :data:`MAX_MODEL_NAME_CHARS` ASCII letters, digits, ``_``, ``-``
and ``.``, the first a letter or ``_``, the last not ``.``; ``all`` is not one (it names every
model). A name so made is a bare name of the statement grammar (the agent ``oro:NAME``), an IRI
local name, and a URL path segment and query value that needs no escaping (``/models/NAME``,
``/models/NAME/sparql``); ``,`` separates names in a path, ``~`` the agents of a chain (below).
A name a model cannot have is refused
(:class:`~oro_server.exceptions.InvalidModelName`), and so is a statement that makes such a name
an agent in the robot's model (see :mod:`oro_server.revisions`).

Chains (:mod:`contracts.chains`): a model may also be a chain of agents, their names joined by
``~`` (``PATRICK~BOB``: what the robot believes Patrick believes Bob believes). Each part is a
name of the grammar above and the whole at most :data:`MAX_MODEL_NAME_CHARS` long; the
registry makes one only when the chain is one its settings allow
(:func:`~contracts.chains.chain_problem`: at most ``depth`` agents, not starting with the robot,
no agent twice in a row) and every agent in it has a model (the robot: ``myself``).
"""

from __future__ import annotations

import re
import string
from collections.abc import Callable, Iterator, Sequence
from dataclasses import dataclass, field
from typing import Final

from contracts.chains import DEFAULT_DEPTH, SEPARATOR, Chain, chain_of, chain_problem
from contracts.errors import OroError
from oro_server.exceptions import InvalidArgument, InvalidModelName, UnknownModel
from oro_server.history import Timeline
from oro_server.namespaces import V, oro
from oro_server.reasoner import Reasoner
from oro_server.types import NamedNode, Triple

MYSELF = "myself"
ALL = "all"
#: The longest a model name may be, in characters (part of the grammar: a store's names must
#: stay valid from one run to the next, so this is no setting).
MAX_MODEL_NAME_CHARS: Final = 200
#: The model-name grammar, as the errors state it.
MODEL_NAME_RULE: Final = (
    f"1 to {MAX_MODEL_NAME_CHARS} ASCII letters, digits, '_', '-' and '.', starting with a "
    "letter or '_', not ending with '.', and not 'all'; or such names joined by '~' (a "
    "chain of agents)"
)
_MODEL_NAME: Final = re.compile(r"[A-Za-z_](?:[A-Za-z0-9_.-]*[A-Za-z0-9_-])?")
_FIRST_CHARS: Final = frozenset(string.ascii_letters + "_")
_NAME_CHARS: Final = _FIRST_CHARS | frozenset(string.digits + "-.")


@dataclass(slots=True)
class Model:
    name: str
    reasoner: Reasoner
    timeline: Timeline = field(default_factory=Timeline)

    @property
    def agent(self) -> NamedNode:
        """The agent whose beliefs these are (``myself`` for the robot; a chain's last agent)."""
        return oro(chain_of(self.name)[-1]) if self.name != MYSELF else V.myself

    @property
    def chain(self) -> Chain:
        """Whose beliefs about whose beliefs these are: ``()`` for ``myself``, ``("PATRICK",)``
        for an agent's model, ``("PATRICK", "BOB")`` for ``PATRICK~BOB``."""
        return chain_of(self.name)


def seed_facts(name: str, robot_id: str) -> list[Triple]:
    """What a new model starts with: ``myself owl:sameAs`` the agent it belongs to (a chain's
    last agent: in ``PATRICK~BOB``, ``myself`` is Bob)."""
    agent = oro(robot_id if name == MYSELF else chain_of(name)[-1])
    return [(V.myself, V.sameAs, agent)]


def model_name_problem(name: object) -> str | None:
    """What makes ``name`` no model name (``None``: it is one), against :data:`MODEL_NAME_RULE`."""
    if not isinstance(name, str):
        return f"a model name is a string, not {type(name).__name__}"
    if not name:
        return "a model name cannot be empty"
    if len(name) > MAX_MODEL_NAME_CHARS:
        return f"it is {len(name)} characters long"
    if name == ALL:
        return "'all' names every model, it cannot be a model"
    if SEPARATOR in name:
        for i, part in enumerate(name.split(SEPARATOR)):
            problem = _name_problem(part)
            if problem is not None:
                return f"its agent {i + 1} ({part!r}) is no name: {problem}"
        return None
    return _name_problem(name)


def _name_problem(name: str) -> str | None:
    if not name:
        return "it is empty"
    if _MODEL_NAME.fullmatch(name) is None:
        bad = next((c for c in name if c not in _NAME_CHARS), None)
        if bad is not None:
            return f"it holds {bad!r}"
        if name[0] not in _FIRST_CHARS:
            return f"it starts with {name[0]!r}"
        return "it ends with '.'"
    return None


def check_model_name(name: object) -> str:
    """``name`` if it is a model name; else :class:`InvalidModelName` naming it and the rule."""
    problem = model_name_problem(name)
    if problem is not None:
        shown = repr(name[:80] + "…" if isinstance(name, str) and len(name) > 80 else name)
        raise InvalidModelName(
            f"{shown} is not a model name ({problem}): a model name is {MODEL_NAME_RULE}",
            field="model",
            model=name if isinstance(name, str) else repr(name),
            rule=MODEL_NAME_RULE,
            reason=problem,
        )
    assert isinstance(name, str)
    return name


def unknown_chain_agent(model: str, chain: Chain, agent: str) -> UnknownModel:
    """The error for a chain naming an agent that has no model: 404 ``unknown_model`` (a
    client's "no such model"), its message and ``detail`` naming the chain and the agent."""
    error = UnknownModel(model)
    error.message = f"no model named {model!r}: its agent {agent!r} has no model"
    error.args = (error.message,)
    error.detail = {"model": model, "chain": list(chain), "agent": agent}
    return error


def missing_model(name: str) -> OroError:
    """The error for a model that is not there: :class:`InvalidModelName` if no model can have
    the name, else :class:`~oro_server.exceptions.UnknownModel`."""
    try:
        check_model_name(name)
    except InvalidModelName as error:
        return error
    return UnknownModel(name)


class ModelRegistry:
    def __init__(
        self, robot_id: str, make: Callable[[str], Model], depth: int = DEFAULT_DEPTH
    ) -> None:
        problem = model_name_problem(robot_id)
        if problem is not None:  # the id is an alias of `myself`: a model name like any other
            raise InvalidModelName(
                f"the robot's id {robot_id!r}, an alias of the model {MYSELF!r}, is not a model "
                f"name ({problem}): a model name is {MODEL_NAME_RULE}",
                field="robot_id",
                model=robot_id,
                rule=MODEL_NAME_RULE,
                reason=problem,
            )
        self.robot_id = robot_id
        #: how many agents deep a chain's model may be (``PATRICK~BOB``: 2)
        self.depth = depth
        self._make = make
        self._models: dict[str, Model] = {}

    def __contains__(self, name: object) -> bool:
        return isinstance(name, str) and self.canonical(name) in self._models

    def __iter__(self) -> Iterator[Model]:
        return iter(list(self._models.values()))

    def names(self) -> list[str]:
        """``myself`` first, then the others in the order they were made."""
        return list(self._models)

    def canonical(self, name: str) -> str:
        return MYSELF if name == self.robot_id else name

    def get(self, name: str) -> Model:
        model = self._models.get(self.canonical(name))
        if model is None:
            if SEPARATOR in name:
                self.check_chain(name)
            raise missing_model(name)
        return model

    def chains(self) -> dict[str, Chain]:
        """Each model's chain (``myself``: ``()``), in the order of :meth:`names`."""
        return {name: chain_of(name) for name in self._models}

    def check_chain(self, name: str) -> Chain:
        """The chain ``name`` names if the settings allow it and every agent in it has a model;
        else :class:`InvalidModelName` (too deep, starting with the robot, an agent twice in a
        row) or :class:`UnknownModel` (an agent with no model), each naming the chain."""
        check_model_name(name)
        chain = chain_of(name)
        problem = chain_problem(chain, self.robot_id, self.depth)
        if problem is None and MYSELF in chain:
            problem = f"it names {MYSELF!r}: a chain names the robot by its id, {self.robot_id!r}"
        if problem is not None:
            raise InvalidModelName(
                f"{name!r} is no chain of agents ({problem})",
                field="model",
                model=name,
                chain=list(chain),
                reason=problem,
            )
        missing = next((a for a in chain if a != self.robot_id and a not in self._models), None)
        if missing is not None:
            raise unknown_chain_agent(name, chain, missing)
        return chain

    def resolve(self, target: str | Sequence[str]) -> list[Model]:
        """One model, a list of them, or ``all``; every name must exist."""
        names = [target] if isinstance(target, str) else list(target)
        if not names:
            raise InvalidArgument("no model given", field="models")
        if ALL in names:
            return list(self._models.values())
        seen: dict[str, Model] = {}
        for name in names:
            model = self.get(name)
            seen.setdefault(model.name, model)
        return list(seen.values())

    def make(self, name: str) -> Model:
        """A new model, not yet registered (registered by :meth:`register` once committed);
        :class:`InvalidModelName` if ``name`` breaks the grammar."""
        name = self.canonical(check_model_name(name))
        if SEPARATOR in name:
            self.check_chain(name)
        return self._make(name)

    def restore(self, name: str) -> Model:
        """A model the store holds, not yet registered: its name is taken as it was stored (a
        store written under an older, looser grammar keeps its models, reachable by name)."""
        return self._make(self.canonical(name))

    def register(self, model: Model) -> None:
        self._models[model.name] = model

    def forget(self, name: str) -> Model:
        model = self.get(name)
        del self._models[model.name]
        return model
