"""oro-server's names (what pyoro and liboro call), by hand over a live server: its argument
forms (bare strings, ``[a, b]`` sets), agents as models, its events with bare ids."""

from __future__ import annotations

import json

import pytest

from tests.api.oro_socket.conftest import Live, RawClient


def ok(message: list[str]) -> object:
    assert message[0] == "ok", message
    return json.loads(message[1]) if len(message) > 1 and message[1] else None


def test_find_for_an_agent_with_a_bare_variable_and_an_oro_set(raw: RawClient) -> None:
    assert ok(raw.call("addForAgent", "bob", "[alice rdf:type Human, alice isIn kitchen]")) is None
    found = raw.call("findForAgent", "bob", "x", "[?x rdf:type Human, ?x isIn kitchen]")
    assert ok(found) == ["alice"]
    assert ok(raw.call("find", "x", "[?x isIn kitchen]")) == []  # the robot's model has none
    assert "bob" in ok(raw.call("listAgents"))  # type: ignore[operator]


def test_find_with_a_filter_gives_the_values_of_the_variable(raw: RawClient) -> None:
    raw.call("add", '["ball weighs 1500", "cup weighs 200"]')
    assert ok(raw.call("find", "w", "[?x weighs ?w]", "[?w >= 1000]")) == [1500]
    rows = ok(raw.call("find", '["?x", "?w"]', '["?x weighs ?w"]', "[?w < 1000]", "[myself]"))
    assert rows == [["cup", 200]]


def test_check_retract_and_memory_profiles(raw: RawClient, live: Live) -> None:
    assert ok(raw.call("safeAdd", "[ball isOn table]")) is True
    assert ok(raw.call("check", "[ball isOn table]")) is True
    assert ok(raw.call("retract", "[ball isOn table]")) is None
    assert ok(raw.call("check", "[ball isOn table]")) is False
    assert live.kb.next_expiry() is None
    assert ok(raw.call("add", "[cup isOn table]", "SHORTTERM")) is None
    assert live.kb.next_expiry() is not None


def test_labels_infos_lookup_and_taxonomy(raw: RawClient) -> None:
    raw.call(
        "add",
        '["ball rdf:type Toy", "Toy rdfs:subClassOf Object", "ball rdfs:label \\"red ball\\""]',
    )
    assert ok(raw.call("getLabel", "ball")) == "red ball"
    assert "ball rdf:type Toy" in ok(raw.call("getInfos", "ball"))  # type: ignore[operator]
    assert ok(raw.call("lookup", "ball", "INSTANCE")) == ["ball"]
    assert ok(raw.call("lookupForAgent", "myself", "red ball")) == [["ball", "INSTANCE"]]
    assert ok(raw.call("getDirectClassesOf", "ball")) == {"Toy": "Toy"}
    assert "Object" in ok(raw.call("getSuperclassesOf", "Toy"))  # type: ignore[operator]
    assert ok(raw.call("getDirectInstancesOf", "Toy")) == {"ball": "red ball"}


def test_similarities_differences_discrimination(raw: RawClient) -> None:
    raw.call(
        "add", '["b1 rdf:type Box", "b2 rdf:type Box", "b1 hasColor white", "b2 hasColor black"]'
    )
    assert "? rdf:type Box" in ok(raw.call("getSimilarities", "b1", "b2"))  # type: ignore[operator]
    assert ["b1 hasColor white", "b2 hasColor black"] in ok(  # type: ignore[operator]
        raw.call("getDifferences", "b1", "b2")
    )
    assert ok(raw.call("discriminate", "[b1, b2]")) == [["hasColor"], []]
    assert ok(raw.call("checkConsistency")) is True


def test_a_registered_event_has_a_bare_id_and_carries_the_variable_s_values(
    raw: RawClient,
) -> None:
    reply = raw.call("registerEvent", "NEW_INSTANCE", "ON_TRUE", "x", "[?x isIn room]")
    assert reply[0] == "ok"
    event_id = reply[1]
    assert not event_id.startswith('"')
    raw.send("add\n[alfred isIn room]\n#end#")
    assert raw.message() == ["event", event_id, '["alfred"]']
    assert raw.message() == ["ok"]
    assert ok(raw.call("clearEvent", event_id)) is None
    raw.send("add\n[bob isIn room]\n#end#")
    assert raw.message() == ["ok"]  # no event any more


def test_a_fact_checking_event_fires_when_the_facts_start_to_hold(raw: RawClient) -> None:
    event_id = raw.call("registerEvent", "FACT_CHECKING", "ON_TRUE_ONE_SHOT", "[ball isOn table]")[
        1
    ]
    raw.send("add\n[ball isOn table]\n#end#")
    assert raw.message() == ["event", event_id]  # and an empty payload line
    assert raw.message() == ["ok"]


