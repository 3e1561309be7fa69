"""Shared fixtures: a hand-moved clock and an in-memory knowledge base that uses it."""

from __future__ import annotations

from collections.abc import Iterator
from pathlib import Path

import pytest

from oro_server.clock import FakeClock
from oro_server.kb import KnowledgeBase
from oro_server.settings import CoreSettings


@pytest.fixture
def clock() -> FakeClock:
    """A clock that only moves when the test calls ``clock.advance(seconds)``."""
    return FakeClock()


@pytest.fixture
def kb(clock: FakeClock) -> Iterator[KnowledgeBase]:
    """An in-memory knowledge base (default store, common-sense ontology) on ``clock``."""
    with KnowledgeBase(CoreSettings(), clock=clock) as knowledge:
        yield knowledge


@pytest.fixture
def data_dir(tmp_path: Path) -> Path:
    """A not-yet-existing directory for a durable store."""
    return tmp_path / "data"
