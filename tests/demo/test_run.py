"""``oro demo`` end to end: each paper scenario over a real server on loopback (the demo starts
its own), checking the story's facts per step, the dialogue, the plan action by action, and what
the executive executed and skipped."""

from __future__ import annotations

from collections.abc import Mapping

import pytest

from clients.dialogue import ReplyKind
from clients.executive import StepStatus
from demo.run import DemoResult, run_demo
from demo.script import demo_script
from geometry.replay import KeyFacts

EXECUTED, SKIPPED = StepStatus.EXECUTED, StepStatus.SKIPPED


def run(name: str, beliefs: bool = True) -> tuple[DemoResult, list[str]]:
    lines: list[str] = []
    return run_demo(demo_script(name), beliefs=beliefs, out=lines.append), lines


def where(
    models: Mapping[str, Mapping[str, KeyFacts]], model: str, obj: str
) -> dict[str, set[str]]:
    return {p: set(v) for p, v in models[model][obj] if p in ("isOn", "isIn", "isNextTo")}


def story(result: DemoResult) -> dict[str, Mapping[str, Mapping[str, KeyFacts]]]:
    return dict(result.story)


def actions(result: DemoResult) -> list[str]:
    assert result.plan is not None, result.no_plan
    return [str(step.action) for step in result.plan.steps]


def outcomes(result: DemoResult) -> list[tuple[str, StepStatus]]:
    assert result.report is not None
    return [(str(o.action), o.status) for o in result.report.outcomes]


@pytest.fixture(scope="module")
def fig1() -> tuple[DemoResult, list[str]]:
    return run("paper-fig1")


@pytest.fixture(scope="module")
def fig2() -> tuple[DemoResult, list[str]]:
    return run("paper-fig2")


@pytest.fixture(scope="module")
def fig5() -> tuple[DemoResult, list[str]]:
    return run("paper-fig5")


def test_fig1_story_shows_patrick_s_false_belief_step_by_step(
    fig1: tuple[DemoResult, list[str]],
) -> None:
    steps = story(fig1[0])
    assert list(steps) == [
        "a_all_present",
        "b_patrick_away",
        "c_patrick_back",
        "d_patrick_looks_behind_grey_box",
    ]
    a, c = steps["a_all_present"], steps["c_patrick_back"]
    assert a["PATRICK"] == a["myself"]
    assert where(c, "myself", "W_BOX") == {"isOn": {"TABLE"}, "isNextTo": {"PINK_TRASHBIN"}}
    assert where(c, "PATRICK", "W_BOX") == {"isOn": {"TABLE"}, "isNextTo": {"GREY_BOX"}}
    d = steps["d_patrick_looks_behind_grey_box"]
    assert ("isLookedAtBy", ("PATRICK",)) in d["PATRICK"]["W_BOX"]


def test_fig1_patrick_looking_for_the_white_box_is_told_where_it_is(
    fig1: tuple[DemoResult, list[str]],
) -> None:
    result, lines = fig1
    assert [(u.to, u.about, u.text) for u in result.utterances] == [
        ("PATRICK", "W_BOX", "The object you are looking for is next to the pink trashbin.")
    ]
    # said right after the step that caused it, before the dialogue
    said = next(i for i, line in enumerate(lines) if "looking for" in line)
    assert lines.index("-- d_patrick_looks_behind_grey_box") < said < lines.index("== dialogue ==")


def test_fig1_dialogue_asks_which_box_then_answers_from_the_robot_s_model(
    fig1: tuple[DemoResult, list[str]],
) -> None:
    replies = [(q.text, r.kind, r.text) for q, r in fig1[0].replies]
    assert replies == [
        ("Where is the box?", ReplyKind.CLARIFY, "Which one? The black one or the white one?"),
        (
            "Where is the white box?",
            ReplyKind.ANSWER,
            "It is on the table, next to the pink trashbin.",
        ),
    ]


