"""Deleting an agent's model takes every chain naming the agent with it, over HTTP, in the core
(durably: a reopened store has none of them), and through the socket protocol's ``clear``."""

from __future__ import annotations

import json
from pathlib import Path

from fastapi.testclient import TestClient

from oro_server.kb import KnowledgeBase
from oro_server.settings import CoreSettings
from tests.api.oro_socket.conftest import RawClient, live, oro_settings, raw
from tests.api.rest import add, error, ok

__all__ = ["live", "oro_settings", "raw"]  # the socket protocol's fixtures, used here

CHAINS = ["PATRICK~BOB", "PATRICK~ROBOT", "BOB~PATRICK", "BOB~ROBOT"]


def with_chains(client: TestClient) -> None:
    add(client, ["PATRICK rdf:type Human", "BOB rdf:type Human"])
    for chain in CHAINS:
        ok(client.put(f"/models/{chain}"), 201)
        add(client, ["W_BOX isOn TABLE"], model=chain)


def test_deleting_an_agent_deletes_every_chain_naming_it(client: TestClient) -> None:
    with_chains(client)

    assert ok(client.delete("/models/PATRICK")) == {"model": "PATRICK", "deleted": True}

    assert ok(client.get("/models"))["models"] == ["myself", "BOB", "BOB~ROBOT"]
    for chain in ("PATRICK~BOB", "PATRICK~ROBOT", "BOB~PATRICK"):
        body = error(client.get(f"/models/{chain}/facts"), 404, "unknown_model")
        assert body["detail"]["agent"] == "PATRICK"
    # the chains left keep what they held
    facts = ok(client.get("/models/BOB~ROBOT/facts"))
    assert "W_BOX isOn TABLE" in str(facts)


def test_deleting_a_chain_deletes_it_alone(client: TestClient) -> None:
    with_chains(client)

    ok(client.delete("/models/PATRICK~BOB"))

    models = ok(client.get("/models"))["models"]
    assert models == ["myself", "BOB", "PATRICK", "PATRICK~ROBOT", "BOB~PATRICK", "BOB~ROBOT"]


def test_a_chain_deleted_with_its_agent_stays_deleted_in_a_reopened_store(
    tmp_path: Path,
) -> None:
    settings = CoreSettings(data_dir=tmp_path / "kb")
    with KnowledgeBase(settings) as kb:
        kb.add(["PATRICK rdf:type Human", "BOB rdf:type Human"])
        for chain in CHAINS:
            kb.create_model(chain)
            kb.add(["W_BOX isOn TABLE"], models=chain)
        assert kb.delete_model("BOB") == ["BOB", "PATRICK~BOB", "BOB~PATRICK", "BOB~ROBOT"]
    with KnowledgeBase(settings) as kb:
        assert kb.models() == ["myself", "PATRICK", "PATRICK~ROBOT"]
        assert kb.check(["W_BOX isOn TABLE"], model="PATRICK~ROBOT")
        kb.create_model("BOB")
        kb.create_model("BOB~PATRICK")  # made afresh: nothing of the old one is left
        assert not kb.check(["W_BOX isOn TABLE"], model="BOB~PATRICK")


def reply(message: list[str]) -> object:
    assert message[0] == "ok", message
    return json.loads(message[1]) if len(message) > 1 and message[1] else None


def test_the_socket_protocols_clear_forgets_agents_and_their_chains(raw: RawClient) -> None:
    reply(raw.call("addForAgent", "bob", "[alice isIn kitchen]"))
    reply(raw.call("addForAgent", "alice", "[bob isIn kitchen]"))
    reply(raw.call("addForAgent", "bob~alice", "[ball isOn table]"))
    agents = reply(raw.call("listAgents"))
    assert isinstance(agents, list)
    assert sorted(agents) == ["alice", "bob", "bob~alice", "myself"]
    assert reply(raw.call("clear")) is None
    assert reply(raw.call("listAgents")) == ["myself"]
