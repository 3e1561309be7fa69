"""The models: one per agent, the robot's own called ``myself``, and the names that reach them.

A :class:`Model` is one agent's beliefs: its reasoner (asserted facts and their closure) and its
timeline. The :class:`ModelRegistry` resolves names (``myself``, the robot's id as an alias of
it, ``all``), creates and forgets models; it stores nothing itself.
"""

from __future__ import annotations

from collections.abc import Callable, Iterator, Sequence
from dataclasses import dataclass, field

from oro_server.exceptions import InvalidArgument, UnknownModel
from oro_server.history import Timeline
from oro_server.namespaces import V, oro
from oro_server.reasoner import Reasoner
from oro_server.types import NamedNode, Triple

MYSELF = "myself"
ALL = "all"
#: Characters a model name may not hold (ambiguous in paths, IRIs and comma-separated lists).
_FORBIDDEN = set("/\\?#<>\"', \t\r\n")
_MAX_NAME = 200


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


def check_model_name(name: object) -> str:
    if not isinstance(name, str) or not name or len(name) > _MAX_NAME:
        raise InvalidArgument(
            f"a model name is 1 to {_MAX_NAME} characters, got {name!r}", field="model"
        )
    bad = sorted(set(name) & _FORBIDDEN)
    if bad:
        raise InvalidArgument(
            f"model name {name!r} may not contain {''.join(bad)!r}", field="model", model=name
        )
    if name == ALL:
        raise InvalidArgument("'all' names every model, it cannot be a model", field="model")
    return name


class ModelRegistry:
    def __init__(self, robot_id: str, make: Callable[[str], Model]) -> None:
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
            raise UnknownModel(name)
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
        """A new model, not yet registered (registered by :meth:`register` once committed)."""
        return self._make(self.canonical(check_model_name(name)))

    def register(self, model: Model) -> None:
        self._models[model.name] = model

    def forget(self, name: str) -> Model:
        model = self.get(name)
        del self._models[model.name]
        return model
