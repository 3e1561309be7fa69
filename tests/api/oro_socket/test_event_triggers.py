"""oro-server's event triggers over a live server (``registerEvent``): ``ON_TRUE``,
``ON_FALSE``, ``ON_TOGGLE`` and the one-shots, for each event type, told by what arrives on the
subscribing connection before each write's ``ok``.

A write that fires nothing is answered ``ok`` with nothing before it, so "no event" is read as
the next message being the write's own ``ok`` (no waiting, no timing).
"""

from __future__ import annotations

from api.settings import ServerSettings
from oro_server.kb import KnowledgeBase
from tests.api.oro_socket.conftest import RawClient, serve


def register(raw: RawClient, *arguments: str) -> str:
    reply = raw.call("registerEvent", *arguments)
    assert reply[0] == "ok", reply
    return reply[1]


def write(raw: RawClient, method: str, statements: str) -> list[list[str]]:
    """The events a write fires on this connection, in order (its ``ok`` read and dropped)."""
    raw.send(f"{method}\n{statements}\n#end#")
    events: list[list[str]] = []
    while (message := raw.message())[0] == "event":
        events.append(message)
    assert message == ["ok"], message
    return events


def test_fact_checking_on_false_fires_when_the_facts_stop_holding(raw: RawClient) -> None:
    write(raw, "add", "[ball isOn table]")
    event_id = register(raw, "FACT_CHECKING", "ON_FALSE", "[ball isOn table]")
    assert write(raw, "add", "[cup isOn table]") == []
    assert write(raw, "retract", "[ball isOn table]") == [["event", event_id]]
    assert write(raw, "add", "[ball isOn table]") == []  # coming back is no ON_FALSE
    assert write(raw, "retract", "[ball isOn table]") == [["event", event_id]]  # again


def test_fact_checking_on_toggle_fires_both_ways(raw: RawClient) -> None:
    event_id = register(raw, "FACT_CHECKING", "ON_TOGGLE", "[ball isOn table, ball isIn room]")
    assert write(raw, "add", "[ball isOn table]") == []  # half the facts: still false
    assert write(raw, "add", "[ball isIn room]") == [["event", event_id]]  # true
    assert write(raw, "add", "[cup isOn table]") == []  # still true: no change
    assert write(raw, "retract", "[ball isIn room]") == [["event", event_id]]  # false
    assert write(raw, "add", "[ball isIn room]") == [["event", event_id]]  # true again


def test_fact_checking_on_false_one_shot_fires_once(raw: RawClient) -> None:
    write(raw, "add", "[ball isOn table]")
    event_id = register(raw, "FACT_CHECKING", "ON_FALSE_ONE_SHOT", "[ball isOn table]")
    assert write(raw, "retract", "[ball isOn table]") == [["event", event_id]]
    write(raw, "add", "[ball isOn table]")
    assert write(raw, "retract", "[ball isOn table]") == []  # spent
    reply = raw.call("clearEvent", event_id)
    assert reply[:2] == ["error", "kberror"] and "no event" in reply[2]


def test_new_instance_on_false_fires_when_nothing_matches_any_more(raw: RawClient) -> None:
    event_id = register(raw, "NEW_INSTANCE", "ON_FALSE", "x", "[?x isIn room]")
    assert write(raw, "add", "[alfred isIn room, bob isIn room]") == []
    assert write(raw, "retract", "[alfred isIn room]") == []  # bob still matches
    assert write(raw, "retract", "[bob isIn room]") == [["event", event_id, "[]"]]


def test_new_instance_on_toggle_gives_new_instances_and_then_the_end_of_them(
    raw: RawClient,
) -> None:
    event_id = register(raw, "NEW_INSTANCE", "ON_TOGGLE", "x", "[?x isIn room]")
    assert write(raw, "add", "[alfred isIn room]") == [["event", event_id, '["alfred"]']]
    assert write(raw, "add", "[bob isIn room]") == [["event", event_id, '["bob"]']]
    assert write(raw, "retract", "[?x isIn room]") == [["event", event_id, "[]"]]
    assert write(raw, "add", "[alfred isIn room]") == [["event", event_id, '["alfred"]']]


def test_new_class_instance_on_toggle_and_on_false(raw: RawClient) -> None:
    toggle = register(raw, "NEW_CLASS_INSTANCE", "ON_TOGGLE", "Human")
    gone = register(raw, "NEW_CLASS_INSTANCE", "ON_FALSE", "Human")
    assert write(raw, "add", "[alice rdf:type Human]") == [["event", toggle, '["alice"]']]
    assert write(raw, "retract", "[alice rdf:type Human]") == [
        ["event", toggle, "[]"],
        ["event", gone, "[]"],
    ]


def test_on_true_for_new_instances_fires_for_each_new_one_not_only_the_first(
    raw: RawClient,
) -> None:
    event_id = register(raw, "NEW_INSTANCE", "ON_TRUE", "?x", "[?x isIn room]")
    assert write(raw, "add", "[alfred isIn room]") == [["event", event_id, '["alfred"]']]
    assert write(raw, "add", "[bob isIn room]") == [["event", event_id, '["bob"]']]
    assert write(raw, "retract", "[bob isIn room]") == []  # ON_TRUE says nothing of losses
    assert write(raw, "add", "[bob isIn room]") == [["event", event_id, '["bob"]']]


def test_a_trigger_for_an_agent_watches_that_agent_s_model_only(raw: RawClient) -> None:
    reply = raw.call(
        "registerEventForAgent", "bob", "FACT_CHECKING", "ON_TOGGLE", "[ball isOn table]"
    )
    event_id = reply[1]
    assert write(raw, "add", "[ball isOn table]") == []  # the robot's model
    raw.send("addForAgent\nbob\n[ball isOn table]\n#end#")
    assert raw.message() == ["event", event_id]
    assert raw.message() == ["ok"]
    raw.send("removeForAgent\nbob\n[ball isOn table]\n#end#")
    assert raw.message() == ["event", event_id]
    assert raw.message() == ["ok"]


def test_an_unknown_trigger_is_an_error_naming_the_choices(raw: RawClient) -> None:
    reply = raw.call("registerEvent", "FACT_CHECKING", "ON_MAYBE", "[ball isOn table]")
    assert reply[:2] == ["error", "kberror"]
    assert "'trigger' is one of ON_TRUE, ON_TRUE_ONE_SHOT, ON_FALSE" in reply[2]
    assert "ON_TOGGLE" in reply[2]


def test_registered_events_count_against_the_connection_s_limit(server_kb: KnowledgeBase) -> None:
    settings = ServerSettings(memory=True, oro_max_subscriptions_per_connection=2)
    for live in serve(settings, server_kb):
        client = RawClient(live.oro_port)
        register(client, "NEW_INSTANCE", "ON_TRUE", "x", "[?x isIn room]")
        client.call("subscribe", '["?o isIn kitchen"]')
        reply = client.call("registerEvent", "FACT_CHECKING", "ON_TRUE", "[a b c]")
        assert reply[:2] == ["error", "kberror"]
        assert "registerEvent: this connection already holds 2 subscriptions" in reply[2]
        client.close()
