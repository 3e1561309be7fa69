"""``oro demo`` end to end: each paper scenario over a real server on loopback (the demo starts
its own), checking the story's facts per step, the dialogue, the plan action by action (agent,
action, object, the streams' order and links), and what the executive executed, skipped and
replanned; with and without belief management.

The executive runs the streams concurrently: the order of two agents' outcomes is free, so the
tests check each stream's outcomes in order (:func:`per_stream`) and the plan's links."""

from __future__ import annotations

from collections.abc import Mapping

import pytest

from clients.dialogue import ReplyKind
from clients.executive import StepStatus
from demo.run import DemoResult, run_demo
from demo.script import demo_script
from geometry.replay import KeyFacts

EXECUTED, SKIPPED, REPLANNED = StepStatus.EXECUTED, StepStatus.SKIPPED, StepStatus.REPLANNED
ROBOT, PATRICK, TRASH = "ROBOT", "PATRICK", "PINK_TRASHBIN"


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


def per_stream(result: DemoResult, attempt: int = 0) -> dict[str, list[tuple[str, StepStatus]]]:
    """Each agent's outcomes in one plan (0: the first), in the order they came."""
    assert result.report is not None
    out: dict[str, list[tuple[str, StepStatus]]] = {}
    for o in result.report.outcomes:
        if o.attempt == attempt:
            out.setdefault(o.action.agent, []).append((str(o.action), o.status))
    return out


def executed(result: DemoResult) -> dict[str, list[tuple[str, StepStatus]]]:
    """Each stream of the first plan, every step executed."""
    return {a: [(s, EXECUTED) for s in steps] for a, steps in streams(result).items()}


def streams(result: DemoResult) -> dict[str, list[str]]:
    assert result.plan is not None
    return {a: [str(s.action) for s in steps] for a, steps in result.plan.streams.items()}


def links(result: DemoResult) -> list[tuple[str, str]]:
    assert result.plan is not None
    steps = result.plan.steps
    return [(str(steps[a].action), str(steps[b].action)) for a, b in result.plan.causal_links]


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


def test_fig4a_contradiction_first_patrick_on_the_white_box_the_robot_on_the_black(
    fig1: tuple[DemoResult, list[str]],
) -> None:
    result, lines = fig1
    assert actions(result) == [
        "contradict(ROBOT, PATRICK, W_BOX)",
        "go_to(PATRICK, W_BOX)",
        "pick(ROBOT, B_BOX)",
        "pick(PATRICK, W_BOX)",
        "throw(ROBOT, B_BOX, PINK_TRASHBIN)",
        "throw(PATRICK, W_BOX, PINK_TRASHBIN)",
    ]
    assert streams(result) == {
        "ROBOT": [
            "contradict(ROBOT, PATRICK, W_BOX)",
            "pick(ROBOT, B_BOX)",
            "throw(ROBOT, B_BOX, PINK_TRASHBIN)",
        ],
        "PATRICK": [
            "go_to(PATRICK, W_BOX)",
            "pick(PATRICK, W_BOX)",
            "throw(PATRICK, W_BOX, PINK_TRASHBIN)",
        ],
    }
    assert links(result) == [("contradict(ROBOT, PATRICK, W_BOX)", "go_to(PATRICK, W_BOX)")]
    assert per_stream(result) == executed(result)
    # the link held: the contradiction came before anything Patrick did
    assert outcomes(result)[0] == ("contradict(ROBOT, PATRICK, W_BOX)", EXECUTED)
    assert where(result.end, "myself", "W_BOX") == {"isIn": {"PINK_TRASHBIN"}}
    assert where(result.end, "myself", "B_BOX") == {"isIn": {"PINK_TRASHBIN"}}
    assert result.end["PATRICK"] == result.end["myself"]
    # printed beside the figure it reproduces, in the paper's notation
    heading = "== plan: clean_the_table (ROBOT, PATRICK), the paper's Fig. 4(a) =="
    at = lines.index(heading)
    assert lines[at + 2] == "      1. ROBOT    0-1  contradict(ROBOT, PATRICK, W_BOX)"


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


