"""What each agent looks at, several agents at once: the nearest candidate in its gaze's cone."""

from __future__ import annotations

import math

import numpy as np

from geometry.settings import Below
from geometry.sight.gaze import nearest_in_cones
from geometry.types import AgentState, Pose

CONE = Below(10.0, 15.0)


def looking(x: float, heading_deg: float) -> AgentState:
    half = math.radians(heading_deg) / 2
    gaze = (0.0, 0.0, math.sin(half), math.cos(half))
    return AgentState(Pose((x, 0.0, 0.9), gaze), Pose((x, 0.0, 1.6), gaze))


IDS = ["FAR_BOX", "NEAR_BOX", "SIDE_BOX"]
CENTRES = np.array([[4.0, 0.0, 1.6], [2.0, 0.0, 1.6], [2.0, 0.45, 1.6]])  # side: ~12.7 degrees


def test_each_agent_looks_at_the_nearest_candidate_in_its_cone() -> None:
    east, west = looking(0.0, 0.0), looking(6.0, 180.0)
    everything = np.ones((2, 3), dtype=bool)
    looked = nearest_in_cones([east, west], IDS, CENTRES, everything, [None, None], CONE)
    assert looked == ["NEAR_BOX", "FAR_BOX"]


def test_only_an_agents_candidates_count() -> None:
    east = looking(0.0, 0.0)
    not_near = np.array([[True, False, True]])
    assert nearest_in_cones([east], IDS, CENTRES, not_near, [None], CONE) == ["FAR_BOX"]
    nothing = np.zeros((1, 3), dtype=bool)
    assert nearest_in_cones([east], IDS, CENTRES, nothing, [None], CONE) == [None]


def test_what_it_looked_at_stays_in_the_looser_cone() -> None:
    east = looking(0.0, 0.0)
    side_only = np.array([[False, False, True]])
    assert nearest_in_cones([east], IDS, CENTRES, side_only, [None], CONE) == [None]
    assert nearest_in_cones([east], IDS, CENTRES, side_only, ["SIDE_BOX"], CONE) == ["SIDE_BOX"]


def test_of_two_at_the_same_distance_the_first_id_in_sorted_order() -> None:
    east = looking(0.0, 0.0)
    ids = ["B_BOX", "A_BOX"]
    same_place = np.array([[3.0, 0.0, 1.6], [3.0, 0.0, 1.6]])
    both = np.ones((1, 2), dtype=bool)
    assert nearest_in_cones([east], ids, same_place, both, [None], CONE) == ["A_BOX"]
