"""Durability: a knowledge base on a data directory comes back whole, and never half-applied.

- closing and reopening brings back every model, fact, inference, label and the history, and the
  revision numbers go on from where they were;
- a restart with another ontology re-derives the inferences of the old facts;
- a process killed with SIGKILL in the middle of a stream of additions loses none it acknowledged;
- a commit that fails in the store leaves memory exactly as it was.
"""

from __future__ import annotations

import os
import select
import signal
import subprocess
import sys
import textwrap
import time
from collections.abc import Callable, Iterator, Mapping, Sequence
from pathlib import Path

import pytest

from contracts.enums import Trigger
from oro_server.clock import FakeClock
from oro_server.events import Event
from oro_server.exceptions import StorageError
from oro_server.grammar import parse_statement
from oro_server.kb import KnowledgeBase
from oro_server.namespaces import V, oro
from oro_server.oxigraph_store import OxigraphStore
from oro_server.settings import CoreSettings
from oro_server.store import QueryResult, Store, Transaction, asserted_graph
from oro_server.types import NamedNode, Revision, Triple

W_BOX, TABLE, SHELF, KITCHEN, CUP = (
    oro("W_BOX"),
    oro("TABLE"),
    oro("SHELF"),
    oro("KITCHEN"),
    oro("CUP"),
)
IS_ON, IS_AT, IS_UNDER, IS_IN = oro("isOn"), oro("isAt"), oro("isUnder"), oro("isIn")
PROJECT_ROOT = Path(__file__).resolve().parents[2]


def snapshot(kb: KnowledgeBase) -> dict[str, object]:
    """Everything a client can see of every model (a subscription excepted)."""
    state: dict[str, object] = {"models": kb.models(), "next_expiry": kb.next_expiry()}
    for model in kb.models():
        state[model] = (
            set(kb.facts(model=model)),
            set(kb.facts(model=model, inferred=False)),
            kb.history(model=model),
            sorted(
                (str(r["s"]), str(r["p"]), str(r["o"])) for r in kb.find(["?s ?p ?o"], model=model)
            ),
            kb.inconsistencies(model=model),
        )
    return state


def facts_of(kb: KnowledgeBase, model: str = "myself") -> set[Triple]:
    return set(kb.facts(model=model))


# -- close and reopen -------------------------------------------------------------------------


def fill(kb: KnowledgeBase, clock: FakeClock) -> None:
    kb.add(
        [
            "W_BOX rdf:type Box",
            "W_BOX isOn TABLE",
            'W_BOX rdfs:label "blue box"@en',
            "TABLE rdf:type Table",
            "PATRICK rdf:type Human",
        ]
    )
    clock.advance(5)
    kb.add(["W_BOX isIn KITCHEN", 'W_BOX rdfs:label "the box"@en'], models="PATRICK")
    clock.advance(5)
    kb.revise(remove=["W_BOX isOn TABLE"], add=["W_BOX isOn SHELF"])
    kb.create_model("ANNA")


def test_everything_comes_back_after_a_restart(data_dir: Path, clock: FakeClock) -> None:
    settings = CoreSettings(data_dir=data_dir)
    with KnowledgeBase(settings, clock=clock) as kb:
        fill(kb, clock)
        kb.add(["CUP isOn TABLE"], lifespan_s=1000)
        before = snapshot(kb)

    with KnowledgeBase(settings, clock=clock) as kb:
        assert snapshot(kb) == before
        assert kb.models() == ["myself", "PATRICK", "ANNA"]


