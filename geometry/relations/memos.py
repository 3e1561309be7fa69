"""What the facts' computation remembers from frame to frame: :class:`FactMemos`.

Two memos, neither of which changes an answer (each is what computing again would give), both
keyed by values: the fact grids of the ids the frames ask about, and the static facts of the
last scene. They belong to whoever owns the frames: the :class:`~geometry.worker.Worker` keeps
one for its life and passes it in the frame's
:class:`~geometry.relations.perspective.FrameContext`; a context made without one gets a fresh
one (the same facts, computed from nothing).
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np
from numpy.typing import NDArray

from contracts.facts import ModelFact, Predicate
from geometry.types import AgentSpec, Entity, Scene

__all__ = ["FactMemos", "fact_grid"]

#: how many fact grids are kept (the frames of a scene ask for a few id sets: each distinct
#: view's objects and agents, for the directions and for what is visible)
GRIDS_KEPT = 32

_GridKey = tuple[tuple[str, ...], tuple[Predicate, ...], tuple[str, ...]]
_SceneKey = tuple[tuple[Entity, ...], tuple[AgentSpec, ...]]


def fact_grid(
    subjects: tuple[str, ...], predicates: tuple[Predicate, ...], objects: tuple[str, ...]
) -> NDArray[np.object_]:
    """``[o, p, s]``: the fact ``(subjects[s], predicates[p], objects[o])``, for every
    triple at once; read-only (it is shared: see :meth:`FactMemos.fact_grid`)."""
    grid = np.empty((len(objects), len(predicates), len(subjects)), dtype=object)
    for o, obj in enumerate(objects):
        for p, predicate in enumerate(predicates):
            # one object per cell: each fact stays a tuple, never a row of the array
            row = ((s, predicate, obj) for s in subjects)
            grid[o, p, :] = np.fromiter(row, dtype=object, count=len(subjects))
    grid.flags.writeable = False
    return grid


class FactMemos:
    """The memos of one owner of frames (see the module docstring)."""

    __slots__ = ("_grids", "_static")

    def __init__(self) -> None:
        #: the last few grids asked for, the least recently asked first
        self._grids: dict[_GridKey, NDArray[np.object_]] = {}
        #: the last scene's entities and agents, and its static facts
        self._static: tuple[_SceneKey, frozenset[ModelFact]] | None = None

    def fact_grid(
        self, subjects: tuple[str, ...], predicates: tuple[Predicate, ...], objects: tuple[str, ...]
    ) -> NDArray[np.object_]:
        """:func:`fact_grid`, remembered for the last :data:`GRIDS_KEPT` argument triples
        (compared by value): the frames of a scene ask for the same ids, and get the same fact
        objects."""
        key = (subjects, predicates, objects)
        grids = self._grids
        grid = grids.pop(key, None)
        if grid is None:
            grid = fact_grid(subjects, predicates, objects)
            if len(grids) >= GRIDS_KEPT:
                del grids[next(iter(grids))]
        grids[key] = grid  # the most recently asked: last
        return grid

    def static_facts(
        self, scene: Scene, compute: Callable[[Scene], frozenset[ModelFact]]
    ) -> frozenset[ModelFact]:
        """``compute(scene)``, the facts every model holds whatever happens, remembered for the
        last scene's entities and agents (compared by value: every frame asks again)."""
        key = (tuple(scene.entities.values()), tuple(scene.agents.values()))
        memo = self._static
        if memo is not None and memo[0] == key:
            return memo[1]
        facts = compute(scene)
        self._static = (key, facts)
        return facts

    def clear(self) -> None:
        """Forget everything (the next frames compute it again)."""
        self._grids.clear()
        self._static = None
