"""Symbolic spatial relations between boxes: ``isOn``, ``isIn``, ``isNextTo`` (SPARK-like rules).

Every function is pure: the scene comes in as :class:`Placed` boxes (world AABBs), the facts go out
as :data:`~contracts.facts.Fact` tuples (``("W_BOX", Predicate.IS_ON, "TABLE")``).
Hysteresis is decided per fact: a fact in ``previous`` (the facts the same model held last
frame) is kept with the looser *leave* threshold of its :class:`~geometry.settings.Below` /
:class:`~geometry.settings.Above` setting, a new one needs the stricter *enter* threshold. Only
the measure a rule has such a setting for (a gap, a protrusion, a distance) has hysteresis; its
other conditions are plain tests.
Outputs do not depend on the order of the inputs. The facts relative to an agent and over time
(the directions, ``isReachableBy``, ``isMoving``) are :mod:`geometry.relations.agent_relative`', on
the same boxes (:func:`placed_boxes`) and with the same hysteresis (:func:`held_below`,
:func:`only_held`).

Pairs are found by a broad phase (the pairs close enough along x: the furniture against every
object, the objects through a sort), pruned with whole-array numpy tests, and only the few
candidates left are looked up in ``previous``.

Who the facts are about
-----------------------

``isNextTo`` needs at least one movable object in the pair (furniture-furniture pairs are
skipped).

The *subject* of ``isOn`` and ``isIn`` may be anything: a movable object, or a static entity (a
piece of furniture, a fixed box, a trashbin: ``PINK_TRASHBIN isOn TABLE``), by the same rules and
thresholds. A static subject is only on or in another static entity (what does not move does not
rest on what moves): so these facts are the same in every agent's model (the static entities are
where the robot perceives them in every view), and they only change when a static entity's pose
does. :func:`static_spatial_facts` computes them alone (the worker caches them on the static
placements, :meth:`~geometry.scene.scene_boxes.SceneBoxes.static_facts`); :func:`spatial_facts`
gives both. A static entity that is in or on another changes nothing for ``isNextTo``: its rules are
the movable objects' (which container a movable object is in; which pair is on or in the other).

The *object* of ``isOn``, ``isIn``, ``isNextTo`` may be anything (a box on a box, a box next to a
trashbin).

The rules
---------

``A isIn B`` (B a container, open or closed; ``A != B``; A static: B static too)
    A's footprint is smaller than B's and lies inside it, sticking out by at most
    ``in_margin_m`` on its worst side; A's bottom is between B's bottom (less
    ``on_penetration_m``, for noise) and B's top less ``on_penetration_m`` (the band around B's top
    is ``isOn``'s: a thing resting on a closed lid is on the container, not in it).

``A isOn B`` (``A != B``; A static: B static too)
    At least ``on_min_overlap`` of A's footprint overlaps B's; A's bottom is within
    ``[B.top - on_penetration_m, B.top + on_gap_m]``; A's centre is above B's (so of two stacked
    boxes only the upper one is on the other). An object that is in a container is on nothing:
    it is not on the container, nor on what the container stands on.

``A isNextTo B`` (at least one movable; emitted once, ``A < B`` in id order)
    The ontology makes ``isNextTo`` symmetric, so the knowledge base infers ``B isNextTo A``; only
    the pair in sorted-id order is emitted (either direction found in ``previous`` counts as
    held). The distance between their footprints is at most
    ``min(next_to_factor * L, next_to_cap_m)``, ``L`` the larger horizontal dimension of the two
    boxes; to leave the relation both terms are loosened by the cap's ratio
    ``next_to_cap_m.leave / next_to_cap_m.enter``, so that small objects (whose threshold is the
    factor term) get the same hysteresis as big ones. And they stand side by side: their vertical
    extents overlap by more than ``min(on_penetration_m, half the lower one's height)`` (so that
    what rests on a support is not next to another support at the same height), and their
    footprints overlap by less than ``on_min_overlap`` of the smaller one (one is not above the
    other). Never between two boxes one of which is on or in the other; an object in a container
    is next to nothing outside it (only to what is in the same containers).
"""

