"""What the facts' computation remembers from frame to frame: :class:`FactMemos`.

Three memos, none of which changes an answer (each is what computing again would give): the
statement grids of the ids the frames ask about, the static facts of the last scene, and what
each agent looks at in the fact sets returned (the next frame's ``previous``). They belong to
whoever owns the frames: the :class:`~geometry.worker.Worker` keeps one for its life and passes
it into :func:`~geometry.relations.perspective.perspective_facts`; a call without one gets a fresh
one (the same facts, computed from nothing).
"""

from __future__ import annotations

import weakref
from collections.abc import Callable

import numpy as np
from numpy.typing import NDArray

from geometry.types import AgentSpec, Entity, Scene, Statement

__all__ = ["FactMemos", "statement_grid"]

#: how many statement grids are kept (the frames of a scene ask for a few id sets: each
#: distinct view's objects and agents, for the directions and for what is visible)
GRIDS_KEPT = 32

_GridKey = tuple[tuple[str, ...], tuple[str, ...], tuple[str, ...]]
_SceneKey = tuple[tuple[Entity, ...], tuple[AgentSpec, ...]]


def statement_grid(
    subjects: tuple[str, ...], predicates: tuple[str, ...], objects: tuple[str, ...]
) -> NDArray[np.object_]:
    """``[o, p, s]``: the statement ``f"{subjects[s]} {predicates[p]} {objects[o]}"``, for
    every triple at once; read-only (it is shared: see :meth:`FactMemos.statement_grid`)."""
    grid = np.empty((len(objects), len(predicates), len(subjects)), dtype=object)
    for o, obj in enumerate(objects):
        for p, predicate in enumerate(predicates):
            grid[o, p, :] = [f"{s} {predicate} {obj}" for s in subjects]
    grid.flags.writeable = False
    return grid


class FactMemos:
    """The memos of one owner of frames (see the module docstring)."""

    __slots__ = ("__weakref__", "_grids", "_looks", "_static")

    def __init__(self) -> None:
        #: the last few grids asked for, the least recently asked first
        self._grids: dict[_GridKey, NDArray[np.object_]] = {}
        #: the last scene's entities and agents, its static facts, and whether one of them
        #: mentions ``looksAt``
        self._static: tuple[_SceneKey, frozenset[Statement], bool] | None = None
        #: by the id of a set of facts returned (while it lives): what each agent looks at in it
        self._looks: dict[int, tuple[weakref.ref[frozenset[Statement]], dict[str, str]]] = {}

    def statement_grid(
        self, subjects: tuple[str, ...], predicates: tuple[str, ...], objects: tuple[str, ...]
    ) -> NDArray[np.object_]:
        """:func:`statement_grid`, remembered for the last :data:`GRIDS_KEPT` argument
        triples: the frames of a scene ask for the same ids, and get the same string objects
        (their hashes computed once, found in the last frame's facts by identity)."""
        key = (subjects, predicates, objects)
        grids = self._grids
        grid = grids.pop(key, None)
        if grid is None:
            grid = statement_grid(subjects, predicates, objects)
            if len(grids) >= GRIDS_KEPT:
                del grids[next(iter(grids))]
        grids[key] = grid  # the most recently asked: last
        return grid

    def static_facts(
        self, scene: Scene, compute: Callable[[Scene], frozenset[Statement]]
    ) -> tuple[frozenset[Statement], bool]:
        """``compute(scene)``, the facts every model holds whatever happens, remembered for the
        last scene's entities and agents (every frame asks again); and whether one of them has
        ``looksAt`` in it (then :meth:`remember_looks` is not for its fact sets)."""
        key = (tuple(scene.entities.values()), tuple(scene.agents.values()))
        memo = self._static
        if memo is not None and memo[0] == key:
            return memo[1], memo[2]
        facts = compute(scene)
        looks = any("looksAt" in statement for statement in facts)
        self._static = (key, facts, looks)
        return facts, looks

    def remember_looks(self, facts: frozenset[Statement], looks: dict[str, str]) -> None:
        """Remember ``looks`` (agent -> what it looks at) for ``facts``, a set of facts
        returned (the next frame's ``previous``), until it is freed."""
        key = id(facts)
        memos = weakref.ref(self)  # not self: the memos and their sets' references no cycle

        def forget(ref: weakref.ref[frozenset[Statement]]) -> None:
            owner = memos()
            if owner is not None and owner._looks.get(key, (None,))[0] is ref:
                del owner._looks[key]

        self._looks[key] = (weakref.ref(facts, forget), looks)

    def looks(self, previous: frozenset[Statement]) -> dict[str, str] | None:
        """What :meth:`remember_looks` remembered for ``previous`` (while it lives), if any."""
        remembered = self._looks.get(id(previous))
        if remembered is not None and remembered[0]() is previous:
            return remembered[1]
        return None
