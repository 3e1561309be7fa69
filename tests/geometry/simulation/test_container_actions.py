"""Throwing into a container that a frame closed, then opened again (scenario mode follows the
state the frames report): refused while it is closed, taken once it is open."""

from __future__ import annotations

import pytest

from geometry.beliefs import Algorithm
from geometry.exceptions import InvalidAction
from geometry.simulation.scenario_mode import Simulation
from geometry.sinks import MemorySink
from geometry.types import ContainerState, Frame
from geometry.worker import Worker
from tests.geometry.simulation.test_actions import FIG1, PICK, SCENE, THROW, Story, worker_at


def test_a_container_closed_by_a_frame_takes_nothing_until_it_is_opened() -> None:
    story = Story(worker_at("c_patrick_back"))
    story.act("PATRICK", PICK, "B_BOX")
    world = story.worker.world
    assert world is not None
    closing = Frame(time=world.time + 1, containers={"PINK_TRASHBIN": ContainerState.CLOSED})
    story.worker.process(closing)
    with pytest.raises(InvalidAction, match="PINK_TRASHBIN is closed") as refused:
        story.plan("PATRICK", THROW, "B_BOX", "PINK_TRASHBIN")
    assert refused.value.field == "target"
    opening = Frame(time=world.time + 2, containers={"PINK_TRASHBIN": ContainerState.OPEN})
    story.worker.process(opening)
    story.act("PATRICK", THROW, "B_BOX", "PINK_TRASHBIN")
    assert "B_BOX isIn PINK_TRASHBIN" in story.facts("myself")


def test_a_shadow_started_from_a_worker_with_a_history_sees_its_containers_as_it_does() -> None:
    """A worker on Algorithm 1 handed over after a frame closed the trashbin: its Algorithm 2
    shadow starts from that world, the bin closed too."""
    worker = Worker(SCENE, MemorySink(), algorithm=Algorithm.SIMPLE)
    for frame in FIG1.frames():
        worker.process(frame)
    assert worker.world is not None
    closing = {"PINK_TRASHBIN": ContainerState.CLOSED}
    worker.process(Frame(time=worker.world.time + 1, containers=closing))
    shadow = Simulation.of(worker).shadow
    assert shadow is not None and shadow.world is not None
    assert shadow.world.containers == closing
