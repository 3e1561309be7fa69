"""The occlusion cache: whether each sample ray from an agent's eye reached its target, kept
from frame to frame while nothing it depends on changed (see :mod:`geometry.sight.visibility`).

Whether a ray from the eye reaches a sample point depends on the eye, the point (its target's
pose) and what lies on the segment between them; not on where the agent looks (the field of
view is tested apart, every time). So a view's results are kept per target and sample point
(:class:`ViewCache`) and dropped by what changed since they were cast (:meth:`ViewCache.update`):

- everything, when the eye moved, the agent's own body moved (its rays pass through it), the
  way its rays leave its body changed, or a layer's ray-casting precision frame changed (Embree
  works in single precision, in a frame made from the whole layer's extent);
- otherwise a target's rays, when it moved or when the segment from the eye to its bounding
  sphere's centre, widened by its radius, meets the old or the new box of something that moved
  (appeared or went away): a conservative test, that drops more than needed, never less.

When at least half of what the layers hold moved since the last frame (:func:`mostly_moved`,
decided once a frame), the views at the frame's placements neither look their results up nor
keep them: casting every ray costs less than the bookkeeping. Their caches keep what they had
and the snapshot it was cast at, so that the next frame that uses them drops what changed since.

Answers are the same as casting every ray again (the tests compare the two over random scenes
and motions).
"""

from __future__ import annotations

import itertools
from collections import OrderedDict
from collections.abc import Callable, Hashable, Mapping, Sequence
from dataclasses import dataclass, field

import numpy as np
from numpy.typing import NDArray

from geometry.sight.kernels import segments_meet_boxes as compiled_segments_meet_boxes
from geometry.types import Pose, Vec3

FloatArray = NDArray[np.float64]
BoolArray = NDArray[np.bool_]

#: how much each moved box is widened in the segment test, metres (conservative: a ray that
#: grazes a box within this of its faces has its result dropped too; it changes no answer)
BOX_MARGIN_M = 1e-3


@dataclass(frozen=True, slots=True)
class ViewState:
    """What every ray of a view depends on besides the targets and the occluders' poses."""

    eye: Vec3
    #: the agent's own body pose (``None``: not in the scene)
    body: Pose | None
    #: per layer: its precision frame, and whether the agent's rays leave its body's box there
    layers: tuple[Hashable, ...]


#: the next snapshot's serial
_next_serial = itertools.count().__next__


@dataclass(frozen=True, slots=True)
class Snapshot:
    """What the layers hold at some placements (the entities' poses and the bodies'), named by
    a serial unique in the process and never reused (what moved between two snapshots is
    remembered by their serials)."""

    poses: Mapping[str, Pose]
    serial: int = field(default_factory=_next_serial)


#: the snapshot of an empty scene (what a new view cache was cast at)
EMPTY = Snapshot({})


@dataclass(frozen=True, slots=True)
class Changes:
    """What moved between two snapshots: the ids, and the world boxes ``(m, 2, 3)`` each had
    before and has after (where it was placed)."""

    ids: Sequence[str]
    boxes: FloatArray
    #: the ids' rows in :class:`Targets` (those that are targets)
    rows: NDArray[np.intp]


def moved_between(old: Mapping[str, Pose], new: Mapping[str, Pose]) -> list[str]:
    """The ids placed differently in ``new`` than in ``old`` (moved, appeared or gone)."""
    if old is new:
        return []
    moved = [i for i, pose in new.items() if (was := old.get(i)) is not pose and was != pose]
    moved.extend(i for i in old if i not in new)
    return moved


def mostly_moved(old: Mapping[str, Pose], new: Mapping[str, Pose]) -> bool:
    """Whether at least half of what ``new`` holds is placed differently in ``old`` (moved or
    appeared; what went away counts too): then a view's cache would drop (nearly) everything
    (see :meth:`ViewCache.update`), and its bookkeeping would cost more than it saves. Stops
    counting as soon as the answer is known."""
    if old is new:
        return False
    gone = sum(1 for i in old if i not in new)
    needed = (len(new) + 1) // 2 - gone  # moved or appeared, out of ``new``
    if needed <= 0:
        return True
    left = len(new)
    for i, pose in new.items():
        was = old.get(i)
        if was is not pose and was != pose:
            needed -= 1
            if needed == 0:
                return True
        left -= 1
        if left < needed:  # too few left to reach half
            return False
    return False


