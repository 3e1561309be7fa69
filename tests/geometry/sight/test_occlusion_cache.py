"""The occlusion cache: ray results kept across frames give the same shares as casting every
ray again, and each kind of change drops what it may have changed."""

from __future__ import annotations

import math
from collections.abc import Mapping
from typing import Any

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from numpy.typing import ArrayLike, NDArray

from geometry.sight.occlusion_cache import mostly_moved, moved_between, segments_meet_boxes
from geometry.sight.raycast import EmbreeRayCaster
from geometry.sight.visibility import Visibility
from geometry.types import AgentSpec, AgentState, BoxShape, Entity, Pose, Scene
from tests.geometry.conftest import BuildRecordingCaster

EYE = 1.0

# (every Visibility here casts capped shares in two stages even for a few rays: staged_from=0)


def _yaw(degrees: float) -> tuple[float, float, float, float]:
    half = math.radians(degrees) / 2
    return (0.0, 0.0, math.sin(half), math.cos(half))


def _agent(x: float, y: float, heading: float) -> AgentState:
    gaze = _yaw(heading)
    eye = (x + 0.1 * math.cos(math.radians(heading)), y + 0.1 * math.sin(math.radians(heading)))
    return AgentState(Pose((x, y, 0.5), gaze), Pose((*eye, EYE), gaze))


ENTITIES = {
    e.id: e
    for e in [
        Entity("A", "Box", BoxShape((0.2, 0.2, 0.2)), True),
        Entity("B", "Box", BoxShape((0.2, 0.2, 0.2)), True),
        Entity("C", "Box", BoxShape((0.3, 0.6, 0.6)), True),
        Entity("WALL", "Wall", BoxShape((0.1, 1.0, 1.5)), False),
    ]
}
AGENTS = {"P": AgentSpec("P", "Human"), "R": AgentSpec("R", "Robot"), "Q": AgentSpec("Q", "Human")}
SCENE = Scene(entities=ENTITIES, agents=AGENTS, robot="R")
TARGETS = [*sorted(ENTITIES), *sorted(AGENTS)]


class CountingCaster(EmbreeRayCaster):
    """Embree, counting the rays it is asked about."""

    cast = 0

    def first_hit_indices(
        self, origins: ArrayLike, directions: ArrayLike
    ) -> tuple[NDArray[np.intp], NDArray[np.float64]]:
        CountingCaster.cast += len(np.asarray(origins))
        return super().first_hit_indices(origins, directions)

    def nearest_hits(
        self,
        origins: NDArray[np.float64],
        directions: NDArray[np.float64],
        rows: NDArray[np.intp],
        *kept: Any,
    ) -> None:
        CountingCaster.cast += len(rows)
        super().nearest_hits(origins, directions, rows, *kept)


def _fresh(
    placements: Mapping[str, Pose], agents: Mapping[str, AgentState], up_to: float = 1.0
) -> dict[str, dict[str, float]]:
    visibility = Visibility(staged_from=0)
    visibility.prepare(placements, SCENE, agents)
    return _shares(visibility, agents, up_to=up_to)


def _shares(
    visibility: Visibility,
    agents: Mapping[str, AgentState],
    placements: Mapping[str, Pose] | None = None,
    up_to: float = 1.0,
) -> dict[str, dict[str, float]]:
    present = sorted((a, s) for a, s in agents.items() if s.present)
    answers = visibility.visible_shares_many(
        [(a, s, TARGETS) for a, s in present], placements, up_to=up_to
    )
    return {a: answer for (a, _), answer in zip(present, answers, strict=True)}


def _fresh_cast(placements: Mapping[str, Pose]) -> int:
    """The rays a fresh computation of the frame casts."""
    CountingCaster.cast = 0
    fresh = Visibility(caster=CountingCaster, staged_from=0)
    fresh.prepare(placements, SCENE, PEOPLE)
    _shares(fresh, PEOPLE)
    return CountingCaster.cast