def test_asserted_and_inferred_facts_come_back_in_each_model(
    data_dir: Path, clock: FakeClock
) -> None:
    settings = CoreSettings(data_dir=data_dir)
    with KnowledgeBase(settings, clock=clock) as kb:
        fill(kb, clock)

    with KnowledgeBase(settings, clock=clock) as kb:
        asserted = set(kb.facts(inferred=False))
        assert (W_BOX, IS_ON, SHELF) in asserted
        assert (W_BOX, IS_ON, TABLE) not in asserted
        assert (W_BOX, IS_AT, SHELF) not in asserted  # inferred, not asserted...
        assert (W_BOX, IS_AT, SHELF) in facts_of(kb)  # ...but there
        assert kb.find(["?x isUnder W_BOX"]) == [{"x": SHELF}]
        assert kb.check(["W_BOX rdf:type Container", "PATRICK rdf:type Agent"])
        # PATRICK's beliefs are his own
        assert kb.find(["W_BOX isAt ?where"], model="PATRICK") == [{"where": KITCHEN}]
        assert not kb.check(["W_BOX isIn KITCHEN"])
        assert kb.check(["myself owl:sameAs PATRICK"], model="PATRICK")
        assert kb.facts(model="ANNA", inferred=False) == [(V.myself, V.sameAs, oro("ANNA"))]


def test_labels_and_lookups_come_back(data_dir: Path, clock: FakeClock) -> None:
    settings = CoreSettings(data_dir=data_dir)
    with KnowledgeBase(settings, clock=clock) as kb:
        fill(kb, clock)

    with KnowledgeBase(settings, clock=clock) as kb:
        assert kb.label("W_BOX") == "blue box"
        assert kb.label("W_BOX", model="PATRICK") == "the box"
        assert (W_BOX, "instance") in {(t, k.value) for t, k in kb.lookup("blue box")}
        assert oro("Box") in kb.classes_of("W_BOX", direct=True)


def test_the_history_comes_back_and_answers_finds_in_the_past(
    data_dir: Path, clock: FakeClock
) -> None:
    settings = CoreSettings(data_dir=data_dir)
    start = clock.now()
    with KnowledgeBase(settings, clock=clock) as kb:
        fill(kb, clock)
        history = {model: kb.history(model=model) for model in kb.models()}

    clock.advance(100)
    with KnowledgeBase(settings, clock=clock) as kb:
        assert {model: kb.history(model=model) for model in kb.models()} == history
        assert kb.find_at(start, ["W_BOX isOn ?where"]) == [{"where": TABLE}]
        assert kb.find_at(start, ["W_BOX isAt ?where"]) == [{"where": TABLE}]
        assert kb.find_at(start, ["W_BOX isAt ?where"], model="PATRICK") == []
        assert kb.find_at(start + 5, ["W_BOX isAt ?where"], model="PATRICK") == [{"where": KITCHEN}]


def test_revision_numbers_go_on_after_a_restart(data_dir: Path, clock: FakeClock) -> None:
    settings = CoreSettings(data_dir=data_dir)
    with KnowledgeBase(settings, clock=clock) as kb:
        fill(kb, clock)
        last = kb.add(["CUP isOn TABLE"]).number

    with KnowledgeBase(settings, clock=clock) as kb:
        again = kb.add(["CUP isOn TABLE"])  # nothing new: no revision
        assert again.number == last
        following = kb.add(["CUP rdf:type Box"]).number
        assert following == last + 1
        assert kb.history(about="CUP")[-1].revision == following

    with KnowledgeBase(settings, clock=clock) as kb:
        assert kb.add(["BOOK isOn TABLE"]).number == following + 1


def test_history_times_stay_in_order_when_the_clock_restarts_earlier(
    data_dir: Path, clock: FakeClock
) -> None:
    settings = CoreSettings(data_dir=data_dir)
    with KnowledgeBase(settings, clock=clock) as kb:
        fill(kb, clock)

    with KnowledgeBase(settings, clock=FakeClock()) as kb:  # back to the start time
        kb.add(["CUP isOn TABLE"])
        times = [e.time for e in kb.history()]

    assert times == sorted(times)


def test_a_reopened_knowledge_base_with_nothing_in_it_has_only_its_own_model(
    data_dir: Path, clock: FakeClock
) -> None:
    settings = CoreSettings(data_dir=data_dir)
    with KnowledgeBase(settings, clock=clock) as kb:
        first = snapshot(kb)

    with KnowledgeBase(settings, clock=clock) as kb:
        assert snapshot(kb) == first
        assert kb.models() == ["myself"]


