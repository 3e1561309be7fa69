"""What an agent sees (field of view, range, occlusion) and what it looks at."""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping
from typing import Any

import numpy as np
import pytest
from numpy.typing import ArrayLike, NDArray

from geometry.settings import Above, GeometrySettings
from geometry.sight.raycast import EmbreeRayCaster, NumpyRayCaster, RayCaster
from geometry.sight.visibility import Visibility
from geometry.types import AgentSpec, AgentState, BoxShape, Entity, Pose, Scene
from tests.geometry.conftest import BuildRecordingCaster

EYE_HEIGHT = 1.6


def yaw(degrees: float) -> tuple[float, float, float, float]:
    half = math.radians(degrees) / 2
    return (0.0, 0.0, math.sin(half), math.cos(half))


def standing(x: float = 0.0, y: float = 0.0, heading_deg: float = 0.0) -> AgentState:
    """A person whose body box is centred at (x, y) and whose eye is inside it, near its front."""
    gaze = yaw(heading_deg)
    ahead = 0.1
    eye = (
        x + ahead * math.cos(math.radians(heading_deg)),
        y + ahead * math.sin(math.radians(heading_deg)),
        EYE_HEIGHT,
    )
    return AgentState(body=Pose((x, y, 0.875), gaze), head=Pose(eye, gaze))


def box(entity_id: str, size: tuple[float, float, float], movable: bool = True) -> Entity:
    return Entity(entity_id, "Box" if movable else "Furniture", BoxShape(size), movable)


CUBE = (0.2, 0.2, 0.2)

ENTITIES = {
    entity.id: entity
    for entity in [
        box("BOX", CUBE),
        box("NEAR_BOX", CUBE),
        box("SIDE_BOX", CUBE),
        box("PANEL", (0.2, 1.0, 1.0)),
        box("WALL", (0.2, 3.0, 3.0), movable=False),
        box("LEFT_SCREEN", (0.2, 1.0, 3.0), movable=False),
        box("LOW_SCREEN", (0.2, 3.0, 1.0), movable=False),
    ]
}
SCENE = Scene(
    entities=ENTITIES,
    agents={"PATRICK": AgentSpec("PATRICK", "Human"), "ROBOT": AgentSpec("ROBOT", "Robot")},
    robot="ROBOT",
)


@pytest.fixture(params=[EmbreeRayCaster, NumpyRayCaster], ids=["embree", "numpy"])
def caster(request: pytest.FixtureRequest) -> Callable[[], RayCaster]:
    factory: Callable[[], RayCaster] = request.param
    return factory


def seen_by_patrick(
    caster: Callable[[], RayCaster],
    placements: Mapping[str, Pose],
    agents: Mapping[str, AgentState] | None = None,
    settings: GeometrySettings | None = None,
    scene: Scene = SCENE,
) -> Visibility:
    # staged casting even for a few rays (the worker stages big batches only)
    visibility = Visibility(settings or GeometrySettings(), caster=caster, staged_from=0)
    visibility.prepare(placements, scene, agents or {"PATRICK": standing()})
    return visibility


def at(x: float, y: float = 0.0, z: float = EYE_HEIGHT) -> Pose:
    return Pose((x, y, z))


def test_a_box_in_front_of_the_agent_is_fully_visible(caster: Callable[[], RayCaster]) -> None:
    visibility = seen_by_patrick(caster, {"BOX": at(3.0)})
    assert visibility.visible_share("PATRICK", standing(), "BOX") == 1.0
    assert visibility.visible("PATRICK", standing(), "BOX", held_before=False)


def test_a_box_behind_a_wall_is_hidden(caster: Callable[[], RayCaster]) -> None:
    visibility = seen_by_patrick(caster, {"BOX": at(3.0), "WALL": at(1.5)})
    assert visibility.visible_share("PATRICK", standing(), "BOX") == 0.0
    assert not visibility.visible("PATRICK", standing(), "BOX", held_before=True)
    assert visibility.visible_share("PATRICK", standing(), "WALL") == 1.0