def segments_meet_boxes(
    start: FloatArray, ends: FloatArray, radii: FloatArray, boxes: FloatArray
) -> BoolArray:
    """Whether each segment ``start -> ends[k]`` comes within ``radii[k]`` of one of the boxes
    (``(m, 2, 3)``: lo and hi): a slab test against each box widened by the radius (a box around
    the true region: conservative), in a kernel (:mod:`geometry.sight.kernels`: each
    segment stops at the first box it meets)."""
    meets = np.zeros(len(ends), dtype=bool)
    if len(boxes) == 0 or len(ends) == 0:
        return meets
    compiled_segments_meet_boxes(
        np.ascontiguousarray(start, dtype=np.float64),
        np.ascontiguousarray(ends, dtype=np.float64),
        np.ascontiguousarray(radii, dtype=np.float64),
        np.ascontiguousarray(boxes, dtype=np.float64).reshape(-1, 3),
        meets,
    )
    return meets


class Targets:
    """What every view shares about the targets: each one's row, and the radius of the sphere
    around its box's centre (its pose's position) that holds its box, and so its sample points."""

    def __init__(self, samples: int, half_size: Callable[[str], FloatArray]) -> None:
        self.samples = samples
        self._half_size = half_size
        self.rows: dict[str, int] = {}
        self.radii: FloatArray = np.zeros(0)

    def rows_of(self, ids: Sequence[str]) -> NDArray[np.intp]:
        """The rows of ``ids`` (new ones added)."""
        rows = self.rows
        new = list(dict.fromkeys(i for i in ids if i not in rows))
        if new:
            start = len(rows)
            rows.update((i, start + k) for k, i in enumerate(new))
            radii = [float(np.linalg.norm(self._half_size(i))) for i in new]
            self.radii = np.concatenate([self.radii, radii])
        return np.fromiter((rows[i] for i in ids), dtype=np.intp, count=len(ids))


class ViewCache:
    """One agent's ray results at one kind of placements: per target (a row of
    :class:`Targets`) and sample point (a column), whether it is known and whether the ray
    reached it; and per target where it was (its pose's position) when they were cast."""

    def __init__(self, targets: Targets) -> None:
        self.targets = targets
        self.known: BoolArray = np.zeros((0, targets.samples), dtype=bool)
        self.reached: BoolArray = np.zeros((0, targets.samples), dtype=bool)
        self.centres: FloatArray = np.zeros((0, 3))
        self.state: ViewState | None = None
        #: what the layers held when the results were cast
        self.snapshot: Snapshot = EMPTY

    def update(
        self,
        state: ViewState,
        snapshot: Snapshot,
        changes: Callable[[Snapshot, Snapshot], Changes],
    ) -> None:
        """Drop what the change from the last state and snapshot to these may have changed
        (``changes``: what moved between two snapshots, and their old and new boxes)."""
        grow = len(self.targets.rows) - len(self.known)
        if grow > 0:
            extra = np.zeros((grow, self.targets.samples), dtype=bool)
            self.known = np.concatenate([self.known, extra])
            self.reached = np.concatenate([self.reached, extra])
            self.centres = np.concatenate([self.centres, np.zeros((grow, 3))])
        if self.state != state:
            self.known[:] = False
        elif self.known.any():
            change = changes(self.snapshot, snapshot)
            if len(change.ids):
                self._drop_moved(change)
        self.state = state
        self.snapshot = snapshot

    def _drop_moved(self, change: Changes) -> None:
        moved = change.rows[change.rows < len(self.known)]
        if 2 * len(moved) >= len(self.known):  # most moved: the test would keep little
            self.known[:] = False
            return
        self.known[moved] = False
        candidates = np.flatnonzero(self.known.any(axis=1))
        if len(candidates) == 0 or len(change.boxes) == 0:
            return
        assert self.state is not None
        eye = np.asarray(self.state.eye, dtype=np.float64)
        hit = segments_meet_boxes(
            eye, self.centres[candidates], self.targets.radii[candidates], change.boxes
        )
        self.known[candidates[hit]] = False


class OcclusionCache:
    """The views' caches, by key (an agent and which placements), the least recently used
    forgotten first, and what they share about the targets."""

    def __init__(self, samples: int, size: int, half_size: Callable[[str], FloatArray]) -> None:
        self.samples = samples
        self._half_size = half_size
        self.targets = Targets(samples, half_size)
        self._size = size
        self._views: OrderedDict[Hashable, ViewCache] = OrderedDict()

    def view(self, key: Hashable) -> ViewCache:
        cache = self._views.get(key)
        if cache is None:
            cache = self._views[key] = ViewCache(self.targets)
            while len(self._views) > self._size:
                self._views.popitem(last=False)
        else:
            self._views.move_to_end(key)
        return cache

    def clear(self) -> None:
        self._views.clear()
        self.targets = Targets(self.samples, self._half_size)
