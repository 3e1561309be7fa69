"""The models: one per agent, the robot's own called ``myself``, and the names that reach them.

A :class:`Model` is one agent's beliefs: its reasoner (asserted facts and their closure) and its
timeline. The :class:`ModelRegistry` resolves names (``myself``, the robot's id as an alias of
it, ``all``), creates and forgets models; it stores nothing itself.

The model-name grammar, the one place it is defined (:func:`check_model_name`,
:data:`MODEL_NAME_RULE`): 1 to :data:`MAX_MODEL_NAME_CHARS` ASCII letters, digits, ``_``, ``-``
and ``.``, the first a letter or ``_``, the last not ``.``; ``all`` is not one (it names every
model). A name so made is a bare name of the statement grammar (the agent ``oro:NAME``), an IRI
local name, and a URL path segment and query value that needs no escaping (``/models/NAME``,
``/models/NAME/sparql``); ``,`` separates names in a path, ``.`` and ``-`` leave room for names
made of names (``PATRICK.BOB``). A name a model cannot have is refused
(:class:`~oro_server.exceptions.InvalidModelName`), and so is a statement that makes such a name
an agent in the robot's model (see :mod:`oro_server.revisions`).
"""

from __future__ import annotations

import re
import string
from collections.abc import Callable, Iterator, Sequence
from dataclasses import dataclass, field
from typing import Final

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
    "letter or '_', not ending with '.', and not 'all'"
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
        """The agent whose beliefs these are (``myself`` for the robot)."""
        return oro(self.name) if self.name != MYSELF else V.myself


def seed_facts(name: str, robot_id: str) -> list[Triple]:
    """What a new model starts with: ``myself owl:sameAs`` the agent it belongs to."""
    agent = oro(robot_id if name == MYSELF else name)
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


def missing_model(name: str) -> OroError:
    """The error for a model that is not there: :class:`InvalidModelName` if no model can have
    the name, else :class:`~oro_server.exceptions.UnknownModel`."""
    try:
        check_model_name(name)
    except InvalidModelName as error:
        return error
    return UnknownModel(name)


class ModelRegistry:
    def __init__(self, robot_id: str, make: Callable[[str], Model]) -> None:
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
            raise missing_model(name)
        return model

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
        return self._make(self.canonical(check_model_name(name)))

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