def test_a_box_outside_the_field_of_view_is_not_seen(caster: Callable[[], RayCaster]) -> None:
    # 50 degrees to the left: within a person's 120 degrees, outside the robot's 90
    left = at(2 * math.cos(math.radians(50)), 2 * math.sin(math.radians(50)))
    behind = at(-3.0)
    robot = standing(y=-3.0)
    visibility = seen_by_patrick(
        caster,
        {"BOX": left, "SIDE_BOX": behind},
        {"PATRICK": standing(), "ROBOT": robot},
    )
    assert visibility.visible_share("PATRICK", standing(), "BOX") == 1.0
    assert visibility.visible_share("PATRICK", standing(), "SIDE_BOX") == 0.0
    robot_left = at(robot.head.position[0] + left.position[0], -3.0 + left.position[1])
    assert visibility.visible_share("ROBOT", robot, "BOX", {"BOX": robot_left}) == 0.0


def test_a_box_far_above_the_gaze_is_outside_the_vertical_field_of_view(
    caster: Callable[[], RayCaster],
) -> None:
    visibility = seen_by_patrick(caster, {"BOX": at(0.5, 0.0, 4.0)})
    assert visibility.visible_share("PATRICK", standing(), "BOX") == 0.0


def test_a_box_out_of_range_is_not_seen(caster: Callable[[], RayCaster]) -> None:
    visibility = seen_by_patrick(caster, {"BOX": at(9.0), "NEAR_BOX": at(3.0, 1.0)})
    assert visibility.range_m("PATRICK") == 8.0
    assert visibility.visible_share("PATRICK", standing(), "BOX") == 0.0
    short_sighted = Scene(
        entities=ENTITIES,
        agents={"PATRICK": AgentSpec("PATRICK", "Human", range_m=2.0)},
        robot="ROBOT",
    )
    near = seen_by_patrick(caster, {"NEAR_BOX": at(3.0, 1.0)}, scene=short_sighted)
    assert near.visible_share("PATRICK", standing(), "NEAR_BOX") == 0.0


def test_a_partly_hidden_box_has_the_share_of_its_points_that_are_seen(
    caster: Callable[[], RayCaster],
) -> None:
    # the screen hides the right half of the panel (y < 0), not its centre
    visibility = seen_by_patrick(caster, {"PANEL": at(4.0), "LEFT_SCREEN": at(2.0, -0.6)})
    share = visibility.visible_share("PATRICK", standing(), "PANEL")
    assert share == pytest.approx(5 / 9)


def test_a_barely_visible_box_stays_visible_but_does_not_become_so(
    caster: Callable[[], RayCaster],
) -> None:
    # only the panel's top left edge shows above the low screen, beside the left screen
    settings = GeometrySettings(visible_share=Above(0.3, 0.15))
    visibility = seen_by_patrick(
        caster,
        {"PANEL": at(4.0), "LEFT_SCREEN": at(2.0, -0.4), "LOW_SCREEN": at(1.5, 0.0, 1.2)},
        settings=settings,
    )
    share = visibility.visible_share("PATRICK", standing(), "PANEL")
    assert share == pytest.approx(2 / 9)
    assert visibility.visible("PATRICK", standing(), "PANEL", held_before=True)
    assert not visibility.visible("PATRICK", standing(), "PANEL", held_before=False)


def test_the_agent_s_own_body_does_not_hide_what_it_sees(
    caster: Callable[[], RayCaster],
) -> None:
    me = standing()
    body_half = 0.2, 0.25, 0.875
    eye, centre = me.head.position, me.body.position
    assert all(abs(eye[k] - centre[k]) < body_half[k] for k in range(3))  # the eye is inside
    visibility = seen_by_patrick(caster, {"BOX": at(3.0)}, {"PATRICK": me})
    assert visibility.visible_share("PATRICK", me, "BOX") == 1.0


def test_another_agent_s_body_hides_what_is_behind_it(caster: Callable[[], RayCaster]) -> None:
    agents = {"PATRICK": standing(), "ROBOT": standing(x=1.5, heading_deg=180)}
    visibility = seen_by_patrick(caster, {"BOX": at(3.0)}, agents)
    assert visibility.visible_share("PATRICK", standing(), "BOX") == 0.0
    assert visibility.visible_share("PATRICK", standing(), "ROBOT") == 1.0
    assert visibility.visible_share("ROBOT", agents["ROBOT"], "PATRICK") == 1.0


