"""What an agent looks at: of some candidates, the nearest whose centre lies in a narrow cone
along its gaze (``settings.look_cone_half_deg``, with its hysteresis: what it looked at last
frame keeps the looser threshold). For several agents at once, in arrays.

Pure: poses and centres in, ids out.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
from numpy.typing import NDArray

from geometry.scene.meshes import rotation_matrix
from geometry.settings import Below
from geometry.types import AgentState

FloatArray = NDArray[np.float64]


def nearest_in_cones(
    states: Sequence[AgentState],
    ids: Sequence[str],
    centres: FloatArray,
    candidates: NDArray[np.bool_],
    previous: Sequence[str | None],
    cone: Below,
) -> list[str | None]:
    """What each agent looks at: agent ``a`` (``states[a]``, what it looked at last frame
    ``previous[a]``) chooses among the ids ``k`` with ``candidates[a, k]`` (none of them
    itself; ``centres``: ``(len(ids), 3)``) the nearest whose centre is within ``cone``
    (degrees) of its gaze (its head's x axis). Of the candidates at the same, least distance,
    the first id in sorted order. ``None``: nothing."""
    looked: list[str | None] = [None] * len(states)
    if not ids or not len(states):
        return looked
    eyes = np.array([state.head.position for state in states], dtype=np.float64)
    vectors = centres[None, :, :] - eyes[:, None, :]  # (agents, ids, 3)
    distances = np.sqrt(np.einsum("aij,aij->ai", vectors, vectors))
    gazes = np.stack([rotation_matrix(state.head)[:, 0] for state in states])
    with np.errstate(divide="ignore", invalid="ignore"):
        cosines = np.clip(np.einsum("aij,aj->ai", vectors, gazes) / distances, -1.0, 1.0)
    angles = np.degrees(np.arccos(np.where(distances > 0, cosines, 1.0)))
    limits = np.full(angles.shape, cone.enter)
    index = {ident: k for k, ident in enumerate(ids)}
    for a, before in enumerate(previous):
        if before is not None and before in index:
            limits[a, index[before]] = cone.leave  # Below.holds, held before
    ranked = np.where(candidates & (angles <= limits), distances, np.inf)
    nearest = np.argmin(ranked, axis=1).tolist()
    for a, k in enumerate(nearest):
        least = ranked[a, k]
        if not np.isfinite(least):
            continue
        ties = np.flatnonzero(ranked[a] == least).tolist()
        looked[a] = ids[k] if len(ties) == 1 else min(ids[t] for t in ties)
    return looked
