"""The models a call names, KnowledgeCore's way, resolved to this server's models.

``None`` (also ``[]`` and ``""``) is the robot's model; ``default`` is an alias of ``myself``
(so is the robot's id); the list item ``all`` is every model that exists now (only the exact
item: ``"hallway"`` is no ``all``); a name no model has yet creates that model, as KnowledgeCore
does (a name outside the model-name grammar is an error naming it). Names come back each once,
in order.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Final

from oro_server.kb import KnowledgeBase
from oro_server.models import ALL, MYSELF

#: KnowledgeCore's name for the robot's model
DEFAULT: Final = "default"


def resolve(kb: KnowledgeBase, names: Sequence[str] | None) -> list[str]:
    if not names:
        return [MYSELF]
    if ALL in names:
        return kb.models()
    chosen: dict[str, None] = {}
    for given in names:
        model = MYSELF if given == DEFAULT else given
        if not kb.has_model(model):
            kb.create_model(model)
        chosen[MYSELF if model == kb.settings.robot_id else model] = None
    return list(chosen)


def one(kb: KnowledgeBase, name: str | None) -> str:
    """A single model (``details``, ``sparql``)."""
    return resolve(kb, None if name is None else [name])[0]