def test_an_absent_agent_sees_nothing_and_an_unplaced_object_is_not_seen(
    caster: Callable[[], RayCaster],
) -> None:
    visibility = seen_by_patrick(caster, {"BOX": at(3.0)})
    gone = AgentState(body=standing().body, head=standing().head, present=False)
    assert visibility.visible_share("PATRICK", gone, "BOX") == 0.0
    assert visibility.visible_share("PATRICK", standing(), "NEAR_BOX") == 0.0


def test_all_targets_at_once_have_the_shares_of_each_alone(
    caster: Callable[[], RayCaster],
) -> None:
    placements = {
        "BOX": at(3.0),
        "NEAR_BOX": at(2.0, 1.0),
        "PANEL": at(4.0),
        "LEFT_SCREEN": at(2.0, -0.6),
        "SIDE_BOX": at(-2.0),
    }
    visibility = seen_by_patrick(caster, placements)
    shares = visibility.visible_shares("PATRICK", standing(), [*placements, "WALL"])
    for target, share in shares.items():
        assert share == visibility.visible_share("PATRICK", standing(), target)
    assert shares["WALL"] == 0.0
    assert 0.0 < shares["PANEL"] < 1.0


def test_the_agent_looks_at_the_nearest_thing_along_its_gaze(
    caster: Callable[[], RayCaster],
) -> None:
    off_axis = at(3 * math.cos(math.radians(30)), 3 * math.sin(math.radians(30)))
    visibility = seen_by_patrick(
        caster, {"BOX": at(4.0), "NEAR_BOX": at(2.0, 0.1), "SIDE_BOX": off_axis}
    )
    me = standing()
    assert visibility.looked_at("PATRICK", me, ["BOX", "NEAR_BOX", "SIDE_BOX"]) == "NEAR_BOX"
    assert visibility.looked_at("PATRICK", me, ["BOX", "SIDE_BOX"]) == "BOX"
    assert visibility.looked_at("PATRICK", me, ["SIDE_BOX"]) is None
    assert visibility.looked_at("PATRICK", me, []) is None


def test_what_the_agent_looked_at_keeps_a_looser_cone(caster: Callable[[], RayCaster]) -> None:
    # 12 degrees off the gaze: out of the 10 degree cone to enter, inside the 15 to stay
    a = math.radians(12)
    visibility = seen_by_patrick(caster, {"BOX": at(0.1 + 3 * math.cos(a), 3 * math.sin(a))})
    me = standing()
    assert visibility.looked_at("PATRICK", me, ["BOX"]) is None
    assert visibility.looked_at("PATRICK", me, ["BOX"], previous="BOX") == "BOX"


def test_the_agent_looks_where_it_believes_an_object_is(caster: Callable[[], RayCaster]) -> None:
    visibility = seen_by_patrick(caster, {"BOX": at(3.0, 2.0)})
    me = standing()
    assert visibility.looked_at("PATRICK", me, ["BOX"]) is None
    assert visibility.looked_at("PATRICK", me, ["BOX"], placements={"BOX": at(3.0)}) == "BOX"


def test_a_hypothetical_place_behind_a_wall_is_not_seen_one_in_the_open_is(
    caster: Callable[[], RayCaster],
) -> None:
    placements = {"BOX": at(3.0, 4.0), "WALL": at(1.5)}
    visibility = seen_by_patrick(caster, placements)
    me = standing()
    assert visibility.visible_share("PATRICK", me, "BOX") == 1.0
    assert visibility.visible_share_at("PATRICK", me, "BOX", at(3.0)) == 0.0
    assert not visibility.visible_at("PATRICK", me, "BOX", at(3.0))
    assert visibility.visible_share_at("PATRICK", me, "BOX", at(1.0, 0.5)) == 1.0
    assert visibility.visible_at("PATRICK", me, "BOX", at(1.0, 0.5))
    # pure: the prepared scene is unchanged
    assert visibility.visible_share("PATRICK", me, "BOX") == 1.0
    assert visibility.visible_share("PATRICK", me, "WALL") == 1.0


