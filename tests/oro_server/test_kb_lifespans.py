"""Statements with a lifespan, through the knowledge base: they hold, then they are retracted.

No timer runs: every operation first retracts what is due, and ``kb.expire()`` does it on demand.
The clock is a :class:`FakeClock`, moved by hand.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from pathlib import Path

import pytest

from contracts.enums import ChangeKind, Memory
from oro_server.clock import FakeClock
from oro_server.exceptions import InvalidArgument, UnknownTerm
from oro_server.kb import KnowledgeBase
from oro_server.namespaces import oro
from oro_server.settings import CoreSettings

CUP, BOOK, TABLE = oro("CUP"), oro("BOOK"), oro("TABLE")
IS_ON, IS_AT, IS_UNDER = oro("isOn"), oro("isAt"), oro("isUnder")
CUP_ON_TABLE = (CUP, IS_ON, TABLE)


def test_a_statement_with_a_lifespan_holds_until_its_deadline_then_is_gone(
    kb: KnowledgeBase, clock: FakeClock
) -> None:
    kb.add(["CUP isOn TABLE"], lifespan_s=10)

    clock.advance(9.5)
    assert kb.check(["CUP isOn TABLE"])
    clock.advance(1)
    assert not kb.check(["CUP isOn TABLE"])
    assert kb.find(["?x isOn TABLE"]) == []


def test_a_statement_expires_exactly_at_its_deadline(kb: KnowledgeBase, clock: FakeClock) -> None:
    kb.add(["CUP isOn TABLE"], lifespan_s=10)

    clock.advance(10)

    assert not kb.check(["CUP isOn TABLE"])


@pytest.mark.parametrize(
    ("memory", "lifespan"), [(Memory.SHORTTERM, 10.0), (Memory.EPISODIC, 300.0)]
)
def test_a_memory_profile_gives_its_oro_lifespan(
    kb: KnowledgeBase, clock: FakeClock, memory: Memory, lifespan: float
) -> None:
    start = clock.now()
    kb.add(["CUP isOn TABLE"], memory=memory)

    assert kb.next_expiry() == start + lifespan
    clock.advance(lifespan - 1)
    assert kb.check(["CUP isOn TABLE"])
    clock.advance(2)
    assert not kb.check(["CUP isOn TABLE"])


def test_longterm_memory_and_no_lifespan_are_forever(kb: KnowledgeBase, clock: FakeClock) -> None:
    kb.add(["CUP isOn TABLE"], memory=Memory.LONGTERM)
    kb.add(["BOOK isOn TABLE"])

    assert kb.next_expiry() is None
    clock.advance(10 * 365 * 24 * 3600)
    assert kb.check(["CUP isOn TABLE", "BOOK isOn TABLE"])


def test_an_explicit_lifespan_wins_over_the_memory_profile(
    kb: KnowledgeBase, clock: FakeClock
) -> None:
    kb.add(["CUP isOn TABLE"], memory=Memory.EPISODIC, lifespan_s=2)

    assert kb.next_expiry() == clock.now() + 2


def test_the_memory_lifespans_come_from_the_settings(clock: FakeClock) -> None:
    settings = CoreSettings(memory_lifespans_s={Memory.SHORTTERM: 1.0, Memory.EPISODIC: None})
    with KnowledgeBase(settings, clock=clock) as kb:
        kb.add(["CUP isOn TABLE"], memory=Memory.SHORTTERM)
        kb.add(["BOOK isOn TABLE"], memory=Memory.EPISODIC)

        clock.advance(1.5)

        assert kb.find(["?x isOn TABLE"]) == [{"x": BOOK}]
        assert kb.next_expiry() is None


def test_next_expiry_gives_the_earliest_deadline(kb: KnowledgeBase, clock: FakeClock) -> None:
    start = clock.now()
    assert kb.next_expiry() is None

    kb.add(["BOOK isOn TABLE"], lifespan_s=30)
    kb.add(["CUP isOn TABLE"], lifespan_s=10)

    assert kb.next_expiry() == start + 10
    clock.advance(15)
    kb.expire()
    assert kb.next_expiry() == start + 30
    clock.advance(15)
    kb.expire()
    assert kb.next_expiry() is None


def test_expire_returns_the_revision_that_retracts_what_is_due(
    kb: KnowledgeBase, clock: FakeClock
) -> None:
    added = kb.add(["CUP isOn TABLE"], lifespan_s=10)
    kb.add(["BOOK isOn TABLE"], lifespan_s=100)
    clock.advance(11)

    revision = kb.expire()

    assert revision is not None
    assert revision.number > added.number
    assert revision.time == clock.now()
    change = revision.change_for("myself")
    assert change is not None
    assert change.asserted.removed == {CUP_ON_TABLE}
    assert change.asserted.added == frozenset()
    assert {(CUP, IS_AT, TABLE), (TABLE, IS_UNDER, CUP)} <= change.inferred.removed
    assert kb.check(["BOOK isOn TABLE"])


def test_expire_with_nothing_due_returns_none_and_changes_nothing(
    kb: KnowledgeBase, clock: FakeClock
) -> None:
    kb.add(["CUP isOn TABLE"], lifespan_s=10)
    before = kb.history()
    clock.advance(5)

    assert kb.expire() is None
    assert kb.history() == before


def test_expiry_is_a_removal_in_the_history(kb: KnowledgeBase, clock: FakeClock) -> None:
    kb.add(["CUP isOn TABLE"], lifespan_s=10)
    clock.advance(12)

    revision = kb.expire()

    assert revision is not None
    added, removed = kb.history(about="CUP")
    assert added.kind is ChangeKind.ADDED and added.expires_at == clock.now() - 2
    assert removed.kind is ChangeKind.REMOVED
    assert (removed.revision, removed.time, removed.triple) == (
        revision.number,
        clock.now(),
        CUP_ON_TABLE,
    )


Operation = Callable[[KnowledgeBase], object]
OPERATIONS: dict[str, Operation] = {
    "find": lambda kb: kb.find(["?x isOn ?y"]),
    "check": lambda kb: kb.check(["CUP isOn TABLE"]),
    "facts": lambda kb: kb.facts(),
    "about": lambda kb: kb.about("BOOK"),
    "label": lambda kb: kb.label("BOOK"),
    "lookup": lambda kb: kb.lookup("CUP"),
    "classes_of": lambda kb: kb.classes_of("BOOK"),
    "inconsistencies": lambda kb: kb.inconsistencies(),
    "history": lambda kb: kb.history(),
    "find_at": lambda kb: kb.find_at(0.0, ["?x isOn ?y"]),
    "add": lambda kb: kb.add(["BOOK isOn TABLE"]),
    "remove": lambda kb: kb.remove(["BOOK isOn ?x"]),
    "update": lambda kb: kb.update(["BOOK isOn TABLE"]),
    "create_model": lambda kb: kb.create_model("ANNA"),
    "subscribe": lambda kb: kb.subscribe(["?x isOn ?y"], lambda event: None),
}


@pytest.mark.parametrize("operation", list(OPERATIONS.values()), ids=list(OPERATIONS))
def test_any_operation_first_retracts_what_has_expired(
    kb: KnowledgeBase, clock: FakeClock, operation: Operation
) -> None:
    kb.add(["BOOK isOn SHELF"])
    kb.add(["CUP isOn TABLE"], lifespan_s=10)
    clock.advance(11)

    operation(kb)

    assert kb.expire() is None  # nothing was left due: the operation retracted it
    removals = [e for e in kb.history(about="CUP") if e.kind is ChangeKind.REMOVED]
    assert [e.triple for e in removals] == [CUP_ON_TABLE]


def test_a_query_after_the_deadline_does_not_see_the_expired_statement(
    kb: KnowledgeBase, clock: FakeClock
) -> None:
    kb.add(["CUP isOn TABLE"], lifespan_s=10)
    clock.advance(11)

    assert kb.find(["?x isAt TABLE"]) == []
    assert CUP_ON_TABLE not in kb.facts()
    with pytest.raises(UnknownTerm):
        kb.about("CUP")  # it appears nowhere any more


def test_the_inferences_of_an_expired_statement_go_too(kb: KnowledgeBase, clock: FakeClock) -> None:
    kb.add(["CUP isOn TABLE"], lifespan_s=10)
    assert kb.check(["CUP isAt TABLE", "TABLE isUnder CUP"])

    clock.advance(11)

    assert not kb.check(["CUP isAt TABLE"])
    assert not kb.check(["TABLE isUnder CUP"])
    assert kb.find(["CUP ?p ?o"]) == []


def test_an_inference_still_supported_by_a_permanent_statement_stays(
    kb: KnowledgeBase, clock: FakeClock
) -> None:
    kb.add(["CUP isAt TABLE"])
    kb.add(["CUP isOn TABLE"], lifespan_s=10)

    clock.advance(11)

    assert not kb.check(["CUP isOn TABLE"])
    assert kb.check(["CUP isAt TABLE"])


def test_only_the_statements_added_with_a_lifespan_expire(
    kb: KnowledgeBase, clock: FakeClock
) -> None:
    kb.add(["BOOK isOn TABLE"])
    kb.add(["CUP isOn TABLE"], lifespan_s=10)

    clock.advance(11)

    assert kb.find(["?x isOn TABLE"]) == [{"x": BOOK}]


def test_re_adding_without_a_lifespan_makes_a_statement_permanent(
    kb: KnowledgeBase, clock: FakeClock
) -> None:
    kb.add(["CUP isOn TABLE"], lifespan_s=10)
    clock.advance(5)

    kb.add(["CUP isOn TABLE"])

    assert kb.next_expiry() is None
    clock.advance(100)
    assert kb.check(["CUP isOn TABLE"])


def test_re_adding_without_a_lifespan_among_other_statements_makes_it_permanent(
    kb: KnowledgeBase, clock: FakeClock
) -> None:
    kb.add(["CUP isOn TABLE"], lifespan_s=10)
    clock.advance(5)

    kb.add(["CUP isOn TABLE", "BOOK isOn TABLE"])

    clock.advance(100)
    assert {row["x"] for row in kb.find(["?x isOn TABLE"])} == {CUP, BOOK}


def test_re_adding_with_a_new_lifespan_moves_the_deadline(
    kb: KnowledgeBase, clock: FakeClock
) -> None:
    kb.add(["CUP isOn TABLE"], lifespan_s=10)
    clock.advance(8)

    kb.add(["CUP isOn TABLE"], lifespan_s=10)

    assert kb.next_expiry() == clock.now() + 10
    clock.advance(5)  # past the first deadline
    assert kb.check(["CUP isOn TABLE"])
    clock.advance(6)  # past the second
    assert not kb.check(["CUP isOn TABLE"])


def test_re_adding_with_the_same_deadline_makes_no_revision(
    kb: KnowledgeBase, clock: FakeClock
) -> None:
    first = kb.add(["CUP isOn TABLE"])

    again = kb.add(["CUP isOn TABLE"])

    assert again.number == first.number
    assert again.changes == ()


def test_removing_a_statement_cancels_its_expiry(kb: KnowledgeBase, clock: FakeClock) -> None:
    kb.add(["CUP isOn TABLE"], lifespan_s=10)
    kb.remove(["CUP isOn TABLE"])
    assert kb.next_expiry() is None

    kb.add(["CUP isOn TABLE"])  # back, for good
    clock.advance(11)

    assert kb.check(["CUP isOn TABLE"])


@pytest.mark.parametrize("lifespan", [-1.0, -0.001, math.nan, math.inf, -math.inf])
def test_a_lifespan_that_is_not_a_finite_number_of_seconds_is_refused_and_changes_nothing(
    kb: KnowledgeBase, lifespan: float
) -> None:
    facts, history = kb.facts(), kb.history()

    with pytest.raises(InvalidArgument) as caught:
        kb.add(["CUP isOn TABLE"], lifespan_s=lifespan)

    assert caught.value.detail.get("field") == "lifespan"
    assert kb.facts() == facts
    assert kb.history() == history
    assert kb.next_expiry() is None
    assert not kb.check(["CUP isOn TABLE"])


@pytest.mark.parametrize("lifespan", ["10", True])
def test_a_lifespan_that_is_not_a_number_is_refused(kb: KnowledgeBase, lifespan: object) -> None:
    with pytest.raises(InvalidArgument):
        kb.add(["CUP isOn TABLE"], lifespan_s=lifespan)  # type: ignore[arg-type]  # on purpose
    assert not kb.check(["CUP isOn TABLE"])


def test_a_zero_lifespan_is_gone_at_the_next_operation(kb: KnowledgeBase) -> None:
    revision = kb.add(["CUP isOn TABLE"], lifespan_s=0)

    assert revision.change_for("myself") is not None
    assert not kb.check(["CUP isOn TABLE"])


def test_a_statement_expires_in_the_model_it_was_added_to_only(
    kb: KnowledgeBase, clock: FakeClock
) -> None:
    kb.add(["PATRICK rdf:type Human", "CUP isOn TABLE"])
    kb.add(["CUP isOn TABLE"], models="PATRICK", lifespan_s=10)

    clock.advance(11)

    assert not kb.check(["CUP isOn TABLE"], model="PATRICK")
    assert not kb.check(["CUP isAt TABLE"], model="PATRICK")
    assert kb.check(["CUP isOn TABLE"])


def test_a_deleted_model_leaves_nothing_to_expire(kb: KnowledgeBase, clock: FakeClock) -> None:
    kb.create_model("ANNA")
    kb.add(["CUP isOn TABLE"], models="ANNA", lifespan_s=10)

    kb.delete_model("ANNA")

    assert kb.next_expiry() is None
    clock.advance(11)
    assert kb.expire() is None


# -- across a restart -------------------------------------------------------------------------


def test_expiry_survives_a_restart(data_dir: Path, clock: FakeClock) -> None:
    settings = CoreSettings(data_dir=data_dir)
    with KnowledgeBase(settings, clock=clock) as kb:
        kb.add(["CUP isOn TABLE"], lifespan_s=10)
        kb.add(["BOOK isOn TABLE"])
        deadline = kb.next_expiry()
    assert deadline == clock.now() + 10

    with KnowledgeBase(settings, clock=clock) as kb:
        assert kb.next_expiry() == deadline
        assert kb.check(["CUP isOn TABLE"])
        clock.advance(11)
        assert not kb.check(["CUP isOn TABLE"])
        assert not kb.check(["CUP isAt TABLE"])
        assert kb.check(["BOOK isOn TABLE"])


def test_a_statement_that_expired_while_the_server_was_down_is_gone_after_the_restart(
    data_dir: Path, clock: FakeClock
) -> None:
    settings = CoreSettings(data_dir=data_dir)
    with KnowledgeBase(settings, clock=clock) as kb:
        kb.add(["CUP isOn TABLE"], memory=Memory.SHORTTERM)

    clock.advance(60)

    with KnowledgeBase(settings, clock=clock) as kb:
        assert kb.find(["?x isOn TABLE"]) == []
        assert not kb.check(["CUP isAt TABLE"])
        assert [e.kind for e in kb.history(about="CUP")] == [ChangeKind.ADDED, ChangeKind.REMOVED]
        assert kb.next_expiry() is None

    with KnowledgeBase(settings, clock=clock) as kb:  # and the retraction itself was durable
        assert kb.next_expiry() is None
        assert not kb.check(["CUP isOn TABLE"])


def test_a_statement_made_permanent_stays_permanent_after_a_restart(
    data_dir: Path, clock: FakeClock
) -> None:
    settings = CoreSettings(data_dir=data_dir)
    with KnowledgeBase(settings, clock=clock) as kb:
        kb.add(["CUP isOn TABLE"], lifespan_s=10)
        clock.advance(1)
        kb.add(["CUP isOn TABLE"])

    clock.advance(60)

    with KnowledgeBase(settings, clock=clock) as kb:
        assert kb.next_expiry() is None
        assert kb.check(["CUP isOn TABLE"])


def test_a_moved_deadline_is_kept_across_a_restart(data_dir: Path, clock: FakeClock) -> None:
    settings = CoreSettings(data_dir=data_dir)
    with KnowledgeBase(settings, clock=clock) as kb:
        kb.add(["CUP isOn TABLE"], lifespan_s=10)
        clock.advance(5)
        kb.add(["CUP isOn TABLE"], lifespan_s=100)
        deadline = kb.next_expiry()

    assert deadline == clock.now() + 100
    clock.advance(50)
    with KnowledgeBase(settings, clock=clock) as kb:
        assert kb.next_expiry() == deadline
        assert kb.check(["CUP isOn TABLE"])
