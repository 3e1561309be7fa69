"""``GET /geometry/scene`` and ``/geometry/world``: the embedded worker's scene and each model's
beliefs as data (the paper's Fig. 1 and Fig. 2, replayed at start-up)."""

from __future__ import annotations

from collections.abc import Iterator
from typing import Any

import pytest
from fastapi.testclient import TestClient

from api.app import create_app
from api.settings import ServerSettings
from geometry.scenario.loader import SCENARIOS_DIR, load_scenario
from geometry.settings import GeometrySettings
from tests.api.rest import error, ok

#: where Fig. 1 and 2 put the boxes (x, y on the table; the small boxes' centres at z 0.81)
W_A = [-0.4, 0.26, 0.81]  # behind the grey box
W_B = [0.7, 0.31, 0.81]  # behind the trashbin
B_B = [-0.15, -0.08, 0.81]  # next to the grey box


def serving(name: str) -> Iterator[TestClient]:
    settings = ServerSettings(memory=True, scenario=SCENARIOS_DIR / f"{name}.yaml")
    with TestClient(create_app(settings)) as client:
        yield client


@pytest.fixture
def fig1() -> Iterator[TestClient]:
    yield from serving("paper-fig1")


@pytest.fixture
def fig2() -> Iterator[TestClient]:
    yield from serving("paper-fig2")


def close(a: list[float] | None, b: list[float]) -> bool:
    return a is not None and all(abs(x - y) < 1e-6 for x, y in zip(a, b, strict=True))


def test_the_scene_lists_its_furniture_objects_and_agents(fig1: TestClient) -> None:
    scene = ok(fig1.get("/geometry/scene"))

    assert scene["scenario"] == "paper-fig1"
    assert scene["robot"] == "ROBOT"
    entities = {e["id"]: e for e in scene["entities"]}
    assert set(entities) == {"TABLE", "GREY_BOX", "PINK_TRASHBIN", "W_BOX", "B_BOX"}
    assert entities["GREY_BOX"]["shape"] == {"box": [0.5, 0.5, 0.5], "mesh": None}
    assert entities["W_BOX"]["movable"] and not entities["TABLE"]["movable"]
    assert entities["PINK_TRASHBIN"]["container"] == "open"
    agents = {a["id"]: a for a in scene["agents"]}
    assert agents["ROBOT"]["model"] == "myself"
    assert agents["PATRICK"]["model"] == "PATRICK"
    # the scenario's field of view where it gives one, else the settings' (a person's, a robot's)
    settings = GeometrySettings()
    for spec in load_scenario(SCENARIOS_DIR / "paper-fig1.yaml").scene.agents.values():
        default = settings.robot_fov_deg if spec.cls == "Robot" else settings.human_fov_deg
        expected = spec.fov_deg if spec.fov_deg is not None else default
        assert agents[spec.id]["fov_deg"] == expected
    assert agents["PATRICK"]["vertical_fov_deg"] == settings.vertical_fov_deg


def test_after_fig1_patrick_believes_the_white_box_behind_the_grey_box(fig1: TestClient) -> None:
    world = ok(fig1.get("/geometry/world"))

    assert close(world["objects"]["W_BOX"]["position"], W_B)  # where the robot sees it
    patrick = world["beliefs"]["PATRICK"]["W_BOX"]
    assert patrick["kind"] == "distinct"
    assert close(patrick["position"], W_A)
    robot = world["beliefs"]["myself"]["W_BOX"]
    assert robot["kind"] == "perceived"
    assert close(robot["position"], W_B)
    assert world["beliefs"]["BOB"]["W_BOX"]["kind"] == "shared"
    assert world["agents"]["PATRICK"]["present"]


def test_after_fig1_the_chains_have_their_beliefs_too(fig1: TestClient) -> None:
    models = ok(fig1.get("/models"))["models"]
    world = ok(fig1.get("/geometry/world"))

    chains = [m for m in models if "~" in m]
    assert "PATRICK~BOB" in chains
    assert set(world["beliefs"]) == set(models)  # the robot, each agent, each chain
    # the robot believes Patrick believes Bob believes the white box where Patrick does
    patrick_bob = world["beliefs"]["PATRICK~BOB"]["W_BOX"]
    assert patrick_bob["kind"] == "distinct"
    assert close(patrick_bob["position"], W_A)


def test_the_world_gives_the_beliefs_of_the_models_asked(fig1: TestClient) -> None:
    world = ok(fig1.get("/geometry/world", params={"models": "PATRICK~BOB,myself"}))

    assert set(world["beliefs"]) == {"PATRICK~BOB", "myself"}
    assert world["objects"]["W_BOX"]  # the poses all the same
    bad = fig1.get("/geometry/world", params={"models": "PATRICK,no spaces"})
    assert error(bad, 400, "invalid_model_name")["message"].startswith("'no spaces'")


def test_a_model_the_server_has_not_is_404_as_on_its_own_routes(fig1: TestClient) -> None:
    asked = fig1.get("/geometry/world", params={"models": "PATRICK, NOBODY,myself"})
    own = fig1.get("/models/NOBODY/facts")

    body = error(asked, 404, "unknown_model")
    assert body["message"] == error(own, 404, "unknown_model")["message"]
    assert body["detail"] == {"model": "NOBODY", "field": "models"}
    assert fig1.get("/geometry/world", params={"models": "NOBODY", "time": 0}).status_code == 404


