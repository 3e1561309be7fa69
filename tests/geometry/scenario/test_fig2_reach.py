"""Why Patrick's reach in ``paper-fig2.yaml`` is 1.45 m, not a person's default 0.75 m: its
header's claim, checked with plain geometry over the scene's own furniture.

Fig. 4(b) needs the black box hidden from Patrick behind the pink trashbin *and* within his
reach (once informed he picks it up, no walk between); Fig. 2 needs the white box hidden from
him behind the grey box. The segment test is the sight-line tests' (``test_loader.py``): a place
is hidden by X when the segment from his eyes to each of the box's nine sample points crosses X
made 2 cm smaller. With the table, the grey box and the trashbin where Fig. 1 has them:

- from where Patrick stands, every hidden place next to the trashbin is beyond the default
  reach;
- from every standing place around the table (on a 5 cm grid), a hidden place next to the
  trashbin within the default reach and a place hidden by the grey box never go together.
"""

from __future__ import annotations

from typing import Final

import numpy as np
from numpy.typing import NDArray

from geometry.scenario.loader import Scenario, paper_scenario
from geometry.settings import GeometrySettings
from geometry.types import BoxShape

MARGIN: Final = 0.02
#: the places tried for the box's centre on the table, metres apart
PLACE_STEP: Final = 0.02
#: the standing places tried around the table, metres apart
STAND_STEP: Final = 0.05
#: a person's body centre stays this far off the table's edges (the default body: 0.4 x 0.5 m)
BODY_CLEARANCE: Final = 0.25
#: how far past that the standing places go
STAND_BAND: Final = 0.45
#: the eyes: this far ahead of the body centre (towards the trashbin), this high
EYE_AHEAD: Final = 0.1
EYE_HEIGHT: Final = 1.6

Array = NDArray[np.float64]


def footprint(scenario: Scenario, ident: str, step: str) -> tuple[Array, Array]:
    shape = scenario.scene.entities[ident].shape
    assert isinstance(shape, BoxShape)
    centre = np.array(scenario.worlds[step].objects[ident].position, dtype=np.float64)
    half = np.array(shape.size, dtype=np.float64) / 2.0
    return centre - half, centre + half


def crosses(eye: Array, points: Array, low: Array, high: Array) -> NDArray[np.bool_]:
    """Per point, whether the segment from ``eye`` to it meets the box (the slab method)."""
    d = points - eye
    with np.errstate(divide="ignore", invalid="ignore"):
        a, b = (low - eye) / d, (high - eye) / d
    lo_t, hi_t = np.minimum(a, b), np.maximum(a, b)
    flat = np.abs(d) < 1e-12
    inside = (eye >= low) & (eye <= high)
    lo_t = np.where(flat, np.where(inside, -np.inf, np.inf), lo_t)
    hi_t = np.where(flat, np.where(inside, np.inf, -np.inf), hi_t)
    t0 = np.maximum(lo_t.max(axis=-1), 0.0)
    t1 = np.minimum(hi_t.min(axis=-1), 1.0)
    met: NDArray[np.bool_] = np.asarray(t0 <= t1)
    return met