def test_a_new_class_instance_event_for_an_agent(raw: RawClient) -> None:
    reply = raw.call("registerEventForAgent", "bob", "NEW_CLASS_INSTANCE", "ON_TRUE", "Human")
    event_id = reply[1]
    raw.send("addForAgent\nbob\n[alice rdf:type Human]\n#end#")
    assert raw.message() == ["event", event_id, '["alice"]']
    assert raw.message() == ["ok"]
    assert ok(raw.call("clearEventsForAgent", "bob")) is None
    raw.send("addForAgent\nbob\n[carl rdf:type Human]\n#end#")
    assert raw.message() == ["ok"]


@pytest.mark.parametrize(
    ("request_text", "named"),
    [
        ("registerEvent\nSOMETIMES\nON_TRUE\n[?x a b]\n#end#", "'type' is one of FACT_CHECKING"),
        ("add\n[a b c]\nFOREVER\n#end#", ""),
        ("lookup\nball\nNOT_A_TYPE\n#end#", ""),
        ("getLabel\n#end#", "getLabel(id): argument 'id' is missing"),
    ],
)
def test_bad_oro_calls_get_an_error_or_the_knowledgecore_form(
    raw: RawClient, request_text: str, named: str
) -> None:
    raw.send(request_text)
    reply = raw.message()
    assert reply[0] in ("ok", "error")
    if named:
        assert reply[0] == "error" and named in reply[2], reply
    assert ok(raw.call("version")) == "2.10.1"


def test_clear_and_reset_forget_everything_but_the_robot_s_own_model(raw: RawClient) -> None:
    raw.call("addForAgent", "bob", "[alice isIn kitchen]")
    raw.call("add", "[ball isOn table]")
    assert ok(raw.call("reset")) is None
    assert ok(raw.call("listAgents")) == ["myself"]
    assert ok(raw.call("check", "[ball isOn table]")) is False
    raw.call("add", "[ball isOn table]")
    assert ok(raw.call("clear")) is None
    assert ok(raw.call("exist", '["ball isOn table"]')) is False


def test_stats_and_the_lists_of_methods(raw: RawClient) -> None:
    stats = ok(raw.call("stats"))
    assert isinstance(stats, dict) and stats["version"] == "2.10.1" and stats["connections"] == 1
    simple = ok(raw.call("listSimpleMethods"))
    assert isinstance(simple, list) and "registerEventForAgent" in simple and "find" in simple
    listed = ok(raw.call("listMethods"))
    assert isinstance(listed, dict) and listed["getLabel"] == "getLabel(id)"


def test_the_for_agent_writes_and_reads(raw: RawClient) -> None:
    assert ok(raw.call("updateForAgent", "bob", "[box hasKnownLocation true]")) is None
    assert ok(raw.call("updateForAgent", "bob", "[box hasKnownLocation false]")) is None
    assert ok(raw.call("findForAgent", "bob", "v", "[box hasKnownLocation ?v]")) == [False]
    assert ok(raw.call("safeAddForAgent", "bob", "[ball isOn table, cup isOn table]")) is True
    assert "ball isOn table" in ok(raw.call("getInfosForAgent", "bob", "ball"))  # type: ignore[operator]
    assert ok(raw.call("getInfos", "ball")) == []  # the robot's model has nothing of it
    assert ok(raw.call("removeForAgent", "bob", "[ball isOn table]")) is None
    assert ok(raw.call("findForAgent", "bob", "x", "[?x isOn table]")) == ["cup"]
    assert ok(raw.call("clearForAgent", "bob", "[?x isOn table]")) is None
    assert ok(raw.call("findForAgent", "bob", "x", "[?x isOn table]")) == []
    assert ok(raw.call("checkConsistencyForAgent", "bob")) is True


def test_clear_with_patterns_retracts_their_matches_in_the_robot_s_model(raw: RawClient) -> None:
    raw.call("add", "[ball isOn table, cup isOn table, cup hasColor red]")
    assert ok(raw.call("clear", "[?x isOn table]")) is None
    assert ok(raw.call("find", "x", "[?x isOn table]")) == []
    assert ok(raw.call("check", "[cup hasColor red]")) is True


def test_episodic_memory_expires_later_than_short_term(raw: RawClient, live: Live) -> None:
    raw.call("add", "[cup isOn table]", "SHORTTERM")
    short = live.kb.next_expiry()
    raw.call("add", "[ball isOn table]", "EPISODIC")
    assert short is not None and live.kb.next_expiry() == short  # the earlier one is next
    raw.call("retract", "[cup isOn table]")
    episodic = live.kb.next_expiry()
    assert episodic is not None and episodic > short