from __future__ import annotations

import itertools
from collections.abc import Mapping, Sequence
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from contracts.facts import Fact, ModelFact, Predicate
from geometry.scene import boxes
from geometry.scene.boxes import Box
from geometry.scene.scene_boxes import PlacedBoxes, SceneBoxes
from geometry.settings import Below, GeometrySettings
from geometry.types import ContainerState, Entity, Pose, Vec3

__all__ = [
    "Placed",
    "float_rows",
    "held_below",
    "only_held",
    "place",
    "place_all",
    "placed_boxes",
    "spatial_facts",
    "spatial_facts_of",
    "static_spatial_facts",
]

Array = NDArray[np.float64]


@dataclass(frozen=True, slots=True)
class Placed:
    """An entity where it is (or where an agent believes it is): its world AABB ``lo .. hi``."""

    id: str
    cls: str
    movable: bool
    container: ContainerState | None
    lo: Vec3
    hi: Vec3

    def __post_init__(self) -> None:
        if not all(a <= b for a, b in zip(self.lo, self.hi, strict=True)):
            raise ValueError(f"{self.id}: inverted box {self.lo} .. {self.hi}")

    @property
    def box(self) -> Box:
        return self.lo, self.hi


def place(entity: Entity, pose: Pose, bounds: Mapping[str, Box] | None = None) -> Placed:
    """``entity`` at ``pose``, as its world AABB; ``bounds`` gives mesh shapes' local bounds by
    entity id (see :func:`geometry.scene.boxes.local_bounds`)."""
    lo, hi = boxes.world_aabb(pose, boxes.local_bounds(entity.shape, entity.id, bounds or {}))
    return Placed(entity.id, entity.cls, entity.movable, entity.container, lo, hi)


def place_all(
    entities: Mapping[str, Entity],
    poses: Mapping[str, Pose],
    bounds: Mapping[str, Box] | None = None,
) -> tuple[Placed, ...]:
    """Every entity that has a pose in ``poses`` (the others' positions are unknown: left out),
    in id order. Poses of ids that are not entities are ignored. The same boxes as
    :func:`place`'s, computed for all at once (:class:`~geometry.scene.scene_boxes.SceneBoxes`)."""
    placed = SceneBoxes(entities, bounds).place(poses)
    world_lo, world_hi = placed.lo.tolist(), placed.hi.tolist()
    out: list[Placed] = []
    for k, i in enumerate(placed.ids):
        e = entities[i]
        a, b = world_lo[k], world_hi[k]
        out.append(Placed(i, e.cls, e.movable, e.container, (a[0], a[1], a[2]), (b[0], b[1], b[2])))
    return tuple(out)


# -- helpers, shared with geometry.relations.agent_relative


def float_rows(rows: Sequence[Sequence[float]], width: int) -> Array:
    """The rows (each of ``width`` numbers) as an ``(N, width)`` array: ``np.array(rows)``,
    through one flat iterator (numpy does not look at each tuple)."""
    flat = np.fromiter(itertools.chain.from_iterable(rows), np.float64, len(rows) * width)
    return flat.reshape(len(rows), width)


def placed_boxes(placed: Sequence[Placed]) -> PlacedBoxes:
    """The placed entities as arrays, in id order: the input of the ``*_of`` functions.

    :raises ValueError: an entity placed twice
    """
    return _boxes_of(_sorted_unique(placed))


def held_below(value: float, threshold: Below, fact: Fact, previous: frozenset[ModelFact]) -> bool:
    """For a value already known to be ``<= threshold.leave``: does the fact hold?"""
    return value <= threshold.enter or fact in previous


def only_held(facts: list[Fact], held: NDArray[np.bool_]) -> list[Fact]:
    """The facts that hold (``held[k]`` for ``facts[k]``): most often all of them."""
    if held.all():
        return facts
    return [f for f, h in zip(facts, held.tolist(), strict=True) if h]


