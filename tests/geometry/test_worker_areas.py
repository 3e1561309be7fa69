"""Areas: an agent present in another room does not notice what happens in the robot's."""

from __future__ import annotations

from geometry.sinks import MemorySink
from geometry.transforms import look_at
from geometry.types import (
    AgentSpec,
    AgentState,
    Area,
    BoxShape,
    Entity,
    Frame,
    Pose,
    Scene,
)
from geometry.worker import Worker, area_of
from tests.geometry.texts import texts

KITCHEN = Area("KITCHEN", (-3.0, -3.0, 0.0), (3.0, 3.0, 3.0))
LIVING_ROOM = Area("LIVING_ROOM", (3.0, -3.0, 0.0), (9.0, 3.0, 3.0))
TABLE_POSE = Pose((0.0, 0.0, 0.375))
AT_A, AT_B = Pose((0.3, 0.0, 0.81)), Pose((-0.3, 0.0, 0.81))

SCENE = Scene(
    entities={
        "TABLE": Entity("TABLE", "Table", BoxShape((1.6, 0.8, 0.75)), movable=False),
        "W_BOX": Entity("W_BOX", "Box", BoxShape((0.12, 0.12, 0.12)), movable=True),
    },
    agents={"ROBOT": AgentSpec("ROBOT", "Robot"), "PATRICK": AgentSpec("PATRICK", "Human")},
    robot="ROBOT",
    areas={"KITCHEN": KITCHEN, "LIVING_ROOM": LIVING_ROOM},
)


def person(x: float, y: float, eye: float = 1.6) -> AgentState:
    eyes = (x, y, eye)
    return AgentState(body=Pose((x, y, 0.875)), head=Pose(eyes, look_at(eyes, (0.0, 0.0, 0.8))))


def test_a_point_is_in_the_area_that_holds_it() -> None:
    assert area_of((0.0, 0.0, 1.0), SCENE) == "KITCHEN"
    assert area_of((5.0, 0.0, 1.0), SCENE) == "LIVING_ROOM"
    assert area_of((20.0, 0.0, 1.0), SCENE) is None


def test_an_agent_in_another_room_keeps_its_belief_while_the_box_moves() -> None:
    sink = MemorySink()
    worker = Worker(SCENE, sink)
    robot = person(0.0, 1.4, eye=1.2)
    worker.process(
        Frame(
            0.0,
            objects={"TABLE": TABLE_POSE, "W_BOX": AT_A},
            agents={"ROBOT": robot, "PATRICK": person(0.0, -1.4)},
        )
    )
    worker.process(Frame(1.0))
    assert "W_BOX isOn TABLE" in texts(sink.models["PATRICK"])
    # Patrick walks to the living room: still present, but elsewhere
    worker.process(Frame(2.0, agents={"PATRICK": person(6.0, 0.0)}))
    pushes_before = len(sink.pushes)
    worker.process(Frame(3.0, objects={"W_BOX": AT_B}))

    assert all("PATRICK" not in push for push in sink.pushes[pushes_before:])
    belief = worker.beliefs.agents["PATRICK"].objects["W_BOX"]
    assert belief.distinct_position == AT_A  # he still believes it where he last saw it
    assert worker.beliefs.agents["ROBOT"].objects["W_BOX"].position_known
