"""The bus's events through the knowledge base equal a full evaluation before and after each
revision, over random revisions of several models.

One-pattern subscriptions are delivered from the revision's changes alone, so every path that
makes changes must make exact ones: the incremental reasoner (additions, removals of supported
inferences, T-box axioms told at run time), shared reasoning (families forming, absorbing,
splitting, a change refused as inconsistent undone), lifespans expiring, a model created later,
and a knowledge base reopened from its durable store. Each subscription watches every model,
for every trigger.
"""

from __future__ import annotations

import contextlib
import tempfile
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path

from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from contracts.enums import Trigger
from oro_server import matching
from oro_server.clock import FakeClock
from oro_server.events import Event
from oro_server.exceptions import InconsistentChange
from oro_server.grammar import parse_patterns
from oro_server.kb import KnowledgeBase
from oro_server.models import ALL
from oro_server.queries import build_query
from oro_server.settings import CoreSettings
from oro_server.types import Revision, Term, Triple
from tests.oro_server.reasoning_fixtures import TBOX
from tests.oro_server.test_shared_reasoning import EXPRESSIONS

AGENTS = ["PATRICK rdf:type Human", "BOB rdf:type Human"]
MODELS = ("myself", "BOB", "PATRICK")
NAMES = ["A", "B", "BOB", "PATRICK", "myself"]
PROPERTIES = ["isOn", "isIn", "isAt", "isUnder", "isNextTo", "isPartOf", "hasOwner", "likes"]
CLASSES = ["Box", "Container", "Human", "Agent", "Furniture", "Pair", "Toy", "NearAHuman"]
#: T-box axioms a model may be told at run time
AXIOMS = [
    "Box rdfs:subClassOf Container",
    "Toy rdfs:subClassOf Box",
    "likes rdfs:subPropertyOf isNextTo",
    "likes rdf:type owl:TransitiveProperty",
    "isAt owl:inverseOf hosts",
    "Toy owl:equivalentClass Pair",
]

fact = st.one_of(
    st.builds(
        lambda s, p, o: f"{s} {p} {o}",
        st.sampled_from(NAMES),
        st.sampled_from(PROPERTIES),
        st.sampled_from(NAMES),
    ),
    st.builds(lambda s, c: f"{s} rdf:type {c}", st.sampled_from(NAMES), st.sampled_from(CLASSES)),
    st.sampled_from(AXIOMS),
)
slot = st.sampled_from(["?x", "?y", "*"])
term = st.one_of(slot, st.sampled_from(NAMES))
pattern = st.one_of(
    st.builds(
        lambda s, p, o: f"{s} {p} {o}",
        term,
        st.one_of(st.sampled_from(["?p", "*"]), st.sampled_from([*PROPERTIES, "rdfs:subClassOf"])),
        term,
    ),
    st.builds(lambda s, c: f"{s} rdf:type {c}", term, st.one_of(slot, st.sampled_from(CLASSES))),
)
targets = st.lists(st.sampled_from(MODELS), min_size=1, max_size=3, unique=True)
operation = st.one_of(
    st.tuples(
        st.just("add"), targets, st.lists(fact, min_size=1, max_size=3), st.sampled_from([None, 5])
    ),
    st.tuples(st.just("refused?"), targets, st.lists(fact, min_size=1, max_size=3), st.none()),
    st.tuples(st.just("remove"), targets, st.lists(fact, min_size=1, max_size=3), st.none()),
    st.tuples(st.just("remove"), targets, st.just(["?s ?p ?o"]), st.none()),
    st.tuples(st.just("expire"), st.just([]), st.just([]), st.none()),
    st.tuples(st.just("create"), st.just([]), st.just([]), st.none()),
    st.tuples(st.just("delete"), st.just([]), st.just([]), st.none()),
    st.tuples(st.just("reopen"), st.just([]), st.just([]), st.none()),
)

_Keys = set[frozenset[tuple[str, Term]]]