class Fig2:
    def __init__(self) -> None:
        scenario = paper_scenario("paper-fig2")
        step = "c_patrick_back"
        self.table = footprint(scenario, "TABLE", step)
        self.grey = footprint(scenario, "GREY_BOX", step)
        self.trash = footprint(scenario, "PINK_TRASHBIN", step)
        shape = scenario.scene.entities["B_BOX"].shape
        assert isinstance(shape, BoxShape)
        self.size = float(shape.size[0])
        patrick = scenario.worlds[step].agents["PATRICK"]
        self.patrick = np.array(patrick.body.position[:2], dtype=np.float64)
        self.patrick_eye = np.array(patrick.head.position, dtype=np.float64)
        settings = GeometrySettings()
        self.reach = settings.human_reach_m.enter
        self.next_to = settings.next_to_cap_m.enter
        top = float(self.table[1][2])
        (x0, y0, _), (x1, y1, _) = self.table
        half = self.size / 2.0
        xs = np.arange(x0 + half, x1 - half + 1e-9, PLACE_STEP)
        ys = np.arange(y0 + half, y1 - half + 1e-9, PLACE_STEP)
        grid = np.array([(x, y) for x in xs for y in ys], dtype=np.float64)
        # nine sample points per place: the box's corners 1 cm inside, and its centre
        h = half - 0.01
        offsets = [(sx * h, sy * h, sz * h) for sx in (-1, 1) for sy in (-1, 1) for sz in (-1, 1)]
        offsets.append((0.0, 0.0, 0.0))
        centres = np.column_stack([grid, np.full(len(grid), top + half)])
        self.places = grid
        self.points = centres[:, None, :] + np.array(offsets)[None, :, :]  # (places, 9, 3)
        keep = ~self._overlaps(self.grey) & ~self._overlaps(self.trash)
        self.places, self.points = self.places[keep], self.points[keep]
        self.by_trash = self._gap(self.trash) <= self.next_to

    def _gap(self, box: tuple[Array, Array]) -> Array:
        half = self.size / 2.0
        low, high = box[0][:2], box[1][:2]
        d = np.maximum(0.0, np.maximum(low - (self.places + half), (self.places - half) - high))
        return np.hypot(d[:, 0], d[:, 1])

    def _overlaps(self, box: tuple[Array, Array]) -> NDArray[np.bool_]:
        half = self.size / 2.0
        low, high = box[0][:2], box[1][:2]
        apart = (self.places + half <= low) | (self.places - half >= high)
        overlapping: NDArray[np.bool_] = ~np.asarray(apart.any(axis=1))
        return overlapping

    def hidden_by(self, eye: Array, box: tuple[Array, Array]) -> NDArray[np.bool_]:
        """Per place, whether every sample point's segment crosses ``box`` 2 cm smaller."""
        low, high = box[0] + MARGIN, box[1] - MARGIN
        hidden: NDArray[np.bool_] = np.asarray(crosses(eye, self.points, low, high).all(axis=1))
        return hidden

    def reach_of(self, body: Array) -> Array:
        """Per place, the distance from ``body`` (xy) to the box's closest point."""
        half = self.size / 2.0
        d = np.maximum(0.0, np.abs(self.places - body) - half)
        return np.hypot(d[:, 0], d[:, 1])

    def eye_at(self, body: Array) -> Array:
        towards = (self.trash[0][:2] + self.trash[1][:2]) / 2.0 - body
        ahead = body + EYE_AHEAD * towards / np.linalg.norm(towards)
        return np.array([ahead[0], ahead[1], EYE_HEIGHT])

    def standing_places(self) -> list[Array]:
        (x0, y0, _), (x1, y1, _) = self.table
        c, band = BODY_CLEARANCE, BODY_CLEARANCE + STAND_BAND
        out = []
        for x in np.arange(x0 - band, x1 + band + 1e-9, STAND_STEP):
            for y in np.arange(y0 - band, y1 + band + 1e-9, STAND_STEP):
                off_table = x <= x0 - c or x >= x1 + c or y <= y0 - c or y >= y1 + c
                if off_table:
                    out.append(np.array([x, y]))
        return out


def test_every_place_hidden_behind_the_trashbin_is_out_of_patrick_s_default_reach() -> None:
    fig2 = Fig2()
    hidden = fig2.hidden_by(fig2.patrick_eye, fig2.trash) & fig2.by_trash
    assert hidden.any(), "nowhere next to the trashbin is hidden from him"
    nearest = float(fig2.reach_of(fig2.patrick)[hidden].min())
    # the header's figures: beyond the default reach, within his 1.45 m
    assert fig2.reach < 1.1 < nearest < 1.45


def test_nowhere_to_stand_hides_the_black_box_in_reach_and_the_white_behind_the_grey() -> None:
    fig2 = Fig2()
    reaching = []  # where a hidden place next to the trashbin is within the default reach
    for body in fig2.standing_places():
        eye = fig2.eye_at(body)
        near = (fig2.reach_of(body) <= fig2.reach) & fig2.by_trash
        if not near.any() or not (fig2.hidden_by(eye, fig2.trash) & near).any():
            continue
        reaching.append(body)
        assert not fig2.hidden_by(eye, fig2.grey).any(), f"standing at {body}"
    # there are such places (behind the table, or at its far end), and Patrick's is not one
    assert reaching
    assert all(np.linalg.norm(body - fig2.patrick) > 0.5 for body in reaching)