def test_a_hypothetical_place_is_seen_with_everything_else_where_it_is_given(
    caster: Callable[[], RayCaster],
) -> None:
    visibility = seen_by_patrick(caster, {"BOX": at(3.0, 4.0), "WALL": at(1.5)})
    me = standing()
    believed = {"BOX": at(3.0, 4.0)}  # in this model the wall is not there
    assert visibility.visible_share_at("PATRICK", me, "BOX", at(3.0), believed) == 1.0
    assert visibility.visible_share("PATRICK", me, "BOX", believed) == 1.0
    assert visibility.visible_share_at("PATRICK", me, "BOX", at(3.0)) == 0.0


def test_the_object_where_it_really_is_does_not_hide_its_hypothetical_place(
    caster: Callable[[], RayCaster],
) -> None:
    visibility = seen_by_patrick(caster, {"PANEL": at(2.0)})
    assert visibility.visible_share_at("PATRICK", standing(), "PANEL", at(4.0)) == 1.0


def test_unknown_ids_and_queries_before_prepare_are_refused(
    caster: Callable[[], RayCaster],
) -> None:
    with pytest.raises(RuntimeError, match="prepare"):
        Visibility(caster=caster).visible_share("PATRICK", standing(), "BOX")
    visibility = seen_by_patrick(caster, {"BOX": at(3.0)})
    with pytest.raises(KeyError, match="NOTHING"):
        visibility.visible_share("PATRICK", standing(), "NOTHING")
    with pytest.raises(KeyError, match="GHOST"):
        visibility.prepare({"GHOST": at(1.0)}, SCENE)


def test_shares_capped_at_the_threshold_decide_as_the_exact_ones_for_fewer_rays(
    caster: Callable[[], RayCaster],
) -> None:
    rays: list[int] = []

    def counting() -> RayCaster:
        inner = caster()

        class Counting:
            names = property(lambda _: inner.names)
            build = inner.build
            build_joined = inner.build_joined
            first_hits = inner.first_hits

            def first_hit_indices(
                self, origins: ArrayLike, directions: ArrayLike
            ) -> tuple[NDArray[np.intp], NDArray[np.float64]]:
                rays.append(len(np.asarray(origins)))
                return inner.first_hit_indices(origins, directions)

            def nearest_hits(
                self,
                origins: NDArray[np.float64],
                directions: NDArray[np.float64],
                rows: NDArray[np.intp],
                *kept: Any,
            ) -> None:
                rays.append(len(rows))
                inner.nearest_hits(origins, directions, rows, *kept)

        return Counting()

    placements = {
        "BOX": at(3.0),  # in full view
        "NEAR_BOX": at(2.0, 0.55),  # half behind the left screen
        "PANEL": at(4.0),  # mostly behind the box and the screen
        "LEFT_SCREEN": at(2.0, -0.6),
        "SIDE_BOX": at(3.0, -0.6),  # behind the screen
    }
    targets = [*placements, "WALL"]
    exact = seen_by_patrick(counting, placements).visible_shares("PATRICK", standing(), targets)
    every_ray, rays[:] = sum(rays), []
    cap = GeometrySettings().visible_share.enter
    capped = seen_by_patrick(counting, placements).visible_shares(
        "PATRICK", standing(), targets, up_to=cap
    )
    assert capped == {target: min(share, cap) for target, share in exact.items()}
    assert capped["BOX"] == cap and capped["SIDE_BOX"] == exact["SIDE_BOX"] < cap
    assert sum(rays) < every_ray


def test_furniture_is_built_once_while_only_small_objects_move() -> None:
    built = BuildRecordingCaster.built
    built.clear()
    visibility = Visibility(caster=BuildRecordingCaster)
    for step in range(3):
        placements = {"WALL": at(5.0), "BOX": at(3.0, 0.1 * step)}
        visibility.prepare(placements, SCENE, {"PATRICK": standing()})
        assert visibility.visible_share("PATRICK", standing(), "BOX") == 1.0
        visibility.visible_share_at("PATRICK", standing(), "BOX", at(4.0, 0.1 * step))
    assert sum("WALL" in names for names in built) == 1
    assert sum("BOX" in names and "PATRICK" in names for names in built) == 3
