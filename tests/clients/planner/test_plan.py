"""Shared plans: streams, links, the text a demo prints; and the actions' notation."""

from __future__ import annotations

import pytest

from clients.planner import Action, ActionKind, PlanStep, SharedPlan

CONTRADICT = Action(ActionKind.CONTRADICT, "ROBOT", "W_BOX", "PATRICK")
GO_TO = Action(ActionKind.GO_TO, "PATRICK", "W_BOX")
PICK = Action(ActionKind.PICK, "PATRICK", "W_BOX")
THROW = Action(ActionKind.THROW, "PATRICK", "W_BOX", "PINK_TRASHBIN")


def fig4a_end() -> SharedPlan:
    return SharedPlan(
        (
            PlanStep(0, CONTRADICT, start=0, end=1),
            PlanStep(1, GO_TO, after=(0,), start=1, end=4),
            PlanStep(2, PICK, start=4, end=6),
            PlanStep(3, THROW, start=6, end=8),
        ),
        cost=5.0,
    )


def test_actions_read_as_the_paper_writes_them() -> None:
    assert str(CONTRADICT) == "contradict(ROBOT, PATRICK, W_BOX)"
    assert str(PICK) == "pick(PATRICK, W_BOX)"
    assert str(THROW) == "throw(PATRICK, W_BOX, PINK_TRASHBIN)"
    assert str(GO_TO) == "go_to(PATRICK, W_BOX)"
    assert CONTRADICT.is_communication
    assert CONTRADICT.addressee == "PATRICK"
    assert not THROW.is_communication


def test_an_action_missing_its_target_is_refused() -> None:
    with pytest.raises(ValueError, match="throw"):
        Action(ActionKind.THROW, "PATRICK", "W_BOX")
    with pytest.raises(ValueError, match="pick takes no target"):
        Action(ActionKind.PICK, "PATRICK", "W_BOX", "PINK_TRASHBIN")


def test_streams_and_links() -> None:
    shared = fig4a_end()

    assert shared.agents == ("ROBOT", "PATRICK")
    assert [s.index for s in shared.streams["PATRICK"]] == [1, 2, 3]
    assert [s.action for s in shared.streams["ROBOT"]] == [CONTRADICT]
    assert shared.causal_links == ((0, 1),)


def test_render_numbers_each_step_with_its_agent_times_links_and_streams() -> None:
    assert fig4a_end().render() == "\n".join(
        [
            "shared plan: makespan 8 s, cost 5 (ROBOT: 1 step, PATRICK: 3 steps)",
            "  1. ROBOT    0-1  contradict(ROBOT, PATRICK, W_BOX)",
            "  2. PATRICK  1-4  go_to(PATRICK, W_BOX)  after 1",
            "  3. PATRICK  4-6  pick(PATRICK, W_BOX)",
            "  4. PATRICK  6-8  throw(PATRICK, W_BOX, PINK_TRASHBIN)",
            "  streams: ROBOT 1 | PATRICK 2 > 3 > 4",
        ]
    )


def test_a_link_within_one_stream_or_forward_is_refused() -> None:
    with pytest.raises(ValueError, match="its own stream"):
        SharedPlan((PlanStep(0, GO_TO), PlanStep(1, PICK, after=(0,))), cost=2)
    with pytest.raises(ValueError, match="waits for step 1"):
        SharedPlan((PlanStep(0, GO_TO, after=(1,)), PlanStep(1, CONTRADICT)), cost=2)
    with pytest.raises(ValueError, match="index 3"):
        SharedPlan((PlanStep(3, GO_TO),), cost=2)