def test_a_deleted_model_stays_deleted_after_a_restart(data_dir: Path, clock: FakeClock) -> None:
    settings = CoreSettings(data_dir=data_dir)
    with KnowledgeBase(settings, clock=clock) as kb:
        fill(kb, clock)
        kb.delete_model("ANNA")

    with KnowledgeBase(settings, clock=clock) as kb:
        assert kb.models() == ["myself", "PATRICK"]


def test_a_second_knowledge_base_cannot_open_a_data_dir_in_use(
    data_dir: Path, clock: FakeClock
) -> None:
    settings = CoreSettings(data_dir=data_dir)
    with KnowledgeBase(settings, clock=clock) as kb:
        kb.add(["CUP isOn TABLE"])
        with pytest.raises(StorageError):
            KnowledgeBase(settings, clock=clock)
        assert kb.check(["CUP isOn TABLE"])


# -- a restart with another ontology ----------------------------------------------------------


def test_a_restart_with_an_extra_ontology_rederives_the_inferences_of_old_facts(
    data_dir: Path, tmp_path: Path, clock: FakeClock
) -> None:
    extra = tmp_path / "mugs.ttl"
    extra.write_text(
        "@prefix oro: <http://kb.openrobots.org#> .\n"
        "@prefix rdfs: <http://www.w3.org/2000/01/rdf-schema#> .\n"
        "oro:Mug rdfs:subClassOf oro:Container .\n",
        encoding="utf-8",
    )
    plain = CoreSettings(data_dir=data_dir)
    with KnowledgeBase(plain, clock=clock) as kb:
        kb.add(["CUP rdf:type Mug", "PATRICK rdf:type Human"])
        kb.add(["CUP rdf:type Mug"], models="PATRICK")
        assert not kb.check(["CUP rdf:type Container"])

    with KnowledgeBase(CoreSettings(data_dir=data_dir, ontology_files=(extra,)), clock=clock) as kb:
        for model in ("myself", "PATRICK"):
            assert (CUP, V.type, oro("Container")) in facts_of(kb, model)
            # the store agrees with memory: a find (SPARQL) sees the new inference
            assert {"c": oro("PhysicalObject")} in kb.find(["CUP rdf:type ?c"], model=model)
        assert kb.find(["?x rdf:type Container"]) == [{"x": CUP}]
        assert kb.find_at(clock.now(), ["?x rdf:type Container"]) == [{"x": CUP}]

    with KnowledgeBase(plain, clock=clock) as kb:  # and without it, the inference is withdrawn
        assert not kb.check(["CUP rdf:type Container"])
        assert kb.find(["?x rdf:type Container"]) == []
        assert kb.check(["CUP rdf:type Mug"])


# -- SIGKILL in the middle of a stream of additions -------------------------------------------

_WRITER = textwrap.dedent(
    """
    import sys
    from pathlib import Path

    from oro_server.kb import KnowledgeBase
    from oro_server.settings import CoreSettings

    kb = KnowledgeBase(CoreSettings(data_dir=Path(sys.argv[1])))
    revision = kb.add(["PATRICK rdf:type Human"])
    print("ACK", revision.number, "myself", "PATRICK rdf:type Human", flush=True)
    for i in range(int(sys.argv[2])):
        model = "PATRICK" if i % 3 == 2 else "myself"
        statement = f"OBJ_{i} isOn TABLE_{i % 5}"
        revision = kb.add([statement], models=model)
        print("ACK", revision.number, model, statement, flush=True)
    print("DONE", flush=True)
    """
)
_ACKS_BEFORE_KILL = 50
_DEADLINE_S = 60.0