def _frame(
    cached: Visibility,
    placements: Mapping[str, Pose],
    agents: Mapping[str, AgentState],
    up_to: float = 1.0,
) -> None:
    cached.prepare(placements, SCENE, agents)
    assert _shares(cached, agents, up_to=up_to) == _fresh(placements, agents, up_to)


START = {
    "A": Pose((2.0, 0.0, EYE)),
    "B": Pose((3.0, 0.3, EYE)),
    "C": Pose((1.2, 1.5, EYE)),
    "WALL": Pose((2.5, -1.0, EYE)),
}
PEOPLE = {"P": _agent(0.0, 0.0, 0.0), "R": _agent(0.0, 1.0, -10.0), "Q": _agent(4.0, 0.0, 180.0)}

coordinate = st.floats(-1.0, 4.5, allow_nan=False)
pose = st.builds(lambda x, y: Pose((x, y, EYE)), coordinate, coordinate)
step = st.fixed_dictionaries(
    {},
    optional={
        "A": pose,
        "B": pose,
        "C": pose,
        "WALL": pose,
        "turn": st.floats(-60.0, 60.0),
        "walk": st.tuples(st.sampled_from(sorted(AGENTS)), coordinate, coordinate),
        "away": st.sampled_from(sorted(AGENTS)),
        "belief": st.tuples(st.sampled_from(["A", "B", "C"]), pose),
    },
)


# shares capped at the visible threshold (their rays cast in stages: some never are) too
@pytest.mark.parametrize("up_to", [1.0, 0.2], ids=["exact", "capped"])
@settings(max_examples=60, deadline=None)
@given(st.lists(step, min_size=1, max_size=6))
def test_the_cached_shares_are_those_of_casting_every_ray_again(
    up_to: float, steps: list[dict[str, object]]
) -> None:
    cached = Visibility(staged_from=0)
    placements = dict(START)
    agents = dict(PEOPLE)
    _frame(cached, placements, agents, up_to)
    heading = 0.0
    for change in steps:
        for ident in ("A", "B", "C", "WALL"):
            moved = change.get(ident)
            if isinstance(moved, Pose):
                placements[ident] = moved
        turn = change.get("turn")
        if isinstance(turn, float):  # heads turn: the eye stays
            heading += turn
            agents = {
                a: AgentState(s.body, Pose(s.head.position, _yaw(heading)), s.present)
                for a, s in agents.items()
            }
        walk = change.get("walk")
        if isinstance(walk, tuple):  # a body moves, and the eye with it
            who, x, y = walk
            agents[who] = _agent(x, y, heading)
        away = change.get("away")
        if isinstance(away, str):  # leaves, or comes back
            state = agents[away]
            agents[away] = AgentState(state.body, state.head, not state.present)
        _frame(cached, placements, agents, up_to)
        belief = change.get("belief")
        if isinstance(belief, tuple):  # an agent's distinct placements
            ident, where = belief
            believed = {**placements, ident: where}
            fresh = Visibility(staged_from=0)
            fresh.prepare(placements, SCENE, agents)
            assert _shares(cached, agents, believed, up_to) == _shares(
                fresh, agents, believed, up_to
            )


def _two_frames(
    first: Mapping[str, Pose],
    second: Mapping[str, Pose],
    agents: Mapping[str, AgentState] = PEOPLE,
    later: Mapping[str, AgentState] | None = None,
) -> tuple[dict[str, dict[str, float]], int]:
    """The shares of the second frame with the first's cached, and the rays cast for it."""
    cached = Visibility(caster=CountingCaster, staged_from=0)
    cached.prepare(first, SCENE, agents)
    _shares(cached, agents)
    CountingCaster.cast = 0
    cached.prepare(second, SCENE, later or agents)
    shares = _shares(cached, later or agents)
    assert shares == _fresh(second, later or agents)
    return shares, CountingCaster.cast


def test_heads_turning_in_place_cast_no_ray_for_what_was_already_in_view() -> None:
    turned = {
        a: AgentState(s.body, Pose(s.head.position, s.head.orientation)) for a, s in PEOPLE.items()
    }
    _, cast = _two_frames(START, dict(START), later=turned)
    assert cast == 0


