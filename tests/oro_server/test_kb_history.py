"""The knowledge base's history: each model's timeline of asserted changes, and finds in the past.

Time only moves when a test moves the clock, so every revision's time is known exactly.
"""

from __future__ import annotations

from pathlib import Path

import pytest

from contracts.enums import ChangeKind
from oro_server.clock import FakeClock
from oro_server.exceptions import InvalidArgument, UnknownModel
from oro_server.history import HIST, Entry
from oro_server.kb import KnowledgeBase
from oro_server.namespaces import V, oro
from oro_server.oxigraph_store import OxigraphStore
from oro_server.settings import CoreSettings
from oro_server.store import Transaction, history_graph
from oro_server.types import Literal, NamedNode, Term, Triple

W_BOX, TABLE, SHELF, CUP, KITCHEN = (
    oro("W_BOX"),
    oro("TABLE"),
    oro("SHELF"),
    oro("CUP"),
    oro("KITCHEN"),
)
IS_ON, IS_AT, IS_UNDER = oro("isOn"), oro("isAt"), oro("isUnder")
ADDED, REMOVED = ChangeKind.ADDED, ChangeKind.REMOVED


def summary(entries: list[Entry]) -> list[tuple[int, float, ChangeKind, Triple]]:
    return [(e.revision, e.time, e.kind, e.triple) for e in entries]


def values(rows: list[dict[str, Term]], var: str) -> set[Term]:
    return {row[var] for row in rows}


@pytest.fixture
def moved_box(kb: KnowledgeBase, clock: FakeClock) -> tuple[float, float, int, int]:
    """W_BOX on the table at t0, then moved to the shelf 5 s later; (t0, t1, rev0, rev1)."""
    t0 = clock.now()
    rev0 = kb.add(["W_BOX isOn TABLE", "CUP isOn TABLE"]).number
    clock.advance(5)
    t1 = clock.now()
    rev1 = kb.revise(remove=["W_BOX isOn TABLE"], add=["W_BOX isOn SHELF"]).number
    return t0, t1, rev0, rev1


# -- listing the changes -------------------------------------------------------------------------


def test_history_about_a_term_lists_its_additions_and_removals_with_revision_and_time(
    kb: KnowledgeBase, moved_box: tuple[float, float, int, int]
) -> None:
    t0, t1, rev0, rev1 = moved_box

    entries = kb.history(about="W_BOX")

    assert rev1 > rev0
    assert summary(entries) == [
        (rev0, t0, ADDED, (W_BOX, IS_ON, TABLE)),
        (rev1, t1, REMOVED, (W_BOX, IS_ON, TABLE)),
        (rev1, t1, ADDED, (W_BOX, IS_ON, SHELF)),
    ]
    assert all(e.expires_at is None for e in entries)


def test_history_about_a_term_matches_it_in_any_position(
    kb: KnowledgeBase, moved_box: tuple[float, float, int, int]
) -> None:
    _, _, rev0, _ = moved_box

    about_table = summary(kb.history(about="TABLE"))

    assert {(rev, kind, triple) for rev, _, kind, triple in about_table} == {
        (rev0, ADDED, (W_BOX, IS_ON, TABLE)),
        (rev0, ADDED, (CUP, IS_ON, TABLE)),
        (moved_box[3], REMOVED, (W_BOX, IS_ON, TABLE)),
    }


def test_history_without_about_lists_every_asserted_change_oldest_first(
    kb: KnowledgeBase, moved_box: tuple[float, float, int, int]
) -> None:
    entries = kb.history()

    revisions = [e.revision for e in entries]
    assert revisions == sorted(revisions)
    triples = {e.triple for e in entries}
    assert (CUP, IS_ON, TABLE) in triples
    # the model's seed fact is part of its timeline
    assert (V.myself, V.sameAs, oro("ROBOT")) in triples


def test_history_records_asserted_changes_only_not_inferences(
    kb: KnowledgeBase, moved_box: tuple[float, float, int, int]
) -> None:
    predicates = {e.triple[1] for e in kb.history(about="W_BOX")}

    assert kb.check(["W_BOX isAt SHELF"])  # inferred...
    assert predicates == {IS_ON}  # ...but never in the history