def test_every_taxonomy_call(raw: RawClient) -> None:
    # the ontology's classes: Box ⊑ Container ⊑ PhysicalObject ⊑ SpatialThing
    raw.call("add", '["box1 rdf:type Box", "box1 rdfs:label \\"white box\\""]')
    classes = ok(raw.call("getClassesOf", "box1"))
    assert isinstance(classes, dict) and {"Box", "Container", "PhysicalObject"} <= set(classes)
    assert ok(raw.call("getDirectClassesOf", "box1")) == {"Box": "box"}  # the ontology's label
    assert ok(raw.call("getInstancesOf", "Container")) == {"box1": "white box"}  # inferred
    assert ok(raw.call("getDirectInstancesOf", "Container")) == {}
    assert list(ok(raw.call("getDirectSuperclassesOf", "Box"))) == ["Container"]  # type: ignore[call-overload]
    superclasses = ok(raw.call("getSuperclassesOf", "Box"))
    assert isinstance(superclasses, dict) and {"Container", "PhysicalObject"} <= set(superclasses)
    assert "Box" in ok(raw.call("getDirectSubclassesOf", "Container"))  # type: ignore[operator]
    assert "Box" in ok(raw.call("getSubclassesOf", "PhysicalObject"))  # type: ignore[operator]
    assert ok(raw.call("getClassesOf", "nothing_by_this_name")) == {}
    details = ok(raw.call("getResourceDetails", "box1"))
    assert isinstance(details, dict) and details["id"] == "box1" and details["type"] == "instance"
    assert details["label"]["default"] == "white box"


def test_discriminate_for_an_agent(raw: RawClient) -> None:
    raw.call("addForAgent", "bob", "[b1 rdf:type Box, b2 rdf:type Box, b1 hasColor white]")
    raw.call("addForAgent", "bob", "[b2 hasColor black]")
    assert ok(raw.call("discriminateForAgent", "bob", "[b1, b2]")) == [["hasColor"], []]


def test_a_policy_given_as_a_json_string_as_oro_server_sends_it(raw: RawClient) -> None:
    policy = json.dumps(json.dumps({"method": "add", "models": ["bob"]}))
    assert ok(raw.call("revise", '["ball isOn table"]', policy)) is None
    assert ok(raw.call("findForAgent", "bob", "x", "[?x isOn table]")) == ["ball"]


def test_clear_events_one_by_agent_and_all(raw: RawClient) -> None:
    mine = raw.call("registerEvent", "NEW_INSTANCE", "ON_TRUE", "x", "[?x isIn room]")[1]
    pattern = "[?x isIn room]"
    bobs = raw.call("registerEventForAgent", "bob", "NEW_INSTANCE", "ON_TRUE", "x", pattern)[1]
    assert ok(raw.call("clearEvent", "bob", bobs)) is None
    raw.send("addForAgent\nbob\n[alice isIn room]\n#end#")
    assert raw.message() == ["ok"]  # bob's event is gone
    raw.send("add\n[alice isIn room]\n#end#")
    assert raw.message() == ["event", mine, '["alice"]']
    assert raw.message() == ["ok"]
    assert ok(raw.call("clearEvents")) is None
    raw.send("add\n[carl isIn room]\n#end#")
    assert raw.message() == ["ok"]


def test_safe_add_refuses_what_would_make_the_model_inconsistent(raw: RawClient) -> None:
    """oro-server's safeAdd: ``false`` and nothing changed when the statements would make the
    model inconsistent; ``true`` and added otherwise."""
    assert ok(raw.call("add", "[Human owl:disjointWith Table]")) is None
    assert ok(raw.call("safeAdd", "[bob rdf:type Human]")) is True
    assert ok(raw.call("safeAdd", "[bob rdf:type Table, bob isOn floor]")) is False
    assert ok(raw.call("check", "[bob isOn floor]")) is False  # nothing of it was added
    assert ok(raw.call("checkConsistency")) is True
    assert ok(raw.call("safeAddForAgent", "alice", "[bob rdf:type Human]")) is True
    assert ok(raw.call("safeAddForAgent", "alice", "[bob rdf:type Table]")) is False
    assert ok(raw.call("checkConsistencyForAgent", "alice")) is True
    # a plain add is not checked
    assert ok(raw.call("add", "[bob rdf:type Table]")) is None
    assert ok(raw.call("checkConsistency")) is False


def test_revise_with_a_safe_policy_names_the_clash(raw: RawClient) -> None:
    raw.call("add", '["age rdfs:range xsd:nonNegativeInteger"]')
    for method in ("safe_add", "safe_update"):
        reply = raw.call("revise", '["bob age -1"]', json.dumps({"method": method}))
        assert reply[0] == "error", reply
        assert "dt-not-type" in reply[2] and "bob age -1" in reply[2], reply
    assert ok(raw.call("exist", '["bob age ?a"]')) is False
    policy = json.dumps({"method": "update"})
    assert ok(raw.call("revise", '["bob age -1"]', policy)) is None  # not checked
    assert ok(raw.call("exist", '["bob age ?a"]')) is True
