"""``oro worker --belief-depth``: the chains of beliefs it writes into the server."""

from __future__ import annotations

import os
from collections.abc import Iterator

import pytest

from clients import KnowledgeClient
from geometry.scenario.loader import SCENARIOS_DIR
from oro_server.cli import main
from oro_server.kb import KnowledgeBase
from oro_server.settings import CoreSettings
from tests.geometry.conftest import LiveServer

FIG1 = str(SCENARIOS_DIR / "paper-fig1.yaml")


@pytest.fixture(autouse=True)
def no_oro_environment(monkeypatch: pytest.MonkeyPatch) -> None:
    for key in list(os.environ):
        if key.startswith("ORO_"):
            monkeypatch.delenv(key)


def test_the_default_depth_writes_each_pairs_chain(live_server: LiveServer) -> None:
    assert main(["worker", "--scenario", FIG1, "--kb", live_server.url]) == 0
    with KnowledgeClient(live_server.url) as kb:
        assert set(kb.models()) == {
            "myself",
            "BOB",
            "PATRICK",
            "BOB~PATRICK",
            "BOB~ROBOT",
            "PATRICK~BOB",
            "PATRICK~ROBOT",
        }
        # Bob saw Patrick leave: he believes Patrick believes the white box is by the grey box
        assert kb.model("BOB~PATRICK").check(["W_BOX isNextTo GREY_BOX"])
        assert kb.model("PATRICK~BOB").check(["W_BOX isNextTo GREY_BOX"])
        assert kb.check(["W_BOX isNextTo PINK_TRASHBIN"])


def test_depth_one_writes_no_chain(
    live_server: LiveServer, monkeypatch: pytest.MonkeyPatch
) -> None:
    monkeypatch.setenv("ORO_BELIEF_DEPTH", "1")
    assert main(["worker", "--scenario", FIG1, "--kb", live_server.url]) == 0
    with KnowledgeClient(live_server.url) as kb:
        assert set(kb.models()) == {"myself", "BOB", "PATRICK"}


class TestAServerOfDepthOne:
    @pytest.fixture
    def server_kb(self) -> Iterator[KnowledgeBase]:
        with KnowledgeBase(CoreSettings(belief_depth=1)) as kb:
            yield kb

    def test_a_deeper_worker_is_refused_naming_the_chain(
        self, live_server: LiveServer, capsys: pytest.CaptureFixture[str]
    ) -> None:
        assert main(["worker", "--scenario", FIG1, "--kb", live_server.url]) == 1
        err = capsys.readouterr().err
        assert "1 deep at most" in err and "~" in err  # the chain the server refused
        assert (
            main(["worker", "--scenario", FIG1, "--kb", live_server.url, "--belief-depth", "1"])
            == 0
        )


def test_a_bad_depth_names_the_flag_and_the_variable(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["worker", "--scenario", FIG1, "--belief-depth", "0"]) == 2
    assert "--belief-depth or ORO_BELIEF_DEPTH" in capsys.readouterr().err