def _sorted_unique(placed: Sequence[Placed]) -> list[Placed]:
    items = sorted(placed, key=lambda p: p.id)
    for a, b in itertools.pairwise(items):
        if a.id == b.id:
            raise ValueError(f"{a.id} placed twice")
    return items


def _corners(items: Sequence[Placed]) -> tuple[Array, Array]:
    lo = np.array([p.lo for p in items], dtype=np.float64).reshape(len(items), 3)
    hi = np.array([p.hi for p in items], dtype=np.float64).reshape(len(items), 3)
    return lo, hi


def _boxes_of(items: Sequence[Placed]) -> PlacedBoxes:
    lo, hi = _corners(items)
    return PlacedBoxes(
        ids=[p.id for p in items],
        lo=lo,
        hi=hi,
        objects=np.array([k for k, p in enumerate(items) if p.movable], dtype=np.intp),
        containers=np.array(
            [k for k, p in enumerate(items) if p.container is not None], dtype=np.intp
        ),
    )


#: index of an object -> indices of the containers it is in
_Inside = dict[int, set[int]]


Pairs = tuple[NDArray[np.intp], NDArray[np.intp]]


@dataclass(frozen=True, slots=True)
class _Near:
    """Candidate pairs ``(i[p], j[p])`` (see :func:`_near_in_x`), with ``overlap[p]`` the
    overlaps of their extents along x, y and z: the length of the intersection, negative minus
    the gap."""

    i: NDArray[np.intp]
    j: NDArray[np.intp]
    overlap: Array

    @staticmethod
    def of(b: PlacedBoxes, rows: NDArray[np.intp], margin: float) -> _Near:
        """:func:`_near_in_x` with the overlaps."""
        i, j = _near_in_x(b, rows, margin)
        # np.take and np.compress: rows of a 2-D array, without fancy indexing's general path
        hi_i, hi_j = np.take(b.hi, i, axis=0), np.take(b.hi, j, axis=0)
        lo_i, lo_j = np.take(b.lo, i, axis=0), np.take(b.lo, j, axis=0)
        return _Near(i, j, np.minimum(hi_i, hi_j) - np.maximum(lo_i, lo_j))

    def where(self, mask: NDArray[np.bool_]) -> _Near:
        """The pairs of ``mask``."""
        keep = np.flatnonzero(mask)  # once, for the three (take: no fancy indexing's general path)
        return _Near(self.i.take(keep), self.j.take(keep), self.overlap.take(keep, axis=0))


def _near_in_x(b: PlacedBoxes, rows: NDArray[np.intp], margin: float) -> Pairs:
    """The pairs ``(i, j)``, ``i`` among ``rows`` and ``j`` any entity, whose extents along x
    overlap or are at most ``margin`` apart (``min(hi) - max(lo) >= -margin`` along x): the
    broad phase of the rules, which hold only between things that close. The static entities
    (few, and large) are tested against every row; the movable objects through a sort on their
    lower x, each row's window bounded by the largest movable extent."""
    lo, hi = b.lo[:, 0], b.hi[:, 0]
    movable = np.zeros(len(b.ids), dtype=bool)
    movable[b.objects] = True
    parts_i: list[NDArray[np.intp]] = []
    parts_j: list[NDArray[np.intp]] = []
    statics = np.flatnonzero(~movable)
    if len(statics) and len(rows):
        r, c = np.nonzero(
            boxes.interval_overlaps(lo[rows], hi[rows], lo[statics], hi[statics]) >= -margin
        )
        parts_i.append(rows[r])
        parts_j.append(statics[c])
    smalls = b.objects
    if len(smalls) and len(rows):
        order = smalls[np.argsort(lo[smalls], kind="stable")]
        starts = lo[order]
        widest = float(np.max(hi[smalls] - lo[smalls]))
        # the window a little wider than the test, which rounds: then the test decides
        slack = 1e-9 * (1.0 + float(np.max(np.abs(b.hi[:, 0]))) + float(np.max(np.abs(lo))))
        first = np.searchsorted(starts, lo[rows] - margin - widest - slack, side="left")
        last = np.searchsorted(starts, hi[rows] + margin + slack, side="right")
        counts = np.maximum(last - first, 0)
        total = int(counts.sum())
        i = np.repeat(rows, counts)
        # each row's window: first, first + 1, ... (the running count less the row's start)
        shift = np.repeat(first - (np.cumsum(counts) - counts), counts)
        j = order[np.arange(total, dtype=np.intp) + shift]
        close = np.minimum(hi[i], hi[j]) - np.maximum(lo[i], lo[j]) >= -margin
        parts_i.append(i[close])
        parts_j.append(j[close])
    if not parts_i:
        return np.zeros(0, dtype=np.intp), np.zeros(0, dtype=np.intp)
    return np.concatenate(parts_i), np.concatenate(parts_j)