def test_an_occluder_moving_away_uncovers_what_it_hid() -> None:
    hidden = {**START, "C": Pose((1.0, 0.0, EYE))}  # C between P and A
    shares, _ = _two_frames(hidden, START)
    assert shares["P"]["A"] > 0.5


def test_an_occluder_moving_in_front_hides_what_was_seen() -> None:
    hidden = {**START, "C": Pose((1.0, 0.0, EYE))}
    shares, _ = _two_frames(START, hidden)
    assert shares["P"]["A"] == 0.0


def test_an_agent_walking_in_front_hides_what_was_seen() -> None:
    walked = {**PEOPLE, "Q": _agent(1.0, 0.0, 180.0)}
    shares, _ = _two_frames(START, START, later=walked)
    assert shares["P"]["A"] == 0.0


def test_an_agent_leaving_uncovers_what_its_body_hid() -> None:
    there = {**PEOPLE, "Q": _agent(1.0, 0.0, 180.0)}
    gone = {**there, "Q": AgentState(there["Q"].body, there["Q"].head, False)}
    shares, _ = _two_frames(START, START, agents=there, later=gone)
    assert shares["P"]["A"] > 0.5


def test_a_moving_eye_casts_its_rays_again() -> None:
    stepped = {**PEOPLE, "P": _agent(0.0, 0.05, 0.0)}
    _, cast = _two_frames(START, START, later=stepped)
    assert cast > 0


def test_moved_between_names_what_moved_appeared_and_went() -> None:
    old = {"A": Pose((0.0, 0.0, 0.0)), "B": Pose((1.0, 0.0, 0.0))}
    new = {"A": Pose((0.0, 0.0, 0.0)), "C": Pose((2.0, 0.0, 0.0))}
    assert sorted(moved_between(old, new)) == ["B", "C"]
    assert moved_between(old, dict(old)) == []


def test_a_segment_meets_a_box_it_crosses_or_comes_near_and_not_one_beside() -> None:
    box = np.array([[[1.0, -0.1, -0.1], [1.2, 0.1, 0.1]]])
    start = np.zeros(3)
    ends = np.array([[2.0, 0.0, 0.0], [2.0, 0.5, 0.0], [0.5, 0.0, 0.0], [2.0, 0.25, 0.0]])
    radii = np.array([0.0, 0.0, 0.0, 0.2])
    assert segments_meet_boxes(start, ends, radii, box).tolist() == [True, False, False, True]


def test_mostly_moved_counts_what_moved_appeared_and_went_against_half() -> None:
    old = {k: Pose((float(n), 0.0, 0.0)) for n, k in enumerate("ABCD")}
    assert not mostly_moved(old, dict(old))
    assert not mostly_moved(old, {**old, "A": Pose((9.0, 0.0, 0.0))})
    assert mostly_moved(old, {**old, "A": Pose((9.0, 0.0, 0.0)), "B": Pose((9.0, 1.0, 0.0))})
    assert mostly_moved(old, {"A": old["A"], "E": Pose((5.0, 0.0, 0.0))})  # C, D gone; E new
    assert mostly_moved({}, old)


def test_a_frame_where_most_moved_skips_the_cache_and_the_next_drops_what_it_missed() -> None:
    everything = {i: Pose((p.position[0], p.position[1] + 0.02, EYE)) for i, p in START.items()}
    cached = Visibility(caster=CountingCaster, staged_from=0)
    _frame(cached, START, PEOPLE)
    assert cached._caches is not None
    view = cached._caches.recall.occlusion.view(("P", ()))
    state, snapshot = view.state, view.snapshot
    _frame(cached, everything, PEOPLE)  # cast afresh, the caches left as they were
    assert view.state is state and view.snapshot is snapshot
    every_ray = _fresh_cast(everything)
    CountingCaster.cast = 0
    _frame(cached, dict(everything), PEOPLE)  # what moved since the cache's snapshot: dropped
    assert CountingCaster.cast == every_ray
    CountingCaster.cast = 0
    _frame(cached, dict(everything), PEOPLE)  # kept, this time
    assert CountingCaster.cast == 0


