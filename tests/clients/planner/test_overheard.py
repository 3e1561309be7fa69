"""Who overheard what, through the whole pipeline (scenario -> embedded geometry worker ->
models -> the belief snapshot -> the planner): the robot tells Patrick where the white box is,
in public or in private, with Bob next to him; then it plans "clean the table" with Bob alone.

The story (``stories/overheard.yaml``, Fig. 1's scene): both were away while the robot moved
the white box from behind the grey box to behind the trashbin; back, neither sees either place,
so both believe it is behind the grey box (a distinct belief each). The robot does not reach the
white box where it is; Bob must walk to it, and needs to know where it is. Bob stands within
hearing (``hearing_m``, 5 m) of the robot: a public tell reaches him, and, in the chains, each
believes the other heard it (``PATRICK~BOB``, ``BOB~PATRICK``); a private one reaches Patrick
alone.
"""

from __future__ import annotations

from collections.abc import Iterator
from pathlib import Path

import pytest
from fastapi.testclient import TestClient

from api.app import create_app
from api.settings import ServerSettings
from clients import KnowledgeClient
from clients.beliefs import Knowledge, read_beliefs
from clients.planner import ActionKind, SharedPlan, plan, read_task
from tests.api.conftest import AppTransport

STORY = Path(__file__).parent / "stories" / "overheard.yaml"
COMMUNICATIONS = (ActionKind.INFORM, ActionKind.CONTRADICT)


@pytest.fixture
def server() -> Iterator[tuple[TestClient, KnowledgeClient]]:
    settings = ServerSettings(memory=True, scenario=STORY)
    with (
        TestClient(create_app(settings)) as http,
        KnowledgeClient(transport=AppTransport(http)) as kb,
    ):
        yield http, kb


def where(kb: KnowledgeClient, model: str) -> set[str]:
    """What ``model`` says the white box is next to or on (its location's landmarks)."""
    view = kb.model(model)
    return {
        str(row["x"])
        for predicate in ("isOn", "isNextTo")
        for row in view.find([f"W_BOX {predicate} ?x"], vars=["x"])
    }


def bobs_plan(kb: KnowledgeClient) -> SharedPlan:
    return plan(read_beliefs(kb), read_task(kb, ["ROBOT", "BOB"]))


def told_to_bob(shared: SharedPlan) -> list[str]:
    return [str(a) for a in shared.actions if a.kind in COMMUNICATIONS and a.addressee == "BOB"]


def test_before_anything_is_said_bobs_plan_contradicts_him(
    server: tuple[TestClient, KnowledgeClient],
) -> None:
    _, kb = server
    beliefs = read_beliefs(kb)
    assert beliefs.knowledge("PATRICK", "W_BOX") is Knowledge.DISTINCT
    assert beliefs.knowledge("BOB", "W_BOX") is Knowledge.DISTINCT
    assert not beliefs.reaches("ROBOT", "W_BOX")
    assert told_to_bob(bobs_plan(kb)) == ["contradict(ROBOT, BOB, W_BOX)"]


def test_bob_overheard_the_robot_tell_patrick_so_his_plan_tells_him_nothing(
    server: tuple[TestClient, KnowledgeClient],
) -> None:
    http, kb = server
    told = http.post("/geometry/tell", json={"agent": "PATRICK", "object": "W_BOX"})
    assert told.status_code == 200, told.text

    robot = where(kb, "myself")
    assert where(kb, "PATRICK") == robot
    assert where(kb, "BOB") == robot  # he heard it
    assert where(kb, "PATRICK~BOB") == robot  # Patrick believes Bob heard it
    assert where(kb, "BOB~PATRICK") == robot  # and Bob that Patrick did
    assert read_beliefs(kb).knowledge("BOB", "W_BOX") is Knowledge.SHARED
    shared = bobs_plan(kb)
    assert told_to_bob(shared) == []
    assert "go_to(BOB, W_BOX)" in [str(a) for a in shared.actions]


def test_told_in_private_patrick_alone_knows_and_bobs_plan_still_contradicts_him(
    server: tuple[TestClient, KnowledgeClient],
) -> None:
    http, kb = server
    told = http.post(
        "/geometry/tell", json={"agent": "PATRICK", "object": "W_BOX", "private": True}
    )
    assert told.status_code == 200, told.text

    robot = where(kb, "myself")
    assert where(kb, "PATRICK") == robot
    assert where(kb, "BOB") != robot
    assert where(kb, "PATRICK~BOB") != robot  # Patrick knows Bob did not hear it
    assert read_beliefs(kb).knowledge("BOB", "W_BOX") is Knowledge.DISTINCT
    assert told_to_bob(bobs_plan(kb)) == ["contradict(ROBOT, BOB, W_BOX)"]