@dataclass
class Watch:
    patterns: list[str]
    trigger: Trigger
    events: list[Event] = field(default_factory=list)


#: a nested commit: the models it edits, whether it adds (or removes), its statements
Nested = tuple[list[str], bool, list[str]]


class Harness:
    """A durable knowledge base, its subscriptions, and the full evaluations to compare with.

    The first subscription (``?s ?p ?o`` on every model) commits ``nested`` from its callback
    at the first event of an operation: every other subscription, visited after it, then
    catches up with both revisions in one event, which must be what full evaluations before
    and after the operation give."""

    def __init__(
        self, folder: Path, subscriptions: Sequence[list[str]], nested: Nested | None = None
    ) -> None:
        ontology = folder / "tbox.ttl"
        ontology.write_text("".join(f"{s} {p} {o} .\n" for s, p, o in TBOX) + EXPRESSIONS)
        self.settings = CoreSettings(
            data_dir=folder / "kb", ontology_files=(ontology,), belief_depth=2
        )
        self.clock = FakeClock()
        self.subscriptions = subscriptions
        self.nested = nested
        self.nesting = False
        self.kb = KnowledgeBase(self.settings, clock=self.clock)
        self.kb.add(AGENTS)
        self.kb.revise(add=AGENTS, models=list(MODELS[1:]))
        self.watches: list[Watch] = []
        self.subscribe()

    def commit_nested(self, event: Event) -> None:
        if self.nested is None or self.nesting:
            return
        self.nesting = True
        models, add, statements = self.nested
        if add:
            self.kb.revise(add=statements, models=models)
        else:
            self.kb.revise(remove=statements, models=models)

    def subscribe(self) -> None:
        self.kb.subscribe(["?s ?p ?o"], self.commit_nested, models=ALL)
        self.watches = []
        for patterns in self.subscriptions:
            for trigger in Trigger:
                watch = Watch(patterns, trigger)
                self.kb.subscribe(patterns, watch.events.append, models=ALL, trigger=trigger)
                self.watches.append(watch)

    def reopen(self) -> None:
        self.kb.close()
        self.kb = KnowledgeBase(self.settings, clock=self.clock)
        self.subscribe()

    def full(self, model: str, patterns: list[str]) -> _Keys:
        query = build_query(parse_patterns(patterns), None, ())
        view = self.kb._view(self.kb._registry.get(model))
        rows = matching.solutions(view, query.patterns, query.variables)
        return {frozenset(row.items()) for row in rows}

    def facts(self) -> dict[str, set[Triple]]:
        """Every model's own facts (its reasoner's: asserted and inferred, no T-box)."""
        return {m: set(self.kb._registry.get(m).reasoner.facts) for m in self.kb.models()}

    def state(self) -> dict[tuple[int, str], _Keys]:
        return {
            (i, model): self.full(model, watch.patterns)
            for i, watch in enumerate(self.watches)
            for model in self.kb.models()
        }

    def run(self, kind: str, models: list[str], statements: list[str], life: int | None) -> None:
        before = self.state()
        held = self.facts()
        for watch in self.watches:
            watch.events.clear()
        self.nesting = False
        revisions: list[Revision] = []
        self.kb.add_revision_listener(revisions.append)
        if kind == "add":
            self.kb.revise(add=statements, models=models, lifespan_s=life)
        elif kind == "remove":
            self.kb.revise(remove=statements, models=models)
        elif kind == "refused?":  # nothing changes when the change makes a model inconsistent
            with contextlib.suppress(InconsistentChange):
                self.kb.revise(add=statements, models=models, refuse_inconsistent=True)
        elif kind == "expire":
            self.clock.advance(6)
            self.kb.expire()
        elif kind == "create":
            self.kb.create_model("BOB~PATRICK")
        elif kind == "delete" and self.kb.has_model("BOB~PATRICK"):
            self.kb.delete_model("BOB~PATRICK")
        self.kb.remove_revision_listener(revisions.append)
        assert len(revisions) <= 2  # the operation's, and a nested one
        # each revision's changes are exact: what one says appeared did not hold, and so on
        for revision in sorted(revisions, key=lambda r: r.number):
            for change in revision.changes:
                facts = held.setdefault(change.model, set())
                assert facts.isdisjoint(change.visible_added), (kind, change.model)
                assert change.visible_removed <= facts, (kind, change.model)
                facts |= change.visible_added
                facts -= change.visible_removed
        now_held = self.facts()
        assert {m: held.get(m, set()) for m in now_held} == now_held, kind
        after = self.state()
        for i, watch in enumerate(self.watches):
            fired: dict[str, list[_Keys]] = {}
            for event in watch.events:
                fired.setdefault(event.model, []).append(
                    {frozenset(b.items()) for b in event.bindings}
                )
            for model in self.kb.models():
                was, now = before.get((i, model), set()), after[(i, model)]
                if watch.trigger is Trigger.NEW_MATCHES:
                    expected = [now - was] if now - was else []
                elif watch.trigger is Trigger.BECOMES_TRUE:
                    expected = [now] if now and not was else []
                else:
                    expected = [set()] if was and not now else []
                assert fired.get(model, []) == expected, (kind, watch, model, was, now)


