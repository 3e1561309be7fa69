"""``oro serve --scenario``: the server replays the scenario into its own models at start-up and
takes live frames under ``/geometry`` (the paper's Fig. 1: Patrick's false belief)."""

from __future__ import annotations

import argparse
import json
from collections.abc import Iterator
from pathlib import Path

import pytest
from fastapi.testclient import TestClient

from api.app import create_app
from api.cli import serve, settings_from
from api.settings import ServerSettings
from geometry.scenario import SCENARIOS_DIR
from oro_server.cli import build_parser

FIG1 = SCENARIOS_DIR / "paper-fig1.yaml"

#: W_BOX in plain view of everyone, away from the grey box (0.41 m: past isNextTo's leave)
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
    assert set(models) == {"myself", "PATRICK", "BOB"}
    assert client.get("/geometry/state").json() == {
        "time": 7.0,
        "frames": 8,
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
    assert set(changes) == {"myself", "PATRICK", "BOB"}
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


def test_telling_patrick_where_the_box_is(client: TestClient) -> None:
    answer = client.post("/geometry/tell", json={"agent": "PATRICK", "object": "W_BOX"})
    assert answer.status_code == 200, answer.text
    assert set(answer.json()["changes"]) == {"PATRICK"}
    assert holds(client, "PATRICK", "W_BOX isNextTo PINK_TRASHBIN")
    assert not holds(client, "PATRICK", "W_BOX isNextTo GREY_BOX")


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
        assert set(client.get("/models").json()["models"]) == {"myself", "PATRICK", "BOB"}
        # Fig. 2: back, Patrick sees the black box is gone from where he left it
        assert holds(client, "PATRICK", "B_BOX hasKnownLocation false")


def test_the_command_line_takes_a_scenario_and_refuses_a_bad_one(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    args = build_parser().parse_args(["serve", "--memory", "--scenario", str(FIG1)])
    assert settings_from(args).scenario == FIG1
    bad = tmp_path / "bad.yaml"
    bad.write_text("entities: [}\n")
    args = build_parser().parse_args(["serve", "--memory", "--scenario", str(bad)])
    assert serve(args) == 2
    err = capsys.readouterr().err
    assert "--scenario" in err and "bad.yaml" in err
    missing = argparse.Namespace(**{**vars(args), "scenario": tmp_path / "missing.yaml"})
    assert serve(missing) == 2
    assert "missing.yaml" in capsys.readouterr().err
