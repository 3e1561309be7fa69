"""The executive's checks over hand-made belief snapshots: preconditions, the communication a
human needs now, and a box moved under the plan."""

from __future__ import annotations

from clients.beliefs import Knowledge
from clients.executive.checks import describe, moved, needed_communication, precondition
from clients.planner import Action, ActionKind
from tests.clients.planner.beliefs import BIN, PATRICK, ROBOT, snapshot

PICK = Action(ActionKind.PICK, PATRICK, "W_BOX")
THROW = Action(ActionKind.THROW, PATRICK, "W_BOX", BIN)


def test_a_pick_needs_free_hands_the_box_on_the_table_and_within_reach() -> None:
    reached = snapshot(("W_BOX", "B_BOX"), reaches={PATRICK: {"W_BOX"}})
    far = snapshot(("W_BOX",))

    assert precondition(reached, PICK, {}, BIN) is None
    assert precondition(reached, PICK, {PATRICK: "B_BOX"}, BIN) == "PATRICK already holds B_BOX"
    assert precondition(reached, PICK, {ROBOT: "W_BOX"}, BIN) == "W_BOX is in ROBOT's hand"
    assert precondition(far, PICK, {}, BIN) == (
        "W_BOX is not within PATRICK's reach: the robot's model has no W_BOX isReachableBy PATRICK"
    )


def test_a_throw_needs_the_box_in_hand() -> None:
    beliefs = snapshot(("W_BOX",))

    assert precondition(beliefs, THROW, {PATRICK: "W_BOX"}, BIN) is None
    assert precondition(beliefs, THROW, {}, BIN) == "PATRICK does not hold W_BOX (empty-handed)"


def test_the_communication_a_human_needs_now() -> None:
    beliefs = snapshot(
        ("B_BOX", "W_BOX"),
        knows={PATRICK: {"B_BOX": Knowledge.UNKNOWN, "W_BOX": Knowledge.DISTINCT}},
    )

    assert str(needed_communication(beliefs, Action(ActionKind.GO_TO, PATRICK, "B_BOX"))) == (
        "inform(ROBOT, PATRICK, B_BOX)"
    )
    assert str(needed_communication(beliefs, PICK)) == "contradict(ROBOT, PATRICK, W_BOX)"
    assert needed_communication(beliefs, THROW) is None
    assert needed_communication(beliefs, Action(ActionKind.PICK, ROBOT, "W_BOX")) is None


def test_a_box_whose_place_changed_in_the_robot_s_model_is_named_with_both_places() -> None:
    before = snapshot(("W_BOX",))
    after = snapshot(("W_BOX",), knows={PATRICK: {"W_BOX": Knowledge.DISTINCT}})

    assert moved(before, before, ["W_BOX"]) is None
    assert describe(before.location("W_BOX")) == f"next to {BIN}, on TABLE"
    assert describe(frozenset()) == "nowhere known"
    # the robot's model lost the box: it moved to nowhere known
    lost = snapshot(("W_BOX",), knows={PATRICK: {"W_BOX": Knowledge.ROBOT_UNKNOWN}})
    assert moved(before, lost, ["W_BOX"]) == (
        f"W_BOX moved: it was next to {BIN}, on TABLE, it is nowhere known"
    )
    assert moved(before, after, ["W_BOX"]) is None  # Patrick's belief is not the world