def test_fig1_plan_contradicts_patrick_before_he_goes_for_the_white_box(
    fig1: tuple[DemoResult, list[str]],
) -> None:
    result, _ = fig1
    assert actions(result) == [
        "pick(PATRICK, B_BOX)",
        "throw(PATRICK, B_BOX, PINK_TRASHBIN)",
        "contradict(ROBOT, PATRICK, W_BOX)",
        "go_to(PATRICK, W_BOX)",
        "pick(PATRICK, W_BOX)",
        "throw(PATRICK, W_BOX, PINK_TRASHBIN)",
    ]
    assert result.plan is not None
    assert result.plan.causal_links == ((2, 3),)
    assert outcomes(result) == [(a, EXECUTED) for a in actions(result)]
    assert where(result.end, "myself", "W_BOX") == {"isIn": {"PINK_TRASHBIN"}}
    assert result.end["PATRICK"] == result.end["myself"]


def test_fig2_where_is_the_box_means_the_black_one_for_patrick(
    fig2: tuple[DemoResult, list[str]],
) -> None:
    result, _ = fig2
    question, reply = result.replies[0]
    assert question.text == "Where is the box?"
    assert (reply.referent, reply.text) == (
        "B_BOX",
        "It is on the table, next to the pink trashbin.",
    )
    c = story(result)["c_patrick_back"]
    assert ("hasKnownLocation", ("false",)) in c["PATRICK"]["B_BOX"]


def test_fig2_plan_informs_patrick_then_he_takes_the_black_box(
    fig2: tuple[DemoResult, list[str]],
) -> None:
    result, _ = fig2
    assert actions(result)[:3] == [
        "inform(ROBOT, PATRICK, B_BOX)",
        "go_to(PATRICK, B_BOX)",
        "pick(PATRICK, B_BOX)",
    ]
    assert outcomes(result)[0] == ("inform(ROBOT, PATRICK, B_BOX)", EXECUTED)
    assert result.report is not None and result.report.succeeded


def test_fig5_communication_is_skipped_once_patrick_has_seen_the_white_box(
    fig5: tuple[DemoResult, list[str]],
) -> None:
    result, lines = fig5
    assert actions(result) == [
        "pick(PATRICK, B_BOX)",
        "throw(PATRICK, B_BOX, PINK_TRASHBIN)",
        "contradict(ROBOT, PATRICK, W_BOX)",
        "go_to(PATRICK, W_BOX)",
        "pick(PATRICK, W_BOX)",
        "throw(PATRICK, W_BOX, PINK_TRASHBIN)",
    ]
    assert outcomes(result) == [
        ("pick(PATRICK, B_BOX)", EXECUTED),
        ("throw(PATRICK, B_BOX, PINK_TRASHBIN)", EXECUTED),
        ("contradict(ROBOT, PATRICK, W_BOX)", SKIPPED),
        ("go_to(PATRICK, W_BOX)", EXECUTED),
        ("pick(PATRICK, W_BOX)", EXECUTED),
        ("throw(PATRICK, W_BOX, PINK_TRASHBIN)", EXECUTED),
    ]
    assert any("e_patrick_looks_at_w_box" in line for line in lines)
    assert any("[skipped]" in line for line in lines)
    # seeing it was enough: nothing had to be said
    assert result.utterances == ()


def test_without_beliefs_no_communication_is_planned_and_patrick_reaches_behind_the_grey_box() -> (
    None
):
    result, lines = run("paper-fig1", beliefs=False)
    c = story(result)["c_patrick_back"]
    assert c["PATRICK"] == c["myself"]  # Algorithm 1: assumed to know everything
    assert result.utterances == ()
    assert not any("contradict" in a or "inform" in a for a in actions(result))
    assert result.report is not None and not result.report.succeeded
    failed = result.report.with_status(StepStatus.FAILED)
    assert [str(o.action) for o in failed] == ["pick(PATRICK, W_BOX)"]
    assert "GREY_BOX" in failed[0].reason
    assert "did not succeed" in lines