def test_the_first_model_asked_that_is_not_is_named_in_the_parameter(fig1: TestClient) -> None:
    unknown_first = fig1.get("/geometry/world", params={"models": "NOBODY,no spaces"})
    assert error(unknown_first, 404, "unknown_model")["detail"]["model"] == "NOBODY"

    bad = error(
        fig1.get("/geometry/world", params={"models": "no spaces"}), 400, "invalid_model_name"
    )
    own = error(fig1.get("/models/no spaces/facts"), 400, "invalid_model_name")
    assert bad["message"] == own["message"]
    assert bad["detail"] == {**own["detail"], "field": "models"}


@pytest.mark.parametrize(
    ("models", "status", "kind"),
    [
        ("PATRICK~PATRICK", 400, "invalid_model_name"),  # no chain: twice in a row
        ("ROBOT~PATRICK", 400, "invalid_model_name"),  # no chain starts with the robot
        ("PATRICK~NOBODY", 404, "unknown_model"),  # an agent with no model
    ],
)
def test_a_chain_the_server_allows_no_model_for_is_answered_as_its_own_routes(
    fig1: TestClient, models: str, status: int, kind: str
) -> None:
    asked = error(fig1.get("/geometry/world", params={"models": models}), status, kind)
    own = error(fig1.get(f"/models/{models}/facts"), status, kind)

    assert asked["message"] == own["message"]
    assert asked["detail"] == {**own["detail"], "field": "models"}


def test_a_model_with_no_beliefs_in_the_scene_is_left_out(fig1: TestClient) -> None:
    ok(fig1.put("/models/ALICE"), 201)

    world = ok(fig1.get("/geometry/world", params={"models": "ALICE,PATRICK"}))

    assert set(world["beliefs"]) == {"PATRICK"}


def test_after_fig2_patrick_lacks_a_belief_last_held_where_he_left_it(fig2: TestClient) -> None:
    belief = ok(fig2.get("/geometry/world"))["beliefs"]["PATRICK"]["B_BOX"]

    assert belief["kind"] == "unknown"
    assert belief["position"] is None
    assert close(belief["last_position"], B_B)  # where it was when he left


def test_a_replay_starts_a_new_trail(fig2: TestClient) -> None:
    ok(fig2.post("/geometry/replay", json={"until": "a_all_present"}))

    belief = ok(fig2.get("/geometry/world"))["beliefs"]["PATRICK"]["B_BOX"]

    assert belief["kind"] == "shared"
    assert close(belief["last_position"], B_B)


def test_a_live_frame_moves_what_the_world_answers(fig1: TestClient) -> None:
    frame: dict[str, Any] = {"time": 8.0, "objects": {"B_BOX": {"position": [0.3, -0.3, 0.81]}}}
    ok(fig1.post("/geometry/frames", json=frame))

    world = ok(fig1.get("/geometry/world"))

    assert world["time"] == 8.0
    assert close(world["objects"]["B_BOX"]["position"], [0.3, -0.3, 0.81])
    assert close(world["beliefs"]["PATRICK"]["B_BOX"]["position"], [0.3, -0.3, 0.81])


def test_without_a_scenario_there_is_no_scene() -> None:
    with TestClient(create_app(ServerSettings(memory=True))) as client:
        assert client.get("/geometry/scene").status_code == 404
        assert client.get("/geometry/world").status_code == 404


def test_the_timeline_lists_the_replayed_frames_and_the_world_then(fig1: TestClient) -> None:
    frames = ok(fig1.get("/geometry/timeline"))["frames"]

    assert [f["frames"] for f in frames] == list(range(1, 9))  # Fig. 1's 8 frames
    assert [f["time"] for f in frames] == sorted(f["time"] for f in frames)
    first = ok(fig1.get("/geometry/world", params={"time": frames[0]["applied_at"]}))
    assert first["frames"] == 1
    assert first["applied_at"] == frames[0]["applied_at"]
    assert first["beliefs"]["PATRICK"]["W_BOX"]["kind"] == "shared"  # before Bob moved it
    last = ok(fig1.get("/geometry/world", params={"time": frames[-1]["applied_at"]}))
    assert last["beliefs"]["PATRICK"]["W_BOX"]["kind"] == "distinct"


def test_the_facts_then_match_the_world_then(fig1: TestClient) -> None:
    frames = ok(fig1.get("/geometry/timeline"))["frames"]

    first, last = (
        ok(fig1.get("/models/PATRICK/state", params={"time": frames[i]["applied_at"]}))
        for i in (0, -1)
    )

    # at the start the white box stands by the black one; Bob then takes it away
    assert "W_BOX isNextTo B_BOX" in first["asserted"] + first["inferred"]
    assert "W_BOX isNextTo B_BOX" not in last["asserted"] + last["inferred"]
    assert first["revision"] < last["revision"]


def test_a_time_before_the_first_frame_kept_is_400_naming_it(fig1: TestClient) -> None:
    oldest = ok(fig1.get("/geometry/timeline"))["frames"][0]["applied_at"]

    body = error(fig1.get("/geometry/world", params={"time": oldest - 60}), 400, "invalid_argument")

    assert body["detail"]["field"] == "time"
    assert body["detail"]["oldest"] == oldest
