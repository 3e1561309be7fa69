"""``oro serve --scenario``: the server replays the scenario into its own models at start-up and
takes live frames under ``/geometry`` (the paper's Fig. 1: Patrick's false belief)."""

from __future__ import annotations

import argparse
import asyncio
import json
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import pytest
from fastapi.testclient import TestClient

from api.app import create_app
from api.cli import serve, settings_from
from api.geometry import EmbeddedGeometry
from api.settings import ServerSettings
from geometry.beliefs import Algorithm
from geometry.exceptions import InvalidAction
from geometry.scenario.loader import SCENARIOS_DIR, load_scenario
from geometry.simulation.actions import ActionKind, ActionRequest
from oro_server.cli import build_parser
from oro_server.kb import KnowledgeBase
from oro_server.settings import CoreSettings

FIG1 = SCENARIOS_DIR / "paper-fig1.yaml"

#: W_BOX in plain view of everyone, away from the grey box (0.41 m: past isNextTo's leave)
#: the chains of two agents of the paper's scenes (the embedded worker's default depth)
CHAINS = ("PATRICK~BOB", "PATRICK~ROBOT", "BOB~PATRICK", "BOB~ROBOT")
IN_VIEW = {"time": 8.0, "objects": {"W_BOX": {"position": [0.2, -0.3, 0.81]}}}


@pytest.fixture
def client() -> Iterator[TestClient]:
    with TestClient(create_app(ServerSettings(memory=True, scenario=FIG1))) as c:
        yield c


def holds(client: TestClient, model: str, *statements: str) -> bool:
    answer = client.post(f"/models/{model}/check", json={"statements": list(statements)})
    assert answer.status_code == 200, answer.text
    result: bool = answer.json()["holds"]
    return result


def test_after_start_up_every_agent_of_the_scenario_has_a_model(client: TestClient) -> None:
    models = client.get("/models").json()["models"]
    assert models[0] == "myself"
    assert set(models) == {"myself", "PATRICK", "BOB", *CHAINS}
    assert client.get("/geometry/state").json() == {
        "time": 7.0,
        "frames": 8,
        "coalesced": 0,
        "waiting": 0,
        "present": ["BOB", "PATRICK", "ROBOT"],
    }


def test_the_scenario_s_facts_are_in_the_models(client: TestClient) -> None:
    for model in ("myself", "PATRICK", "BOB"):
        # the scene's static facts, and the inferences the server draws from them
        assert holds(client, model, 'W_BOX hasColor "white"', "PINK_TRASHBIN rdf:type Trashbin")
        assert holds(client, model, "W_BOX isOn TABLE")
    # the robot and Bob know the white box is next to the trashbin; Patrick, back, believes it
    # is still next to the grey box, and looks there (the paper's Fig. 1 (c) and VI-A)
    assert holds(client, "myself", "W_BOX isNextTo PINK_TRASHBIN", "B_BOX isNextTo GREY_BOX")
    assert holds(client, "BOB", "W_BOX isNextTo PINK_TRASHBIN")
    assert holds(client, "PATRICK", "W_BOX isNextTo GREY_BOX", "PATRICK looksAt W_BOX")
    assert not holds(client, "PATRICK", "W_BOX isNextTo PINK_TRASHBIN")
    assert not holds(client, "myself", "PATRICK looksAt W_BOX")


def test_a_live_frame_changes_the_facts(client: TestClient) -> None:
    answer = client.post("/geometry/frames", json=IN_VIEW)
    assert answer.status_code == 200, answer.text
    changes = answer.json()["changes"]
    assert set(changes) == {"myself", "PATRICK", "BOB", *CHAINS}
    assert "W_BOX isMoving true" in changes["myself"]["added"]
    # Patrick sees the white box where it is: his false belief is gone
    assert "GREY_BOX isNextTo W_BOX" in changes["PATRICK"]["removed"]
    assert holds(client, "PATRICK", "W_BOX isVisibleBy PATRICK", "W_BOX isMoving true")
    assert not holds(client, "PATRICK", "W_BOX isNextTo GREY_BOX")
    # the same frame again changes nothing
    assert client.post("/geometry/frames", json=IN_VIEW).json() == {"time": 8.0, "changes": {}}