def test_fig4b_plan_informs_patrick_then_he_takes_the_black_box_the_robot_the_white(
    fig2: tuple[DemoResult, list[str]],
) -> None:
    result, _ = fig2
    assert actions(result)[0] == "inform(ROBOT, PATRICK, B_BOX)"
    assert streams(result) == {
        "ROBOT": [
            "inform(ROBOT, PATRICK, B_BOX)",
            "pick(ROBOT, W_BOX)",
            "throw(ROBOT, W_BOX, PINK_TRASHBIN)",
        ],
        # he reaches the black box from where he stands: no walk before the pick
        "PATRICK": ["pick(PATRICK, B_BOX)", "throw(PATRICK, B_BOX, PINK_TRASHBIN)"],
    }
    assert links(result) == [("inform(ROBOT, PATRICK, B_BOX)", "pick(PATRICK, B_BOX)")]
    assert per_stream(result) == executed(result)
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
    assert links(result) == [
        ("throw(PATRICK, B_BOX, PINK_TRASHBIN)", "contradict(ROBOT, PATRICK, W_BOX)"),
        ("contradict(ROBOT, PATRICK, W_BOX)", "go_to(PATRICK, W_BOX)"),
    ]
    assert streams(result)["ROBOT"] == ["contradict(ROBOT, PATRICK, W_BOX)"]
    assert any("d_patrick_sees_w_box" in line for line in lines)
    assert any("[skipped]" in line for line in lines)
    # seeing it was enough: nothing had to be said
    assert result.utterances == ()


def test_a_box_moved_during_the_execution_stops_the_streams_is_replanned_and_said_why() -> None:
    result, lines = run("moved-box")
    assert actions(result)[:3] == [
        "contradict(ROBOT, PATRICK, W_BOX)",
        "go_to(PATRICK, W_BOX)",
        "pick(ROBOT, B_BOX)",
    ]
    reason = "W_BOX moved: it was next to PINK_TRASHBIN, on TABLE, it is next to GREY_BOX, on TABLE"
    stopped = f"stopped: {reason}; replaced by plan 2"
    assert result.report is not None
    first = [o for o in result.report.outcomes if o.attempt == 0]
    # Bob moved it once Patrick got there: Patrick's next step is not tried
    assert per_stream(result)[PATRICK] == [
        ("go_to(PATRICK, W_BOX)", EXECUTED),
        ("pick(PATRICK, W_BOX)", REPLANNED),
        (f"throw(PATRICK, W_BOX, {TRASH})", REPLANNED),
    ]
    # the robot's stream, as far as it got with the black box, then stopped with why
    robot = per_stream(result)[ROBOT]
    assert robot[0] == ("contradict(ROBOT, PATRICK, W_BOX)", EXECUTED)
    done = [a for a, status in robot if status is EXECUTED]
    assert done == streams(result)[ROBOT][: len(done)]
    assert all(status in (EXECUTED, REPLANNED) for _, status in robot)
    assert {o.reason for o in first if o.status is REPLANNED} == {stopped}
    (replan,) = result.report.replans
    assert replan.reason == reason
    # the new plan takes what is left from where things are: both boxes end in the trashbin
    assert per_stream(result, attempt=1) == {
        agent: [(str(step.action), EXECUTED) for step in steps]
        for agent, steps in replan.plan.streams.items()
    }
    assert f"    new plan: {reason}" in lines
    assert "succeeded, after 1 new plan" in lines
    assert where(result.end, "myself", "W_BOX") == {"isIn": {"PINK_TRASHBIN"}}
    assert where(result.end, "myself", "B_BOX") == {"isIn": {"PINK_TRASHBIN"}}
    # nothing was said proactively: after the contradiction he believes the robot's position,
    # and he saw Bob move the box (never told where it was before the move)
    assert result.utterances == ()


def test_without_beliefs_fig1_has_no_contradiction_the_pick_fails_then_a_new_plan_works() -> None:
    result, lines = run("paper-fig1", beliefs=False)
    c = story(result)["c_patrick_back"]
    assert c["PATRICK"] == c["myself"]  # Algorithm 1: assumed to know everything
    assert result.utterances == ()
    assert not any("contradict" in a or "inform" in a for a in actions(result))
    assert result.report is not None and result.report.succeeded
    failed = result.report.with_status(StepStatus.FAILED)
    assert [str(o.action) for o in failed] == ["pick(PATRICK, W_BOX)"]
    assert "not within PATRICK's reach" in failed[0].reason
    assert len(result.report.replans) == 1
    assert "succeeded, after 1 new plan" in lines


def test_without_beliefs_fig2_patrick_never_knows_where_to_reach_and_the_run_gives_up() -> None:
    result, lines = run("paper-fig2", beliefs=False)
    assert result.report is not None and not result.report.succeeded
    failed = result.report.with_status(StepStatus.FAILED)
    # within his reach, but he does not know where to reach for it
    assert {str(o.action) for o in failed} == {"pick(PATRICK, B_BOX)"}
    assert all("PATRICK does not know where B_BOX is" in o.reason for o in failed)
    assert len(result.report.replans) == 3
    assert any(line.startswith("did not succeed: ") for line in lines)


def test_without_beliefs_fig5_plans_no_word_and_succeeds_as_patrick_sees_the_box() -> None:
    result, _ = run("paper-fig5", beliefs=False)
    assert not any("contradict" in a for a in actions(result))
    assert result.report is not None and result.report.succeeded
    assert result.report.replans == ()
