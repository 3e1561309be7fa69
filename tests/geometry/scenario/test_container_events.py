"""Scenario files that open and close containers: the ``opens`` / ``closes`` events, a raw
frame's ``containers``, and every refusal naming its file, line and field."""

from __future__ import annotations

import textwrap
from pathlib import Path

import pytest

from geometry.types import ContainerState
from tests.geometry.scenario.test_loader import BASE, fails, load_text

WITH_BIN = BASE.replace(
    "agents:\n",
    "  - id: BIN\n"
    "    class: Trashbin\n"
    "    shape: {box: [0.3, 0.3, 0.3]}\n"
    "    pose: {on: TABLE, at: [0.5, 0.0]}\n"
    "    container: open\n"
    "agents:\n",
    1,
)


def story(steps: str) -> str:
    return WITH_BIN + textwrap.indent(textwrap.dedent(steps), "  ")


def test_events_and_raw_frames_open_and_close_containers(tmp_path: Path) -> None:
    text = story(
        """\
        - name: closed
          event: PATRICK closes BIN
        - name: opened
          events:
            - ROBOT opens BIN
        - name: raw
          frame: {containers: {BIN: closed}}
        """
    )
    scenario = load_text(tmp_path, text)
    assert scenario.worlds["start"].containers == {}
    assert scenario.worlds["closed"].containers == {"BIN": ContainerState.CLOSED}
    assert scenario.worlds["opened"].containers == {"BIN": ContainerState.OPEN}
    assert scenario.worlds["raw"].containers == {"BIN": ContainerState.CLOSED}
    (frame,) = scenario.steps[1].frames
    assert frame.containers == {"BIN": ContainerState.CLOSED}
    assert not frame.objects and not frame.agents


@pytest.mark.parametrize(
    ("steps", "marker", "field", "reason"),
    [
        (
            "- name: x\n  event: PATRICK opens BIN\n",
            "opens BIN",
            "steps[1].event",
            "BIN is already open",
        ),
        (
            "- name: x\n  event: PATRICK closes W_BOX\n",
            "closes W_BOX",
            "steps[1].event",
            "W_BOX is not a container",
        ),
        (
            "- name: x\n  event: PATRICK closes G_BIN\n",
            "closes G_BIN",
            "steps[1].event",
            "G_BIN",
        ),
        (
            "- name: x\n  event: PATRICK closes\n",
            "PATRICK closes",
            "steps[1].event",
            "expected 'AGENT closes CONTAINER'",
        ),
        (
            "- name: x\n  events: [PATRICK leaves, PATRICK closes BIN]\n",
            "PATRICK leaves",
            "steps[1].events[1]",
            "PATRICK is away",
        ),
        (
            "- name: x\n  frame:\n    containers: {W_BOX: open}\n",
            "W_BOX: open",
            "steps[1].frame.containers.W_BOX",
            "W_BOX is not a container",
        ),
        (
            "- name: x\n  frame:\n    containers: {BIN: ajar}\n",
            "BIN: ajar",
            "steps[1].frame.containers.BIN",
            "expected open or closed, got 'ajar'",
        ),
    ],
    ids=[
        "already open",
        "not a container",
        "unknown",
        "nothing to close",
        "away",
        "raw: not a container",
        "raw: bad state",
    ],
)
def test_a_bad_opening_names_its_line_and_field(
    tmp_path: Path, steps: str, marker: str, field: str, reason: str
) -> None:
    fails(tmp_path, story(steps), marker, field, reason)