def test_a_bad_live_frame_changes_no_model(client: TestClient) -> None:
    revision = client.get("/health").json()["revision"]
    bad = {
        "time": 8.0,
        "objects": {"W_BOX": {"position": [0.2, -0.3, 0.81]}, "GHOST": {"position": [0, 0, 0]}},
    }
    answer = client.post("/geometry/frames", json=bad)
    assert answer.status_code == 400
    assert answer.json()["detail"]["entity"] == "GHOST"
    back = client.post("/geometry/frames", json={"time": 1.0})  # before the story's end
    assert back.status_code == 400
    assert back.json()["detail"]["field"] == "time"
    assert client.get("/health").json()["revision"] == revision
    assert holds(client, "PATRICK", "W_BOX isNextTo GREY_BOX")


def test_live_frames_over_the_websocket(client: TestClient) -> None:
    with client.websocket_connect("/geometry/frames") as socket:
        socket.send_text(json.dumps({"time": 7.0, "objects": {"GHOST": {"position": [0, 0, 0]}}}))
        assert socket.receive_json()["error"] == "invalid_frame"
        socket.send_text(json.dumps(IN_VIEW))
        assert "W_BOX isMoving true" in socket.receive_json()["changes"]["myself"]["added"]
    assert holds(client, "myself", "W_BOX isMoving true")


def test_a_frame_nested_too_deep_or_naming_no_unicode_changes_no_model(
    client: TestClient,
) -> None:
    revision = client.get("/health").json()["revision"]
    state = client.get("/geometry/state").json()
    deep = '{"time": 8.0, "objects": {"W_BOX": {"position": ' + "[" * 1_000 + "]" * 1_000 + "}}}"
    lone = '{"time": 8.0, "objects": {"\\ud800": {"position": [0, 0, 0]}}}'
    headers = {"content-type": "application/json"}

    too_deep = client.post("/geometry/frames", content=deep, headers=headers)
    no_unicode = client.post("/geometry/frames", content=lone, headers=headers)
    with client.websocket_connect("/geometry/frames") as socket:
        socket.send_text(deep)
        over_socket = socket.receive_json()
        socket.send_text(lone)
        unencodable = socket.receive_text()

    assert too_deep.status_code == 400 and too_deep.json()["error"] == "json_too_deep"
    assert too_deep.json()["detail"]["max_json_depth"] == ServerSettings().max_json_depth
    assert no_unicode.status_code == 400
    assert no_unicode.json()["detail"]["field"] == "objects['\\ud800']"
    assert over_socket["error"] == "json_too_deep"
    unencodable.encode("utf-8")  # what the server sends it can encode
    assert json.loads(unencodable)["error"] == "invalid_frame"
    assert client.get("/health").json()["revision"] == revision
    assert client.get("/geometry/state").json() == state


def test_telling_patrick_where_the_box_is(client: TestClient) -> None:
    answer = client.post("/geometry/tell", json={"agent": "PATRICK", "object": "W_BOX"})
    assert answer.status_code == 200, answer.text
    # in public: Bob hears it, and believes Patrick knows (his chain's model says so)
    assert set(answer.json()["changes"]) == {
        "PATRICK",
        "PATRICK~ROBOT",
        "PATRICK~BOB",
        "BOB~PATRICK",
    }
    assert holds(client, "PATRICK", "W_BOX isNextTo PINK_TRASHBIN")
    assert not holds(client, "PATRICK", "W_BOX isNextTo GREY_BOX")
    assert holds(client, "BOB~PATRICK", "W_BOX isNextTo PINK_TRASHBIN")