def _read_acks(process: subprocess.Popen[bytes], wanted: int, deadline: float) -> list[str]:
    """Lines ``ACK ...`` from the child until ``wanted`` of them, with blocking reads bounded by
    ``deadline`` (``time.monotonic()``); fails the test if the child stops or is too slow."""
    assert process.stdout is not None
    fd = process.stdout.fileno()
    buffer = b""
    acks: list[str] = []
    while len(acks) < wanted:
        remaining = deadline - time.monotonic()
        if remaining <= 0:
            pytest.fail(f"only {len(acks)} acknowledgements within {_DEADLINE_S} s")
        ready, _, _ = select.select([fd], [], [], remaining)
        if not ready:
            continue  # the deadline check above ends the loop
        chunk = os.read(fd, 65536)
        if not chunk:
            pytest.fail(f"the writer exited after {len(acks)} acknowledgements")
        buffer += chunk
        *lines, buffer = buffer.split(b"\n")
        for line in lines:
            text = line.decode()
            if text == "DONE":
                pytest.fail("the writer finished before it could be killed")
            if text.startswith("ACK "):
                acks.append(text)
    return acks


def test_every_acknowledged_addition_survives_a_sigkill(data_dir: Path, tmp_path: Path) -> None:
    stderr_path = tmp_path / "writer.stderr"
    with stderr_path.open("wb") as stderr:
        process = subprocess.Popen(
            [sys.executable, "-c", _WRITER, str(data_dir), "100000"],
            stdout=subprocess.PIPE,
            stderr=stderr,
            cwd=PROJECT_ROOT,
            bufsize=0,
        )
    try:
        try:
            acks = _read_acks(process, _ACKS_BEFORE_KILL, time.monotonic() + _DEADLINE_S)
        except BaseException:
            print(stderr_path.read_text(encoding="utf-8", errors="replace"), file=sys.stderr)
            raise
        os.kill(process.pid, signal.SIGKILL)
        assert process.wait(timeout=_DEADLINE_S) == -signal.SIGKILL
    finally:
        if process.poll() is None:
            process.kill()
            process.wait(timeout=_DEADLINE_S)
        assert process.stdout is not None
        process.stdout.close()

    acknowledged: list[tuple[int, str, Triple]] = []
    for line in acks:
        _, revision, model, statement = line.split(" ", 3)
        acknowledged.append((int(revision), model, parse_statement(statement)))
    numbers = [number for number, _, _ in acknowledged]
    assert numbers == sorted(set(numbers)), "revision numbers increase"

    with KnowledgeBase(CoreSettings(data_dir=data_dir), clock=FakeClock(time.time())) as kb:
        assert kb.models()[:2] == ["myself", "PATRICK"]
        facts = {model: facts_of(kb, model) for model in ("myself", "PATRICK")}
        asserted = {
            model: set(kb.facts(model=model, inferred=False)) for model in ("myself", "PATRICK")
        }
        history = {
            model: {(e.revision, e.triple) for e in kb.history(model=model)}
            for model in ("myself", "PATRICK")
        }
        # what the store answers (SPARQL), not only what memory holds
        located = {
            model: {(row["s"], row["o"]) for row in kb.find(["?s isAt ?o"], model=model)}
            for model in ("myself", "PATRICK")
        }
        missing: list[tuple[int, str, Triple]] = []
        for number, model, triple in acknowledged:
            s, p, o = triple
            if triple not in asserted[model] or (number, triple) not in history[model]:
                missing.append((number, model, triple))
            elif p == IS_ON and (s, IS_AT, o) not in facts[model]:  # its inference
                missing.append((number, model, (s, IS_AT, o)))
            elif p == IS_ON and (o, IS_UNDER, s) not in facts[model]:
                missing.append((number, model, (o, IS_UNDER, s)))
            elif p == IS_ON and (s, o) not in located[model]:
                missing.append((number, model, (s, IS_AT, o)))
        assert missing == []
        assert kb.add(["AFTER isOn TABLE"]).number > numbers[-1]


# -- a commit that fails in the store ---------------------------------------------------------


