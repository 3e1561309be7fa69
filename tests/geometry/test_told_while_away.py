"""An agent told where an object is while he is away: his model's facts about it follow at once
(pushed to the sink), the rest of his model stays as he left it, and his return changes nothing
the tell did not already say (Fig. 1: Bob moved the white box next to the trashbin while
Patrick was away)."""

from __future__ import annotations

from geometry.scenario.loader import paper_scenario
from geometry.sinks import MemorySink
from geometry.worker import Worker
from tests.geometry.texts import texts

FIG1 = paper_scenario("paper-fig1")


def worker_until(step: str) -> tuple[Worker, MemorySink]:
    sink = MemorySink()
    worker = Worker(FIG1.scene, sink)
    for each in FIG1.steps:
        for frame in each.frames:
            worker.process(frame)
        if each.name == step:
            return worker, sink
    raise AssertionError(step)


def model(worker: Worker, name: str) -> set[str]:
    return set(texts(worker.facts[name]))


def test_told_while_away_his_model_says_where_the_object_now_is() -> None:
    worker, sink = worker_until("b_patrick_away")
    assert worker.world is not None and not worker.world.agents["PATRICK"].present
    before = model(worker, "PATRICK")
    assert "GREY_BOX isNextTo W_BOX" in before  # where he saw it last
    assert "B_BOX isVisibleBy PATRICK" in before

    result = worker.tell("PATRICK", "W_BOX", private=True)

    after = model(worker, "PATRICK")
    assert "GREY_BOX isNextTo W_BOX" not in after
    assert "PINK_TRASHBIN isNextTo W_BOX" in after  # where the robot sees it
    assert after - before == {f for f in after if "W_BOX" in f.split()} - before
    # what does not name the white box stays as he left it
    assert {f for f in before if "W_BOX" not in f.split()} <= after
    assert "PINK_TRASHBIN isNextTo W_BOX" in texts(result.changes["PATRICK"].added)
    held = set(texts(sink.held(["PATRICK"])["PATRICK"]))  # what the sink got: the same
    assert "PINK_TRASHBIN isNextTo W_BOX" in held and "GREY_BOX isNextTo W_BOX" not in held


def location(worker: Worker, name: str) -> set[str]:
    """Where ``name``'s model places the white box: its ``isOn`` / ``isNextTo`` facts."""
    return {
        f
        for f in model(worker, name)
        if "W_BOX" in f.split() and f.split()[1] in ("isOn", "isIn", "isNextTo")
    }


def test_his_return_then_brings_nothing_about_the_object_he_was_told_of() -> None:
    told, _ = worker_until("b_patrick_away")
    told.tell("PATRICK", "W_BOX", private=True)
    untold, _ = worker_until("b_patrick_away")
    assert location(told, "PATRICK") == location(told, "myself")
    (back,) = [s for s in FIG1.steps if s.name == "c_patrick_back"]
    for frame in back.frames:
        result = told.process(frame)
        untold.process(frame)
        change = result.changes.get("PATRICK")
        added = set() if change is None else set(texts(change.added | change.removed))
        assert not {f for f in added if "W_BOX" in f.split() and "isNextTo" in f}
    assert location(told, "PATRICK") == location(told, "myself")
    assert "GREY_BOX isNextTo W_BOX" in location(untold, "PATRICK")  # untold: his false belief
