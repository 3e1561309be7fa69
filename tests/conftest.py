"""Shared fixtures: a hand-moved clock and an in-memory knowledge base that uses it."""

from __future__ import annotations

import os
from collections.abc import Iterator
from pathlib import Path

import pytest

from oro_server.clock import FakeClock
from oro_server.kb import KnowledgeBase
from oro_server.settings import CoreSettings

# Every app the suite builds from the environment's settings serves no ORO socket (its default
# port, 6969, is one an `oro serve` on this machine may hold): a test that wants one asks for a
# free port (`create_app(..., free_oro_port=True)`); the suite's `oro serve` subprocesses, which
# drop ORO_* variables, pass `--oro-port 0`.
os.environ.setdefault("ORO_ORO_PORT", "0")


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
