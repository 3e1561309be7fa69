"""Replaying a scenario into a sink, and the readable summary of each model."""

from __future__ import annotations

from contracts.facts import SceneStatement
from geometry.beliefs import Algorithm
from geometry.replay import key_facts, replay, summary
from geometry.scenario.loader import Step, paper_scenario
from geometry.sinks import MemorySink
from geometry.worker import MYSELF, Worker
from tests.geometry.texts import fact


def test_replay_calls_on_step_after_each_step_with_its_frames_processed() -> None:
    scenario = paper_scenario("paper-fig1")
    seen: list[tuple[str, float | None]] = []

    def on_step(step: Step, worker: Worker) -> None:
        seen.append((step.name, None if worker.world is None else worker.world.time))

    sink = MemorySink()
    worker = replay(scenario, sink, on_step=on_step)

    assert [name for name, _ in seen] == [step.name for step in scenario.steps]
    assert [time for _, time in seen] == [step.frames[-1].time for step in scenario.steps]
    assert {model: set(facts) for model, facts in worker.facts.items()} == sink.models


def test_replay_with_the_simple_algorithm_shares_the_robots_beliefs() -> None:
    worker = replay(paper_scenario("paper-fig1"), MemorySink(), algorithm=Algorithm.SIMPLE)
    assert worker.algorithm is Algorithm.SIMPLE
    assert worker.facts["PATRICK"] == worker.facts[MYSELF]


def test_key_facts_turn_symmetric_and_looks_at_statements_round() -> None:
    facts = [
        "GREY_BOX isNextTo W_BOX",
        "PATRICK looksAt W_BOX",
        "W_BOX isOn TABLE",
        "W_BOX isVisibleBy ROBOT",
        "W_BOX isVisibleBy BOB",
        "W_BOX isInFrontOf PATRICK",
        "B_BOX hasKnownLocation false",
        "W_BOX rdf:type Box",
    ]
    given = [SceneStatement(f) if "rdf:type" in f else fact(f) for f in facts]
    assert key_facts(given, ["W_BOX", "B_BOX", "CUP"]) == {
        "W_BOX": (
            ("isOn", ("TABLE",)),
            ("isNextTo", ("GREY_BOX",)),
            ("isVisibleBy", ("BOB", "ROBOT")),
            ("isLookedAtBy", ("PATRICK",)),
        ),
        "B_BOX": (("hasKnownLocation", ("false",)),),
        "CUP": (),
    }


def test_the_summary_shows_patricks_false_belief_beside_the_robots_model() -> None:
    scenario = paper_scenario("paper-fig1")
    summaries: dict[str, list[str]] = {}
    replay(
        scenario, MemorySink(), on_step=lambda step, w: summaries.update({step.name: summary(w)})
    )

    assert summaries["a_all_present"][2:] == ["PATRICK  same as myself", "BOB      same as myself"]
    away = summaries["b_patrick_away"]
    assert "PATRICK  (away: the model as it was when PATRICK left)" in away
    back = "\n".join(summaries["c_patrick_back"])
    assert "myself   W_BOX  isOn TABLE; isNextTo PINK_TRASHBIN;" in back
    assert "PATRICK  W_BOX  isOn TABLE; isNextTo GREY_BOX;" in back