def _pair_keys(b: PlacedBoxes, i: NDArray[np.intp], j: NDArray[np.intp]) -> NDArray[np.intp]:
    """One number per unordered pair of indices, the same for ``(i, j)`` and ``(j, i)``."""
    keys: NDArray[np.intp] = np.minimum(i, j) * len(b.ids) + np.maximum(i, j)
    return keys


def _in_facts(
    b: PlacedBoxes, previous: frozenset[ModelFact], settings: GeometrySettings
) -> tuple[list[Fact], _Inside, NDArray[np.intp]]:
    """The ``isIn`` facts, what each object that is in something is in, and the
    :func:`_pair_keys` of those pairs."""
    facts: list[Fact] = []
    inside: _Inside = {}
    rows, cols = b.objects, b.containers
    if not (len(rows) and len(cols)):
        return facts, inside, np.zeros(0, dtype=np.intp)
    margin, pen = settings.in_margin_m, settings.on_penetration_m
    lo, hi = b.lo, b.hi
    protrusion = boxes.cross_footprint_protrusion(lo[rows], hi[rows], lo[cols], hi[cols])
    area = (hi[:, 0] - lo[:, 0]) * (hi[:, 1] - lo[:, 1])
    bottom, top = lo[:, 2], hi[:, 2]
    mask = protrusion <= margin.leave
    mask &= np.less.outer(area[rows], area[cols])  # smaller, so never itself
    mask &= np.greater_equal.outer(bottom[rows], bottom[cols] - pen)
    mask &= np.less.outer(bottom[rows], top[cols] - pen)
    r, c = np.nonzero(mask)
    pairs: list[tuple[int, int]] = []
    for i, j, value in zip(
        rows[r].tolist(), cols[c].tolist(), protrusion[r, c].tolist(), strict=True
    ):
        fact = (b.ids[i], Predicate.IS_IN, b.ids[j])
        if held_below(value, margin, fact, previous):
            facts.append(fact)
            inside.setdefault(i, set()).add(j)
            pairs.append((i, j))
    held = np.array(pairs, dtype=np.intp).reshape(-1, 2)
    return facts, inside, _pair_keys(b, held[:, 0], held[:, 1])


