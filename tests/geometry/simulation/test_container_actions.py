"""Throwing into a container that a frame closed, then opened again (scenario mode follows the
state the frames report): refused while it is closed, taken once it is open."""

from __future__ import annotations

import pytest

from geometry.exceptions import InvalidAction
from geometry.types import ContainerState, Frame
from tests.geometry.simulation.test_actions import PICK, THROW, Story, worker_at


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