def test_telling_patrick_in_private_leaves_what_bob_believes_he_believes(
    client: TestClient,
) -> None:
    told = {"agent": "PATRICK", "object": "W_BOX", "private": True}
    answer = client.post("/geometry/tell", json=told)
    assert answer.status_code == 200, answer.text
    assert set(answer.json()["changes"]) == {"PATRICK", "PATRICK~ROBOT"}
    assert holds(client, "PATRICK~ROBOT", "W_BOX isNextTo PINK_TRASHBIN")
    assert holds(client, "BOB~PATRICK", "W_BOX isNextTo GREY_BOX")


def test_a_tell_with_a_private_that_is_no_boolean_is_refused_naming_it(
    client: TestClient,
) -> None:
    told = {"agent": "PATRICK", "object": "W_BOX", "private": "no"}
    answer = client.post("/geometry/tell", json=told)
    assert answer.status_code == 422, answer.text
    assert [problem["field"] for problem in answer.json()["detail"]] == ["body.private"]
    assert holds(client, "PATRICK", "W_BOX isNextTo GREY_BOX")


def test_replay_starts_the_story_afresh_up_to_a_step(client: TestClient) -> None:
    client.post("/geometry/frames", json=IN_VIEW)
    answer = client.post("/geometry/replay", json={"until": "a_all_present"})
    assert answer.status_code == 200, answer.text
    assert answer.json() == {
        "scenario": "paper-fig1",
        "steps": ["a_all_present"],
        "frames": 2,
        "time": 1.0,
    }
    # Fig. 1 (a): the white box behind the grey box, the black one next to the trashbin; nothing
    # left of the story's end, nor of the live frame
    assert holds(client, "myself", "W_BOX isNextTo GREY_BOX", "B_BOX isNextTo PINK_TRASHBIN")
    assert not holds(client, "myself", "B_BOX isNextTo GREY_BOX")
    assert not holds(client, "myself", "W_BOX isNextTo PINK_TRASHBIN")
    assert holds(client, "myself", "W_BOX isMoving true")  # Bob has just moved it
    assert not holds(client, "myself", "B_BOX isMoving true")
    assert not holds(client, "myself", "W_BOX isVisibleBy PATRICK")
    assert client.get("/geometry/state").json()["time"] == 1.0
    # the whole story again
    whole = client.post("/geometry/replay").json()
    assert whole["frames"] == 8 and whole["time"] == 7.0
    assert holds(client, "PATRICK", "W_BOX isNextTo GREY_BOX")
    unknown = client.post("/geometry/replay", json={"until": "z_the_end"})
    assert unknown.status_code == 400
    assert "a_all_present" in unknown.json()["message"]


def test_with_a_token_the_geometry_routes_need_it() -> None:
    settings = ServerSettings(memory=True, scenario=FIG1, token="s3cret")
    with TestClient(create_app(settings)) as client:
        assert client.post("/geometry/frames", json=IN_VIEW).status_code == 401
        assert client.post("/geometry/replay").status_code == 401
        with pytest.raises(Exception), client.websocket_connect("/geometry/frames"):  # noqa: B017
            pass
        good = {"Authorization": "Bearer s3cret"}
        assert client.post("/geometry/frames", json=IN_VIEW, headers=good).status_code == 200
        with client.websocket_connect("/geometry/frames", headers=good) as socket:
            socket.send_text(json.dumps(IN_VIEW))
            assert socket.receive_json() == {"time": 8.0, "changes": {}}


def test_without_a_scenario_there_is_no_geometry() -> None:
    with TestClient(create_app(ServerSettings(memory=True))) as client:
        assert client.get("/models").json()["models"] == ["myself"]
        assert client.post("/geometry/frames", json=IN_VIEW).status_code == 404