def _on_facts(
    b: PlacedBoxes,
    near: _Near,
    previous: frozenset[ModelFact],
    settings: GeometrySettings,
    inside: _Inside,
) -> tuple[list[Fact], NDArray[np.intp]]:
    """The ``isOn`` facts of the objects in nothing, among the pairs ``near`` (each object
    against what is within a margin along x), and the :func:`_pair_keys` of those pairs."""
    lo, hi = b.lo, b.hi
    mask = near.overlap[:, 0] >= 0.0  # footprints that overlap overlap along x
    if inside:
        mask &= ~np.isin(near.i, np.fromiter(inside, dtype=np.intp, count=len(inside)))
    near = near.where(mask)
    i, j = near.i, near.j
    bottom, top = lo[:, 2], hi[:, 2]
    gap = bottom[i] - top[j]
    mid_z = (bottom + top) / 2
    mask = (gap >= -settings.on_penetration_m) & (gap <= settings.on_gap_m.leave)
    mask &= mid_z[i] > mid_z[j]  # higher, so never itself
    near, gap = near.where(mask), gap[mask]
    i, j = near.i, near.j
    overlap = np.maximum(near.overlap[:, 0], 0.0) * np.maximum(near.overlap[:, 1], 0)
    area = (hi[:, 0] - lo[:, 0]) * (hi[:, 1] - lo[:, 1])
    keep = overlap >= settings.on_min_overlap * area[i]
    i, j, gap = i[keep], j[keep], gap[keep]
    ids = b.ids
    on = Predicate.IS_ON
    facts = [(ids[x], on, ids[y]) for x, y in zip(i.tolist(), j.tolist(), strict=True)]
    held = gap <= settings.on_gap_m.enter  # Below.holds: the others held before
    for k in np.flatnonzero(~held).tolist():
        held[k] = facts[k] in previous
    return only_held(facts, held), _pair_keys(b, i[held], j[held])


def _next_to_facts(
    b: PlacedBoxes,
    near: _Near,
    previous: frozenset[ModelFact],
    settings: GeometrySettings,
    inside: _Inside,
    related: NDArray[np.intp],
) -> list[Fact]:
    """``isNextTo``, once per pair, ``i < j`` (ids are sorted), among the pairs ``near`` (each
    object against what is within ``next_to_cap_m.leave`` along x): each object against every
    entity of a higher index and every piece of furniture; none of the pairs one on or in the
    other (their :func:`_pair_keys` ``related``)."""
    lo, hi = b.lo, b.hi
    n = len(b.ids)
    movable = np.zeros(n, dtype=bool)
    movable[b.objects] = True
    cap, pen = settings.next_to_cap_m, settings.on_penetration_m
    height = hi[:, 2] - lo[:, 2]
    # each pair once (an object against a later object or furniture); side by side
    i, j = near.i, near.j
    mask = (i < j) | ~movable[j]
    # footprints at most cap.leave apart along x and y, or farther than any threshold
    mask &= near.overlap[:, 0] >= -cap.leave
    mask &= near.overlap[:, 1] >= -cap.leave
    mask &= near.overlap[:, 2] > np.minimum(pen, np.minimum(height[i], height[j]) / 2)
    near = near.where(mask)
    i, j, ox, oy = near.i, near.j, near.overlap[:, 0], near.overlap[:, 1]
    distance = np.hypot(np.maximum(-ox, 0.0), np.maximum(-oy, 0.0))
    # side by side, not one above the other: their footprints overlap less than isOn needs
    overlap = np.maximum(ox, 0.0) * np.maximum(oy, 0.0)
    area = (hi[:, 0] - lo[:, 0]) * (hi[:, 1] - lo[:, 1])
    apart = (overlap == 0) | (overlap < settings.on_min_overlap * np.minimum(area[i], area[j]))
    size = np.maximum(hi[:, 0] - lo[:, 0], hi[:, 1] - lo[:, 1])
    scaled = settings.next_to_factor * np.maximum(size[i], size[j])
    enter = np.minimum(scaled, cap.enter)
    loosen = cap.leave / cap.enter if cap.enter > 0 else 1.0
    leave = np.minimum(scaled * loosen, cap.leave)
    keep = np.flatnonzero((distance <= leave) & apart)
    keep = keep[_unrelated(b, i[keep], j[keep], inside, related)]
    lower, upper = np.minimum(i[keep], j[keep]).tolist(), np.maximum(i[keep], j[keep]).tolist()
    ids = b.ids
    next_to = Predicate.IS_NEXT_TO
    facts = [(ids[x], next_to, ids[y]) for x, y in zip(lower, upper, strict=True)]
    held = distance[keep] <= enter[keep]  # Below.holds: the others held before, either way
    for k in np.flatnonzero(~held).tolist():
        held[k] = facts[k] in previous or (ids[upper[k]], next_to, ids[lower[k]]) in previous
    return only_held(facts, held)