class FlakyStore:
    """An in-memory :class:`OxigraphStore` whose next commit fails, when told to."""

    def __init__(self) -> None:
        self.inner = OxigraphStore(None)
        self.fail_next_commit = False
        self.commits = 0

    def commit(self, tx: Transaction) -> None:
        if self.fail_next_commit:
            self.fail_next_commit = False
            raise StorageError("disk full (simulated)")
        self.commits += 1
        self.inner.commit(tx)

    def triples(self, graph: NamedNode) -> Iterator[Triple]:
        return self.inner.triples(graph)

    def count(self, graph: NamedNode) -> int:
        return self.inner.count(graph)

    def graphs(self) -> set[NamedNode]:
        return self.inner.graphs()

    def select(
        self,
        query: str,
        default_graphs: Sequence[NamedNode],
        prefixes: Mapping[str, str] | None = None,
        *,
        named_graphs: Sequence[NamedNode] | None = None,
        base_iri: str | None = None,
    ) -> QueryResult:
        return self.inner.select(
            query, default_graphs, prefixes, named_graphs=named_graphs, base_iri=base_iri
        )

    def ask(
        self,
        query: str,
        default_graphs: Sequence[NamedNode],
        prefixes: Mapping[str, str] | None = None,
        *,
        named_graphs: Sequence[NamedNode] | None = None,
        base_iri: str | None = None,
    ) -> bool:
        return self.inner.ask(
            query, default_graphs, prefixes, named_graphs=named_graphs, base_iri=base_iri
        )

    def construct(
        self,
        query: str,
        default_graphs: Sequence[NamedNode],
        prefixes: Mapping[str, str] | None = None,
        *,
        named_graphs: Sequence[NamedNode] | None = None,
        base_iri: str | None = None,
    ) -> list[Triple]:
        return self.inner.construct(
            query, default_graphs, prefixes, named_graphs=named_graphs, base_iri=base_iri
        )

    def close(self) -> None:
        self.inner.close()

    def contents(self) -> dict[NamedNode, set[Triple]]:
        return {graph: set(self.inner.triples(graph)) for graph in self.inner.graphs()}


@pytest.fixture
def flaky() -> FlakyStore:
    return FlakyStore()


@pytest.fixture
def flaky_kb(flaky: FlakyStore, clock: FakeClock) -> Iterator[KnowledgeBase]:
    store: Store = flaky  # it follows the Store protocol
    with KnowledgeBase(CoreSettings(), store=store, clock=clock) as kb:
        kb.add(["W_BOX isOn TABLE", "PATRICK rdf:type Human", "OLD isOn SHELF"])
        kb.add(["SOON isOn TABLE"], lifespan_s=100)
        yield kb


Change = Callable[[KnowledgeBase], Revision]
CHANGES: dict[str, Change] = {
    "add": lambda kb: kb.add(["CUP isOn TABLE", "CUP rdf:type Box"]),
    "add creating an agent's model": lambda kb: kb.add(["ANNA rdf:type Human"]),
    "add to every model": lambda kb: kb.add(["CUP isOn TABLE"], models="all"),
    "add to another model": lambda kb: kb.add(["CUP isOn TABLE"], models="PATRICK"),
    "add with a lifespan": lambda kb: kb.add(["CUP isOn TABLE"], lifespan_s=10),
    "re-add making permanent": lambda kb: kb.add(["SOON isOn TABLE"]),
    "remove": lambda kb: kb.remove(["W_BOX isOn TABLE"]),
    "remove with a wildcard": lambda kb: kb.remove(["?x isOn ?y"]),
    "update": lambda kb: kb.revise(remove=["W_BOX isOn TABLE"], add=["W_BOX isOn SHELF"]),
    "create a model": lambda kb: kb.create_model("BOB"),
}


@pytest.mark.parametrize("change", list(CHANGES.values()), ids=list(CHANGES))
def test_a_failed_commit_leaves_memory_exactly_as_before_and_the_next_change_works(
    flaky_kb: KnowledgeBase, flaky: FlakyStore, change: Change
) -> None:
    kb = flaky_kb
    events: list[Event] = []
    kb.subscribe(["?s ?p ?o"], events.append, models="all")
    kb.subscribe(["?s ?p ?o"], events.append, models="all", trigger=Trigger.BECOMES_FALSE)
    last = kb.add(["MARK isOn TABLE"]).number
    events.clear()
    before, stored = snapshot(kb), flaky.contents()

    flaky.fail_next_commit = True
    with pytest.raises(StorageError):
        change(kb)

    assert snapshot(kb) == before
    assert flaky.contents() == stored
    assert events == []

    revision = change(kb)  # the same change, again: it works now
    assert revision.number == last + 1
    assert snapshot(kb) != before
    assert flaky.contents() != stored