def _builds(
    cached: Visibility, placements: Mapping[str, Pose], agents: Mapping[str, AgentState]
) -> list[bool]:
    """The layers built for a frame (``True``: the furniture's), its shares checked."""
    BuildRecordingCaster.built.clear()
    _frame(cached, placements, agents)
    return ["WALL" in names for names in BuildRecordingCaster.built]


def test_a_layer_none_of_whose_items_moved_is_kept_and_one_whose_item_moved_is_rebuilt() -> None:
    cached = Visibility(caster=BuildRecordingCaster)
    assert sorted(_builds(cached, START, PEOPLE)) == [False, True]
    same = {i: Pose(p.position, p.orientation) for i, p in START.items()}  # equal, not the same
    assert _builds(cached, same, PEOPLE) == []
    nudged = {**same, "A": Pose((2.0, 0.01, EYE))}
    assert _builds(cached, nudged, PEOPLE) == [False]  # the movable objects' only
    walled = {**nudged, "WALL": Pose((2.5, -0.9, EYE))}
    assert _builds(cached, walled, PEOPLE) == [True]  # the furniture's only


def test_a_body_leaving_or_coming_back_rebuilds_the_movable_layer() -> None:
    cached = Visibility(caster=BuildRecordingCaster)
    _builds(cached, START, PEOPLE)
    gone = {**PEOPLE, "Q": AgentState(PEOPLE["Q"].body, PEOPLE["Q"].head, False)}
    assert _builds(cached, START, gone) == [False]
    assert _builds(cached, START, PEOPLE) == []  # the layer with Q: still cached by content
    walked = {**PEOPLE, "Q": _agent(3.5, 0.5, 180.0)}
    assert _builds(cached, START, walked) == [False]


def _segments_meet_boxes_reference(
    start: NDArray[np.float64],
    ends: NDArray[np.float64],
    radii: NDArray[np.float64],
    boxes: NDArray[np.float64],
) -> NDArray[np.bool_]:
    """The slab test in numpy, every segment against every box at once: what the compiled
    kernel must answer."""
    direction = ends - start
    inverse = 1.0 / np.where(direction == 0.0, 1e-300, direction)
    widen = radii[:, None]
    near = np.zeros((len(ends), len(boxes)))
    far = np.ones((len(ends), len(boxes)))
    for axis in range(3):
        lo = (boxes[None, :, 0, axis] - widen - start[axis]) * inverse[:, axis, None]
        hi = (boxes[None, :, 1, axis] + widen - start[axis]) * inverse[:, axis, None]
        np.maximum(near, np.minimum(lo, hi), out=near)
        np.minimum(far, np.maximum(lo, hi), out=far)
    return np.asarray((near <= far).any(axis=1), dtype=bool)


@settings(max_examples=60, deadline=None)
@given(st.integers(0, 2**32 - 1), st.integers(1, 30), st.integers(1, 12))
def test_the_compiled_segment_test_answers_as_the_slab_test_in_numpy(
    seed: int, segments: int, box_count: int
) -> None:
    rng = np.random.default_rng(seed)
    start = rng.uniform(-2.0, 2.0, 3)
    ends = rng.uniform(-3.0, 3.0, (segments, 3))
    ends[rng.uniform(size=segments) < 0.2, 1] = start[1]  # a zero component: the huge inverse
    radii = rng.uniform(0.0, 0.3, segments)
    lo = rng.uniform(-3.0, 3.0, (box_count, 3))
    boxes = np.stack([lo, lo + rng.uniform(0.01, 1.0, (box_count, 3))], axis=1)
    expected = _segments_meet_boxes_reference(start, ends, radii, boxes)
    assert segments_meet_boxes(start, ends, radii, boxes).tolist() == expected.tolist()