def _unrelated(
    b: PlacedBoxes,
    i: NDArray[np.intp],
    j: NDArray[np.intp],
    inside: _Inside,
    related: NDArray[np.intp],
) -> NDArray[np.bool_]:
    """Which pairs ``(i, j)`` may be next to each other: neither on nor in the other (their
    :func:`_pair_keys` not in ``related``), in the same containers (or both in none)."""
    n = len(b.ids)
    is_related = np.zeros(n * n, dtype=bool)
    is_related[related] = True
    free: NDArray[np.bool_] = ~is_related[_pair_keys(b, i, j)]
    if inside:  # an object in a container is next to what is in the same containers only
        nowhere: set[int] = set()
        alike = [
            inside.get(x, nowhere) == inside.get(y, nowhere)
            for x, y in zip(i.tolist(), j.tolist(), strict=True)
        ]
        free &= np.array(alike, dtype=bool).reshape(-1)
    return free


# -- isOn, isIn, isNextTo ------------------------------------------------------------------------


def spatial_facts(
    placed: Sequence[Placed], previous: frozenset[ModelFact], settings: GeometrySettings
) -> frozenset[Fact]:
    """``isIn``, ``isOn`` and ``isNextTo`` between the placed entities (rules: module docstring).

    Candidate pairs are found with whole-array tests at the looser (leave) thresholds; only they
    are checked against ``previous`` one by one.
    """
    return spatial_facts_of(placed_boxes(placed), previous, settings)


def spatial_facts_of(
    b: PlacedBoxes,
    previous: frozenset[ModelFact],
    settings: GeometrySettings,
    *,
    static: frozenset[Fact] | None = None,
) -> frozenset[Fact]:
    """:func:`spatial_facts` of entities placed as arrays (ids unique, in id order);
    ``static``: the :func:`static_spatial_facts` of the same static placements, if known
    (computed here otherwise)."""
    if len(b.ids) < 2:
        return frozenset()
    in_facts, inside, in_pairs = _in_facts(b, previous, settings)
    # one broad phase for both rules: isOn's pairs overlap along x, isNextTo's are near
    near = _Near.of(b, b.objects, max(settings.next_to_cap_m.leave, 0.0))
    on_facts, on_pairs = _on_facts(b, near, previous, settings, inside)
    related = np.concatenate([in_pairs, on_pairs])
    next_to = _next_to_facts(b, near, previous, settings, inside, related)
    if static is None:
        static = static_spatial_facts(b, previous, settings)
    return static.union(in_facts, on_facts, next_to)


def static_spatial_facts(
    b: PlacedBoxes, previous: frozenset[ModelFact], settings: GeometrySettings
) -> frozenset[Fact]:
    """The ``isIn`` and ``isOn`` facts whose subject is a static entity of ``b`` (ids unique, in
    id order), on or in another static entity (rules: module docstring); ``b``'s movable objects
    are ignored."""
    movable = np.zeros(len(b.ids), dtype=bool)
    movable[b.objects] = True
    rows = np.flatnonzero(~movable).astype(np.intp)
    if len(rows) < 2:
        return frozenset()
    is_container = np.zeros(len(b.ids), dtype=bool)
    is_container[b.containers] = True
    only = PlacedBoxes(
        ids=[b.ids[k] for k in rows.tolist()],
        lo=b.lo[rows],
        hi=b.hi[rows],
        objects=np.arange(len(rows), dtype=np.intp),  # every static entity is a subject here
        containers=np.flatnonzero(is_container[rows]).astype(np.intp),
    )
    in_facts, inside, _ = _in_facts(only, previous, settings)
    on_facts, _ = _on_facts(only, _Near.of(only, only.objects, 0.0), previous, settings, inside)
    return frozenset(in_facts + on_facts)