def test_a_failed_commit_of_an_addition_leaves_no_trace_anywhere(
    flaky_kb: KnowledgeBase, flaky: FlakyStore, clock: FakeClock
) -> None:
    kb = flaky_kb
    history = kb.history()
    flaky.fail_next_commit = True

    with pytest.raises(StorageError):
        kb.add(["CUP isOn TABLE", "ANNA rdf:type Human"], lifespan_s=5)

    assert not kb.check(["CUP isOn TABLE"])
    assert not kb.check(["CUP isAt TABLE"])
    assert {row["x"] for row in kb.find(["?x isAt TABLE"])} == {W_BOX, oro("SOON")}
    assert not kb.has_model("ANNA")
    assert kb.history() == history
    assert kb.next_expiry() == clock.now() + 100

    revision = kb.add(["CUP isOn TABLE", "ANNA rdf:type Human"], lifespan_s=5)
    assert revision.created_models == ("ANNA",)
    assert kb.check(["CUP isAt TABLE"])
    assert kb.next_expiry() == clock.now() + 5


def test_a_failed_expiry_leaves_the_statements_due_and_the_next_operation_retracts_them(
    flaky_kb: KnowledgeBase, flaky: FlakyStore, clock: FakeClock
) -> None:
    kb = flaky_kb
    deadline = kb.next_expiry()
    assert deadline is not None
    clock.advance(101)
    flaky.fail_next_commit = True

    with pytest.raises(StorageError):
        kb.expire()

    assert kb.next_expiry() == deadline  # still due, at the same deadline
    assert (oro("SOON"), IS_ON, TABLE) in set(flaky.inner.triples(asserted_graph("myself")))
    revision = kb.expire()
    assert revision is not None
    assert not kb.check(["SOON isOn TABLE"])
    assert kb.next_expiry() is None


def test_a_failed_expiry_before_an_addition_refuses_the_addition_and_loses_nothing(
    flaky_kb: KnowledgeBase, flaky: FlakyStore, clock: FakeClock
) -> None:
    kb = flaky_kb
    clock.advance(101)
    flaky.fail_next_commit = True

    with pytest.raises(StorageError):
        kb.add(["CUP isOn TABLE"])  # retracting SOON first fails: nothing is done

    assert not kb.check(["CUP isOn TABLE"])  # this retracts SOON
    assert not kb.check(["SOON isOn TABLE"])
    kb.add(["CUP isOn TABLE"])
    assert kb.check(["CUP isOn TABLE"])


def test_a_revision_is_one_store_commit(flaky_kb: KnowledgeBase, flaky: FlakyStore) -> None:
    commits = flaky.commits

    kb = flaky_kb
    kb.add(["CUP isOn TABLE", "ANNA rdf:type Human", "CUP rdf:type Box"], models="all")
    kb.revise(remove=["W_BOX isOn TABLE"], add=["W_BOX isOn SHELF"], models="all")

    assert flaky.commits == commits + 2


def test_revision_numbers_never_go_back_when_the_latest_changes_left_with_a_deleted_model(
    data_dir: Path, clock: FakeClock
) -> None:
    settings = CoreSettings(data_dir=data_dir)
    with KnowledgeBase(settings, clock=clock) as kb:
        kb.add(["PATRICK rdf:type Human"])
        for i in range(5):
            last = kb.add([f"OBJ{i} isOn TABLE"], models="PATRICK").number
        kb.delete_model("PATRICK")
    with KnowledgeBase(settings, clock=clock) as again:
        assert again.add(["W_BOX isOn TABLE"]).number > last