nested = st.one_of(
    st.none(), st.tuples(targets, st.booleans(), st.lists(fact, min_size=1, max_size=3))
)


@settings(max_examples=100, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(
    st.lists(st.lists(pattern, min_size=1, max_size=2), min_size=1, max_size=3),
    st.lists(operation, min_size=1, max_size=8),
    nested,
)
def test_every_event_is_what_full_evaluations_before_and_after_give(
    subscriptions: list[list[str]],
    operations: list[tuple[str, list[str], list[str], int | None]],
    nested: Nested | None,
) -> None:
    with tempfile.TemporaryDirectory() as folder:
        harness = Harness(Path(folder), subscriptions, nested)
        try:
            for kind, models, statements, life in operations:
                if kind == "reopen":
                    harness.reopen()
                else:
                    harness.run(kind, models, statements, life)
        finally:
            harness.kb.close()


def test_a_model_reopened_with_no_assertions_reports_only_what_its_first_change_makes(
    tmp_path: Path,
) -> None:
    harness = Harness(tmp_path, [["?x rdf:type Pair"]])
    try:
        harness.run("remove", ["BOB"], ["?s ?p ?o"], None)
        assert not harness.kb._registry.get("BOB").reasoner.asserted
        harness.reopen()
        harness.run("add", ["BOB"], ["A isOn B"], None)
    finally:
        harness.kb.close()


def test_a_nested_commit_is_caught_up_with_in_one_event(tmp_path: Path) -> None:
    harness = Harness(
        tmp_path,
        [["?x isOn ?y"], ["?x isOn *"], ["?x rdf:type Box"]],
        (["myself"], True, ["B isOn A", "A rdf:type Toy"]),
    )
    try:
        harness.run("add", ["myself", "BOB"], ["A likes B", "A isOn B"], None)
        harness.run("remove", ["myself"], ["A isOn B", "A likes B"], None)
        harness.run("add", ["myself"], ["A likes B"], None)
    finally:
        harness.kb.close()


def test_a_change_refused_in_a_family_leaves_the_next_changes_exact(tmp_path: Path) -> None:
    harness = Harness(tmp_path, [["?x rdf:type Agent"], ["?x rdf:type *"]])
    every = list(MODELS)
    try:
        harness.run("add", every, ["A isOn B"], None)
        revision = harness.kb.revision
        harness.run("refused?", every, ["A rdf:type Human", "A rdf:type Furniture"], None)
        assert harness.kb.revision == revision  # refused: nothing changed
        harness.run("add", every, ["A rdf:type Human"], None)
        assert [set(f) for f in harness.kb._writer._sharing.families()] == [set(MODELS)]
        harness.run("remove", every, ["A rdf:type Human"], None)
    finally:
        harness.kb.close()
