"""What :class:`~geometry.sight.visibility.Visibility` remembers for one frame
(:class:`SightFrame`): made by :meth:`~geometry.sight.visibility.Visibility.prepare`, dropped by
the next one, so that nothing in it outlives its frame.

Every memo in it is keyed by values: agent ids, caps, layers' serials
(:attr:`~geometry.sight.layers.Layer.serial`), snapshots' serials
(:attr:`~geometry.sight.occlusion_cache.Snapshot.serial`), and placements compared by
equality; none by an object's identity.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from geometry.sight.casting import BodyExits
from geometry.sight.layers import Layer
from geometry.sight.occlusion_cache import Changes, Snapshot
from geometry.types import AgentState, Pose

FloatArray = NDArray[np.float64]

#: how many sets of placements other than the prepared ones a frame remembers the layers of
OTHERS_REMEMBERED = 64


@dataclass(slots=True)
class Placed:
    """One set of placements a frame was asked about, and what was made for it (``None``: not
    yet)."""

    #: a copy of the placements
    placements: dict[str, Pose]
    #: their layers (the furniture's, then the movable objects' and the bodies')
    layers: list[Layer] | None = None
    #: what those layers hold (the placements and the present agents' bodies)
    snapshot: Snapshot | None = None


class SightFrame:
    """One frame's placements, the present agents and their bodies, and every memo that lives
    for that frame only.

    :param half_size: half the size of an entity's or agent's mesh
    :param recalling: whether the views at the prepared placements use their caches this frame
        (see :func:`~geometry.sight.occlusion_cache.mostly_moved`)
    """

    def __init__(
        self,
        placements: Mapping[str, Pose],
        bodies: dict[str, Pose],
        present: dict[str, AgentState],
        half_size: Callable[[str], FloatArray],
        recalling: bool,
    ) -> None:
        self.placements: dict[str, Pose] = dict(placements)
        self.bodies = bodies
        self.present = present
        self.recalling = recalling
        #: the observers whose rays may start where they leave their own body's box
        self.exits = BodyExits(half_size, bodies)
        #: the prepared placements, their layers (set by :meth:`take_layers`), their snapshot
        self.prepared = Placed(self.placements)
        #: the other placements asked about, the least recently added first
        self._others: list[Placed] = []
        #: visible shares against the prepared placements: (agent, the cap they were computed
        #: up to) -> (its state, target -> share)
        self._shares: dict[tuple[str, float], tuple[AgentState, dict[str, float]]] = {}
        #: what moved between two snapshots, by their serials (old, new)
        self.moves: dict[tuple[int, int], Changes] = {}

    def take_layers(self, layers: list[Layer]) -> None:
        """Set the prepared placements' layers."""
        self.prepared.layers = layers

    def is_prepared(self, placements: Mapping[str, Pose]) -> bool:
        """Whether ``placements`` are the prepared ones (the same mapping, or an equal one)."""
        return placements is self.placements or placements == self.placements

    def placed(self, placements: Mapping[str, Pose], prepared: bool | None = None) -> Placed:
        """The entry of ``placements`` (``prepared``: whether they are the prepared ones, if
        known), made on first use; equal placements share one."""
        if prepared if prepared is not None else self.is_prepared(placements):
            return self.prepared
        for entry in self._others:
            if entry.placements is placements or entry.placements == placements:
                return entry
        entry = Placed(dict(placements))
        self._others.append(entry)
        del self._others[:-OTHERS_REMEMBERED]
        return entry

    def snapshot(self, entry: Placed) -> Snapshot:
        """What the layers of ``entry``'s placements hold: the placements and the bodies."""
        if entry.snapshot is None:
            entry.snapshot = Snapshot({**entry.placements, **self.bodies})
        return entry.snapshot

    def shares_memo(self, agent_id: str, state: AgentState, up_to: float) -> dict[str, float]:
        """The remembered shares (computed up to ``up_to``) of the agent in that state, against
        the prepared placements: filled by the caller; a new state starts afresh."""
        key = (agent_id, up_to)
        entry = self._shares.get(key)
        if entry is None or not (entry[0] is state or entry[0] == state):
            entry = (state, {})
            self._shares[key] = entry
        return entry[1]
