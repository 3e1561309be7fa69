"""The activity log's client against the real app in-process: what it posts is what the server
keeps, a text longer than one entry may hold arrives as several entries that join back into it,
and more entries than one post may hold go in several posts, in order."""

from __future__ import annotations

from collections.abc import Iterator

import pytest
from fastapi.testclient import TestClient
from hypothesis import given
from hypothesis import strategies as st

from clients.activity import ActivityClient, ActivityEntry, text_pieces
from contracts.limits import ACTIVITY_ENTRIES_PER_POST, ACTIVITY_TEXT_CHARS
from tests.api.conftest import AppTransport


@pytest.fixture
def log(client: TestClient) -> Iterator[ActivityClient]:
    with ActivityClient(transport=AppTransport(client)) as activity:
        yield activity


def test_an_entry_posted_is_kept_with_its_number(log: ActivityClient) -> None:
    kept = log.post(ActivityEntry("said", "Where is the white box?", who="BOB", to="ROBOT"))
    assert [(e.number, e.kind, e.text, e.who, e.to) for e in kept] == [
        (1, "said", "Where is the white box?", "BOB", "ROBOT")
    ]
    assert log.read() == kept


def test_a_plan_longer_than_one_entry_is_kept_as_pieces_cut_between_lines(
    log: ActivityClient,
) -> None:
    lines = [f"{i:03d} ROBOT picks B_BOX from TABLE, puts it in PINK_TRASHBIN" for i in range(200)]
    plan = "\n".join(lines)
    assert len(plan) > ACTIVITY_TEXT_CHARS
    kept = log.post(ActivityEntry("plan", plan))
    assert len(kept) > 1
    assert all(e.kind == "plan" and len(e.text) <= ACTIVITY_TEXT_CHARS for e in kept)
    assert "".join(e.text for e in kept) == plan
    # every piece but the last ends a line: no step is cut in two
    assert all(e.text.endswith("\n") for e in kept[:-1])


def test_more_entries_than_one_post_holds_are_kept_in_order(log: ActivityClient) -> None:
    entries = [ActivityEntry("step", f"step {i}", who="ROBOT") for i in range(250)]
    kept = log.post(*entries)
    assert [e.text for e in kept] == [e.text for e in entries]
    assert [e.number for e in log.read()] == list(range(1, 251))
    assert len(entries) > 2 * ACTIVITY_ENTRIES_PER_POST


@given(st.text(alphabet="ab\n", max_size=60), st.integers(min_value=1, max_value=12))
def test_text_pieces_join_back_and_none_is_too_long(text: str, longest: int) -> None:
    pieces = text_pieces(text, longest)
    assert "".join(pieces) == text
    assert all(len(piece) <= longest for piece in pieces)
    assert all(pieces[:-1])
    if len(text) <= longest:
        assert pieces == [text]