def test_history_since_and_until_bound_the_times_inclusively(
    kb: KnowledgeBase, clock: FakeClock, moved_box: tuple[float, float, int, int]
) -> None:
    t0, t1, rev0, rev1 = moved_box
    clock.advance(5)
    t2 = clock.now()
    rev2 = kb.add(["W_BOX isOn TABLE"]).number

    assert {e.revision for e in kb.history(about="W_BOX", since=t1)} == {rev1, rev2}
    assert {e.revision for e in kb.history(about="W_BOX", until=t1)} == {rev0, rev1}
    assert {e.revision for e in kb.history(about="W_BOX", since=t1, until=t1)} == {rev1}
    assert {e.revision for e in kb.history(about="W_BOX", since=t0 + 0.5, until=t1 - 0.5)} == set()
    assert summary(kb.history(about="W_BOX", since=t2)) == [
        (rev2, t2, ADDED, (W_BOX, IS_ON, TABLE))
    ]


def test_history_of_an_unknown_model_is_an_error(kb: KnowledgeBase) -> None:
    with pytest.raises(UnknownModel):
        kb.history(model="NOBODY")


def test_a_revision_that_changes_nothing_leaves_no_history(
    kb: KnowledgeBase, clock: FakeClock, moved_box: tuple[float, float, int, int]
) -> None:
    before = kb.history()
    clock.advance(1)

    kb.add(["W_BOX isOn SHELF"])  # already asserted
    kb.remove(["NOTHING isOn ?x"])  # matches nothing

    assert kb.history() == before


def test_history_records_the_expiry_of_an_added_statement(
    kb: KnowledgeBase, clock: FakeClock
) -> None:
    revision = kb.add(["CUP isOn TABLE"], lifespan_s=10)

    (entry,) = kb.history(about="CUP")

    assert entry.revision == revision.number
    assert entry.expires_at == clock.now() + 10


# -- what held at a past time ---------------------------------------------------------------------


def test_find_at_the_beginning_answers_where_the_box_was_before_it_moved(
    kb: KnowledgeBase, moved_box: tuple[float, float, int, int]
) -> None:
    t0, t1, _, _ = moved_box

    assert kb.find_at(t0, ["W_BOX isOn ?where"]) == [{"where": TABLE}]
    assert kb.find_at(t1, ["W_BOX isOn ?where"]) == [{"where": SHELF}]
    assert kb.find(["W_BOX isOn ?where"]) == [{"where": SHELF}]


def test_find_at_between_two_revisions_sees_the_earlier_one(
    kb: KnowledgeBase, moved_box: tuple[float, float, int, int]
) -> None:
    t0, t1, _, _ = moved_box

    assert kb.find_at((t0 + t1) / 2, ["W_BOX isOn ?where"]) == [{"where": TABLE}]
    assert kb.find_at(t1 + 1000, ["W_BOX isOn ?where"]) == [{"where": SHELF}]


def test_find_at_before_anything_was_said_finds_nothing(
    kb: KnowledgeBase, moved_box: tuple[float, float, int, int]
) -> None:
    t0, _, _, _ = moved_box

    assert kb.find_at(t0 - 1, ["W_BOX isOn ?where"]) == []


def test_find_at_rederives_the_inferences_that_held_at_that_time(
    kb: KnowledgeBase, moved_box: tuple[float, float, int, int]
) -> None:
    t0, t1, _, _ = moved_box

    # isOn is a sub-property of isAt and the inverse of isUnder
    assert kb.find_at(t0, ["W_BOX isAt ?x"]) == [{"x": TABLE}]
    assert values(kb.find_at(t0, ["?thing isUnder W_BOX"]), "thing") == {TABLE}
    assert kb.find_at(t1, ["W_BOX isAt ?x"]) == [{"x": SHELF}]
    # now the box is not at the table any more, in the present
    assert kb.find(["W_BOX isAt ?x"]) == [{"x": SHELF}]


def test_find_at_sees_class_inferences_and_the_ontology(
    kb: KnowledgeBase, clock: FakeClock
) -> None:
    t0 = clock.now()
    kb.add(["W_BOX rdf:type Box"])
    clock.advance(5)
    kb.remove(["W_BOX rdf:type Box"])

    classes = values(kb.find_at(t0, ["W_BOX rdf:type ?c"]), "c")

    assert {oro("Box"), oro("Container"), oro("PhysicalObject")} <= classes
    assert kb.find(["W_BOX rdf:type ?c"]) == []
    # the T-box is there in the past too
    assert kb.find_at(t0, ["Box rdfs:subClassOf ?c"]) != []


def test_find_at_takes_selected_variables_and_filters(
    kb: KnowledgeBase, moved_box: tuple[float, float, int, int]
) -> None:
    t0, _, _, _ = moved_box

    rows = kb.find_at(t0, ["?obj isOn ?where"], vars=["obj"], filters=["?obj != :CUP"])

    assert rows == [{"obj": W_BOX}]