def test_a_shipped_scenario_by_name_and_from_the_environment(
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    monkeypatch.setenv("ORO_SCENARIO", "paper-fig2")
    settings = ServerSettings(memory=True)
    assert settings.scenario == Path("paper-fig2")
    with TestClient(create_app(settings)) as client:
        assert set(client.get("/models").json()["models"]) == {
            "myself",
            "PATRICK",
            "BOB",
            *CHAINS,
        }
        # Fig. 2: back, Patrick sees the black box is gone from where he left it
        assert holds(client, "PATRICK", "B_BOX hasKnownLocation false")


def test_without_beliefs_the_embedded_worker_runs_algorithm_1() -> None:
    settings = ServerSettings(memory=True, scenario=FIG1, geometry_beliefs=False)
    with TestClient(create_app(settings)) as c:
        # back from his absence, Patrick is assumed to know where the white box went
        assert holds(c, "PATRICK", "W_BOX isNextTo PINK_TRASHBIN")
        assert not holds(c, "PATRICK", "W_BOX isNextTo GREY_BOX")


def test_the_command_line_takes_a_scenario_and_refuses_a_bad_one(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    args = build_parser().parse_args(["serve", "--memory", "--scenario", str(FIG1)])
    assert settings_from(args).scenario == FIG1
    assert settings_from(args).geometry_beliefs
    args = build_parser().parse_args(["serve", "--memory", "--scenario", "x", "--no-beliefs"])
    assert not settings_from(args).geometry_beliefs
    bad = tmp_path / "bad.yaml"
    bad.write_text("entities: [}\n")
    args = build_parser().parse_args(["serve", "--memory", "--scenario", str(bad)])
    assert serve(args) == 2
    err = capsys.readouterr().err
    assert "--scenario" in err and "bad.yaml" in err
    missing = argparse.Namespace(**{**vars(args), "scenario": tmp_path / "missing.yaml"})
    assert serve(missing) == 2
    assert "missing.yaml" in capsys.readouterr().err


# -- scenario mode: actions and the story's steps played now ------------------------------------


def act(client: TestClient, action: str, obj: str, target: str | None = None) -> Any:
    body = {"agent": "PATRICK", "action": action, "object": obj, "target": target}
    return client.post("/geometry/actions", json=body)


def test_patrick_acts_on_his_false_belief_then_on_what_he_is_told(client: TestClient) -> None:
    assert act(client, "go_to", "W_BOX").status_code == 200
    revision = client.get("/health").json()["revision"]
    refused = act(client, "pick", "W_BOX")
    assert refused.status_code == 400
    assert refused.json()["error"] == "invalid_action"
    assert refused.json()["detail"] == {"agent": "PATRICK", "action": "pick", "field": "object"}
    assert "PATRICK looked for it next to GREY_BOX" in refused.json()["message"]
    assert client.get("/health").json()["revision"] == revision  # no model changed
    client.post("/geometry/tell", json={"agent": "PATRICK", "object": "W_BOX"})
    assert act(client, "go_to", "W_BOX").status_code == 200
    assert holds(client, "myself", "W_BOX isReachableBy PATRICK")
    assert act(client, "pick", "W_BOX").status_code == 200
    assert act(client, "throw", "W_BOX", "PINK_TRASHBIN").status_code == 200
    for model in ("myself", "PATRICK", "BOB"):
        assert holds(client, model, "W_BOX isIn PINK_TRASHBIN")
        assert not holds(client, model, "W_BOX isOn TABLE")
    assert client.get("/geometry/state").json()["frames"] == 8 + 2 + 2 + 1 + 1


def test_a_step_played_now_follows_the_last_frame(client: TestClient) -> None:
    client.post("/geometry/replay", json={"until": "a_all_present"})  # the story at t=1
    assert act(client, "go_to", "B_BOX").json()["time"] == 3.0  # the walk, then standing there
    # Fig. 1 (b), written for t=2..4, played now: t=4..6
    away = client.post("/geometry/play", json={"step": "b_patrick_away"})
    assert away.status_code == 200, away.text
    assert away.json()["time"] == 6.0
    assert "B_BOX isNextTo GREY_BOX" in away.json()["changes"]["myself"]["added"]
    assert client.get("/geometry/state").json() == {
        "time": 6.0,
        "frames": 2 + 2 + 3,
        "coalesced": 0,
        "waiting": 0,
        "present": ["BOB", "ROBOT"],
    }
    # back where the story has him come back (not where he walked to): his false belief
    back = client.post("/geometry/play", json={"step": "c_patrick_back"}).json()
    assert back["time"] == 8.0
    assert holds(client, "PATRICK", "W_BOX isNextTo GREY_BOX", "B_BOX isNextTo GREY_BOX")
    assert holds(client, "myself", "W_BOX isNextTo PINK_TRASHBIN")


def test_playing_an_unknown_step_names_it_and_lists_the_steps(client: TestClient) -> None:
    revision = client.get("/health").json()["revision"]
    answer = client.post("/geometry/play", json={"step": "e_the_end"})
    assert answer.status_code == 400
    body = answer.json()
    assert "e_the_end" in body["message"] and "c_patrick_back" in body["message"]
    assert body["detail"]["field"] == "step" and body["detail"]["step"] == "e_the_end"
    assert body["detail"]["steps"][0] == "a_all_present"
    assert client.post("/geometry/play", json={}).status_code == 422
    assert client.get("/health").json()["revision"] == revision


def test_a_replay_empties_the_hands(client: TestClient) -> None:
    assert act(client, "pick", "B_BOX").status_code == 200
    client.post("/geometry/replay")
    refused = act(client, "throw", "B_BOX", "PINK_TRASHBIN")
    assert refused.status_code == 400
    assert "PATRICK does not hold B_BOX" in refused.json()["message"]
    assert holds(client, "myself", "B_BOX isOn TABLE")


def test_with_algorithm_1_patrick_still_walks_to_the_grey_box() -> None:
    scenario = load_scenario(FIG1)

    async def story(kb: KnowledgeBase) -> str:
        geometry = EmbeddedGeometry(scenario, kb, algorithm=Algorithm.SIMPLE)
        try:
            await geometry.replay()
            await geometry.live.act(ActionRequest("PATRICK", ActionKind.GO_TO, "W_BOX"))
            with pytest.raises(InvalidAction) as refused:
                await geometry.live.act(ActionRequest("PATRICK", ActionKind.PICK, "W_BOX"))
            return refused.value.message
        finally:
            geometry.close()

    with KnowledgeBase(CoreSettings()) as kb:
        message = asyncio.run(story(kb))
        # his model (Algorithm 1) has the box by the trashbin; he looked by the grey box
        assert kb.check(["W_BOX isNextTo PINK_TRASHBIN"], model="PATRICK")
    assert "PATRICK looked for it next to GREY_BOX" in message


def test_a_restart_on_a_durable_store_leaves_no_fact_of_the_last_run_that_no_longer_holds(
    tmp_path: Path,
) -> None:
    """The server keeps its models on disk; the embedded worker starts again from the story's
    beginning: what the last run's live frame left (W_BOX away from the grey box, in plain
    view) goes, and the models say what the story says, as on a first start."""
    durable = ServerSettings(data_dir=tmp_path / "data", scenario=FIG1)
    with TestClient(create_app(durable)) as first:
        assert first.post("/geometry/frames", json=IN_VIEW).status_code == 200
        assert not holds(first, "myself", "GREY_BOX isNextTo W_BOX")
        assert holds(first, "PATRICK", "W_BOX isVisibleBy PATRICK")
    with TestClient(create_app(ServerSettings(memory=True, scenario=FIG1))) as fresh:
        expected = {
            model: set(
                fresh.get(f"/models/{model}/facts", params={"inferred": "false"}).json()[
                    "statements"
                ]
            )
            for model in ("myself", "PATRICK", "BOB")
        }
    with TestClient(create_app(durable)) as again:
        for model, facts in expected.items():
            held = again.get(f"/models/{model}/facts", params={"inferred": "false"}).json()
            assert set(held["statements"]) == facts, model
        assert holds(again, "PATRICK", "W_BOX isNextTo GREY_BOX")  # his false belief again
