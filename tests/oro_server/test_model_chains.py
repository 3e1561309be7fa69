"""Models of chains of agents in the core: made, listed, named, refused with the chain named."""

from __future__ import annotations

from collections.abc import Iterator
from pathlib import Path

import pytest

from oro_server.exceptions import InvalidModelName, UnknownModel
from oro_server.kb import KnowledgeBase
from oro_server.namespaces import short_name
from oro_server.settings import CoreSettings


@pytest.fixture
def kb() -> Iterator[KnowledgeBase]:
    base = KnowledgeBase(CoreSettings(data_dir=None, belief_depth=3))
    base.add(["PATRICK rdf:type Human", "BOB rdf:type Human"])
    yield base
    base.close()


def test_a_chain_is_a_model_whose_myself_is_its_last_agent(kb: KnowledgeBase) -> None:
    kb.create_model("PATRICK~BOB")
    kb.add(["W_BOX isOn TABLE"], models="PATRICK~BOB")

    assert kb.chains()["PATRICK~BOB"] == ("PATRICK", "BOB")
    assert kb.chains()["myself"] == () and kb.chains()["PATRICK"] == ("PATRICK",)
    assert kb.check(["myself owl:sameAs BOB"], model="PATRICK~BOB")
    assert kb.check(["W_BOX isOn TABLE"], model="PATRICK~BOB")
    assert not kb.check(["W_BOX isOn TABLE"], model="PATRICK")


def test_a_chain_may_name_the_robot_by_its_id(kb: KnowledgeBase) -> None:
    kb.create_model("PATRICK~ROBOT")
    kb.create_model("PATRICK~ROBOT~BOB")

    assert [short_name(r["x"]) for r in kb.find(["myself owl:sameAs ?x"], model="PATRICK~ROBOT")]
    assert kb.chains()["PATRICK~ROBOT~BOB"] == ("PATRICK", "ROBOT", "BOB")


@pytest.mark.parametrize(
    ("name", "reason"),
    [
        ("PATRICK~BOB~PATRICK~BOB", "4 agents deep, and chains go 3 deep at most"),
        ("PATRICK~PATRICK", "'PATRICK' twice in a row"),
        ("ROBOT~PATRICK", "starts with the robot"),
        ("PATRICK~myself", "names 'myself'"),
        ("PATRICK~", "its agent 2 ('') is no name"),
        ("PATRICK~B%B", "its agent 2 ('B%B') is no name"),
    ],
)
def test_a_chain_the_settings_do_not_allow_is_refused_naming_it(
    kb: KnowledgeBase, name: str, reason: str
) -> None:
    with pytest.raises(InvalidModelName) as refused:
        kb.create_model(name)
    assert name in str(refused.value) and reason in str(refused.value)
    with pytest.raises(InvalidModelName):
        kb.find(["?x ?p ?o"], model=name)
    assert name not in kb.models()


def test_a_chain_naming_an_agent_with_no_model_is_not_found(kb: KnowledgeBase) -> None:
    with pytest.raises(UnknownModel) as refused:
        kb.create_model("PATRICK~NOBODY")
    assert "PATRICK~NOBODY" in str(refused.value) and "'NOBODY'" in str(refused.value)
    assert refused.value.detail["chain"] == ["PATRICK", "NOBODY"]
    with pytest.raises(UnknownModel, match="NOBODY"):
        kb.find(["?x ?p ?o"], model="PATRICK~NOBODY")


def test_a_chain_of_known_agents_not_yet_made_is_an_unknown_model(kb: KnowledgeBase) -> None:
    with pytest.raises(UnknownModel, match="'BOB~PATRICK'"):
        kb.find(["?x ?p ?o"], model="BOB~PATRICK")


def test_a_chain_comes_back_from_a_durable_store(tmp_path: Path) -> None:
    settings = CoreSettings(data_dir=tmp_path / "kb")
    first = KnowledgeBase(settings)
    first.add(["PATRICK rdf:type Human", "BOB rdf:type Human"])
    first.create_model("PATRICK~BOB")
    first.add(["W_BOX isOn TABLE"], models="PATRICK~BOB")
    first.close()

    again = KnowledgeBase(settings)
    try:
        assert again.chains()["PATRICK~BOB"] == ("PATRICK", "BOB")
        assert again.check(["W_BOX isOn TABLE"], model="PATRICK~BOB")
    finally:
        again.close()