def test_find_at_with_a_bad_pattern_or_filter_is_refused(
    kb: KnowledgeBase, moved_box: tuple[float, float, int, int]
) -> None:
    t0, _, _, _ = moved_box

    with pytest.raises(InvalidArgument):
        kb.find_at(t0, ["?obj isOn ?where"], vars=["nope"])
    with pytest.raises(InvalidArgument):
        kb.find_at(t0, [])


# -- one timeline per model -------------------------------------------------------------------


def test_each_model_has_its_own_timeline(kb: KnowledgeBase, clock: FakeClock) -> None:
    kb.add(["PATRICK rdf:type Human", "W_BOX isOn TABLE"])
    t0 = clock.now()
    clock.advance(5)
    t1 = clock.now()
    rev = kb.add(["W_BOX isIn KITCHEN"], models="PATRICK").number
    clock.advance(5)
    kb.remove(["W_BOX isOn TABLE"])

    patrick = summary(kb.history(model="PATRICK", about="W_BOX"))
    mine = {e.triple for e in kb.history(about="W_BOX")}

    assert patrick == [(rev, t1, ADDED, (W_BOX, oro("isIn"), KITCHEN))]
    assert (W_BOX, oro("isIn"), KITCHEN) not in mine
    assert (V.myself, V.sameAs, oro("PATRICK")) in {e.triple for e in kb.history(model="PATRICK")}
    # what PATRICK believed, and when
    assert kb.find_at(t0, ["W_BOX isAt ?x"], model="PATRICK") == []
    assert kb.find_at(t1, ["W_BOX isAt ?x"], model="PATRICK") == [{"x": KITCHEN}]
    assert kb.find_at(t1, ["W_BOX isAt ?x"]) == [{"x": TABLE}]
    assert kb.find(["W_BOX isAt ?x"]) == []


def test_a_change_to_several_models_is_one_revision_in_each_timeline(
    kb: KnowledgeBase, clock: FakeClock
) -> None:
    kb.add(["PATRICK rdf:type Human"])
    clock.advance(1)

    rev = kb.add(["CUP isOn TABLE"], models=["myself", "PATRICK"])

    for model in ("myself", "PATRICK"):
        assert summary(kb.history(model=model, about="CUP")) == [
            (rev.number, clock.now(), ADDED, (CUP, IS_ON, TABLE))
        ]


def test_the_robot_id_names_the_robots_own_timeline(
    kb: KnowledgeBase, moved_box: tuple[float, float, int, int]
) -> None:
    assert kb.history(model="ROBOT") == kb.history()
    t0 = moved_box[0]
    assert kb.find_at(t0, ["W_BOX isOn ?where"], model="ROBOT") == [{"where": TABLE}]


def test_revision_times_never_go_backwards_even_if_the_clock_does(
    kb: KnowledgeBase, clock: FakeClock
) -> None:
    kb.add(["CUP isOn TABLE"])
    clock.advance(-100)

    kb.add(["W_BOX isOn TABLE"])

    times = [e.time for e in kb.history()]
    assert times == sorted(times)


def test_history_older_than_the_retention_is_forgotten_but_the_past_state_stays_exact(
    data_dir: Path,
) -> None:
    clock = FakeClock()
    settings = CoreSettings(
        data_dir=data_dir, history_retention_s=100.0, history_prune_margin_s=1.0
    )
    with KnowledgeBase(settings, clock=clock) as kb:
        kb.add(["W_BOX isOn TABLE"])
        for i in range(5):
            clock.advance(10)
            kb.add([f"OBJ{i} isOn TABLE"])
            kb.remove([f"OBJ{i} isOn TABLE"])
        clock.advance(200)
        kb.add(["B_BOX isOn TABLE"])
        entries = kb.history()
        # the OBJ changes are gone; what still held at the cut (W_BOX) is kept as a baseline
        assert not any("OBJ" in str(e.triple[0]) for e in entries)
        assert any("W_BOX" in str(e.triple[0]) for e in entries)
        recent = clock.now() - 50
        assert kb.find_at(recent, ["?x isOn TABLE"]) == [{"x": oro("W_BOX")}]
    with KnowledgeBase(settings, clock=clock) as again:
        assert [e.triple for e in again.history()] == [e.triple for e in entries]


def _retained(data_dir: Path | None) -> CoreSettings:
    return CoreSettings(data_dir=data_dir, history_retention_s=100.0, history_prune_margin_s=1.0)


def _balanced_past(kb: KnowledgeBase, clock: FakeClock) -> float:
    """W_BOX put on the table, then objects added and removed for 300 s; the last time."""
    kb.add(["W_BOX isOn TABLE"])
    for i in range(30):
        clock.advance(10)
        kb.add([f"OBJ{i} isOn TABLE"])
        kb.remove([f"OBJ{i} isOn TABLE"])
    return clock.now()


@pytest.mark.parametrize("durable", [True, False], ids=["durable", "memory"])
def test_retention_bounds_the_history_of_a_balanced_load_and_keeps_every_held_fact(
    data_dir: Path, durable: bool
) -> None:
    clock = FakeClock()
    with KnowledgeBase(_retained(data_dir if durable else None), clock=clock) as kb:
        now = _balanced_past(kb, clock)
        entries = kb.history()

        # of the 60 changes of objects, at most those of the last 100 s (+ the margin and one
        # step: 12 objects added and removed); what is held now is kept as the baseline
        objects = [e for e in entries if "OBJ" in str(e.triple[0])]
        baseline = [e for e in entries if e not in objects]
        assert 0 < len(objects) <= 2 * 12
        assert {e.triple for e in baseline} == set(kb.facts(inferred=False))
        assert (W_BOX, IS_ON, TABLE) in kb.facts(inferred=False)
        assert kb.find_at(now - 50, ["?x isOn TABLE"]) == [{"x": W_BOX}]
    if durable:  # the store forgot the same changes, prune after prune
        with KnowledgeBase(_retained(data_dir), clock=clock) as again:
            assert again.history() == entries


def test_asking_for_history_older_than_the_retention_is_refused_naming_it(
    data_dir: Path,
) -> None:
    clock = FakeClock()
    with KnowledgeBase(_retained(data_dir), clock=clock) as kb:
        start = clock.now()
        now = _balanced_past(kb, clock)

        with pytest.raises(InvalidArgument) as listing:
            kb.history(since=start)
        with pytest.raises(InvalidArgument) as finding:
            kb.find_at(start + 5, ["?x isOn TABLE"])

        for refused, field in ((listing, "since"), (finding, "time")):
            assert refused.value.detail["field"] == field
            assert refused.value.detail["retention_s"] == 100.0
            assert "retention of 100 s" in refused.value.message
        assert kb.history(since=now - 50)  # recent history still answers

    with KnowledgeBase(_retained(data_dir), clock=clock) as again:
        with pytest.raises(InvalidArgument) as after_restart:
            again.history(since=start)
        assert after_restart.value.detail["retention_s"] == 100.0
        assert (W_BOX, IS_ON, TABLE) in again.facts(inferred=False)
        assert again.find_at(now - 50, ["?x isOn TABLE"]) == [{"x": W_BOX}]


def _older_encoding(data_dir: Path, model: str) -> None:
    """Rewrite ``model``'s history graph as stores written before the batched encoding hold
    it: one statement per ``hist:added`` / ``hist:removed`` literal."""
    store = OxigraphStore(data_dir)
    graph = history_graph(model)
    batched = {"adds": "added", "removes": "removed"}
    tx = Transaction()
    for s, p, o in list(store.triples(graph)):
        name = p.value.removeprefix(HIST)
        if name in batched and isinstance(o, Literal):
            tx.remove_triples(graph, [(s, p, o)])
            older = NamedNode(HIST + batched[name])
            tx.add_triples(graph, [(s, older, Literal(line)) for line in o.value.split("\n")])
    assert tx
    store.commit(tx)
    store.close()


def test_a_history_in_the_older_encoding_is_read_and_pruned_as_the_current_one(
    data_dir: Path,
) -> None:
    clock = FakeClock()
    with KnowledgeBase(_retained(data_dir), clock=clock) as kb:
        kb.add(["W_BOX isOn TABLE", "B_BOX isOn TABLE"])
        clock.advance(10)
        kb.revise(add=["B_BOX isOn SHELF"], remove=["B_BOX isOn TABLE"])
        before = kb.history()
    _older_encoding(data_dir, "myself")
    with KnowledgeBase(_retained(data_dir), clock=clock) as kb:
        assert kb.history() == before
        clock.advance(200)  # past the retention: the next revision prunes the older changes
        kb.add(["CUP isOn TABLE"])
        entries = kb.history()
        assert (oro("B_BOX"), oro("isOn"), oro("TABLE")) not in {e.triple for e in entries}
    with KnowledgeBase(_retained(data_dir), clock=clock) as again:
        assert again.history() == entries
