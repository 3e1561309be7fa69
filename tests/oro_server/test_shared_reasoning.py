"""Reasoning and event matching shared by models given the same change give each model what
reasoning alone would.

Every test runs the same revisions through two knowledge bases: one as it runs (models given one
change share a reasoning pass), and one whose reasoners cannot be shared (each wrapped, so each
model reasons on its own). Both must hold the same asserted and inferred facts in every model,
report the same changes, and fire the same events, in the same order.
"""

from __future__ import annotations

from collections.abc import Collection, Iterable, Iterator, Mapping, Sequence, Set
from pathlib import Path

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from oro_server.clock import FakeClock
from oro_server.events import Event
from oro_server.grammar import parse_patterns
from oro_server.index import TripleIndex
from oro_server.kb import KnowledgeBase
from oro_server.namespaces import V, oro
from oro_server.reasoner import IncrementalReasoner
from oro_server.settings import CoreSettings
from oro_server.tbox import CompiledTBox
from oro_server.types import Delta, Edit, Inconsistency, Revision, Term, Triple
from tests.oro_server.reasoning_fixtures import TBOX

MODELS = ("myself", "BOB", "PATRICK")
AGENTS = ["PATRICK rdf:type Human", "BOB rdf:type Human"]
#: what every model is watched for: everything, joins through an agent, an agent named
SUBSCRIPTIONS = (
    ["?s ?p ?o"],
    ["?x isNextTo ?y", "?y rdf:type ?c"],
    ["?x isOn ?y", "?x ?p ?z"],
    ["?x ?p BOB"],
)


class OnItsOwn:
    """A reasoner that is no shared one's kind: a model with it always reasons by itself."""

    def __init__(self, tbox: CompiledTBox) -> None:
        self._inner = IncrementalReasoner(tbox)

    @property
    def tbox(self) -> CompiledTBox:
        return self._inner.tbox

    @property
    def facts(self) -> TripleIndex:
        return self._inner.facts

    @property
    def asserted(self) -> Set[Triple]:
        return self._inner.asserted

    def is_inferred(self, t: Triple) -> bool:
        return self._inner.is_inferred(t)

    def apply(self, add: Collection[Triple], remove: Collection[Triple]) -> tuple[Delta, Delta]:
        return self._inner.apply(add, remove)

    def revert(self, asserted: Delta, inferred: Delta) -> None:
        self._inner.revert(asserted, inferred)

    def inconsistencies(self, among: Iterable[Triple] | None = None) -> list[Inconsistency]:
        return self._inner.inconsistencies(among)


class Twins:
    """The two knowledge bases, revised alike, with a subscription per model in each."""

    def __init__(self, ontology: Path) -> None:
        settings = CoreSettings(ontology_files=(ontology,), belief_depth=1)
        self.shared = KnowledgeBase(settings, clock=FakeClock())
        self.alone = KnowledgeBase(settings, clock=FakeClock(), reasoner=OnItsOwn)
        self.events: dict[str, list[Event]] = {"shared": [], "alone": []}
        for kb, seen in ((self.shared, self.events["shared"]), (self.alone, self.events["alone"])):
            kb.add(AGENTS)  # makes Bob's and Patrick's models; they know it too
            kb.revise_each({m: Edit(add=AGENTS) for m in MODELS[1:]})
            for model in MODELS:
                for patterns in SUBSCRIPTIONS:
                    kb.subscribe(patterns, seen.append, models=model)

    def close(self) -> None:
        self.shared.close()
        self.alone.close()

    def subscribe(self, patterns: Sequence[str], model: str) -> None:
        self.shared.subscribe(patterns, self.events["shared"].append, models=model)
        self.alone.subscribe(patterns, self.events["alone"].append, models=model)

    def revise(self, edits: Mapping[str, Edit]) -> None:
        a = self.shared.revise_each(edits)
        b = self.alone.revise_each(edits)
        assert _changes(a) == _changes(b)
        self.check()

    def check(self) -> None:
        for model in MODELS:
            assert set(self.shared.facts(model=model, inferred=False)) == set(
                self.alone.facts(model=model, inferred=False)
            ), model
            assert set(self.shared.facts(model=model)) == set(self.alone.facts(model=model)), model
        assert [_event(e) for e in self.events["shared"]] == [
            _event(e) for e in self.events["alone"]
        ]

    def families(self) -> list[set[str]]:
        """The families of the shared knowledge base (what the tests must see happen)."""
        return [set(f) for f in self.shared._writer._sharing.families()]


def _changes(revision: Revision) -> list[tuple[str, Delta, Delta]]:
    return [(c.model, c.asserted, c.inferred) for c in revision.changes]


def _event(event: Event) -> tuple[str, int, list[dict[str, str]]]:
    bindings = [{k: str(v) for k, v in b.items()} for b in event.bindings]
    return event.model, event.revision, bindings


#: class expressions that name the agents, keys, cardinalities (the OWL 2 RL class rules);
#: every class named, so that both knowledge bases' facts name the same ones
EXPRESSIONS = """
@prefix : <http://kb.openrobots.org#> .
@prefix owl: <http://www.w3.org/2002/07/owl#> .
@prefix rdf: <http://www.w3.org/1999/02/22-rdf-syntax-ns#> .
@prefix rdfs: <http://www.w3.org/2000/01/rdf-schema#> .
:OwnedByBob a owl:Restriction ; owl:onProperty :hasOwner ; owl:hasValue :BOB .
:BobsThing owl:equivalentClass :OwnedByBob .
:NextToAHuman a owl:Restriction ; owl:onProperty :isNextTo ; owl:someValuesFrom :Human .
:NearAHuman owl:equivalentClass :NextToAHuman .
:OnOneThing a owl:Restriction ; owl:onProperty :isOn ; owl:maxCardinality 1 .
:Solo rdfs:subClassOf :OnOneThing .
:Box owl:hasKey ( :hasId ) .
:PatrickOrA owl:oneOf ( :PATRICK :A ) .
:Pair owl:equivalentClass :PatrickOrA .
:BoxNearAHuman owl:intersectionOf ( :Box :NearAHuman ) .
:Both owl:equivalentClass :BoxNearAHuman .
"""


@pytest.fixture(params=["rules", "expressions"])
def ontology(request: pytest.FixtureRequest, tmp_path_factory: pytest.TempPathFactory) -> Path:
    """The reasoner tests' T-box (every property rule), and one with class expressions, as a
    file for the knowledge base to load."""
    folder = tmp_path_factory.mktemp("tbox")
    rules = "".join(f"{s} {p} {o} .\n" for s, p, o in TBOX)
    if request.param == "rules":
        path = folder / "tbox.nt"
        path.write_text(rules)
        return path
    path = folder / "tbox.ttl"
    path.write_text(rules + EXPRESSIONS)
    return path


@pytest.fixture
def twins(ontology: Path) -> Iterator[Twins]:
    both = Twins(ontology)
    yield both
    both.close()


def _all(*statements: str, remove: Sequence[str] = ()) -> dict[str, Edit]:
    return {m: Edit(add=list(statements), remove=list(remove)) for m in MODELS}


def test_models_given_one_change_share_it_and_each_gets_its_own_inferences(twins: Twins) -> None:
    # the agents are objects here: each model's `myself` gets the facts about its own agent
    twins.revise(_all("CUP isOn TABLE", "CUP isReachableBy BOB", "BOX isNextTo PATRICK"))
    assert twins.families() == [set(MODELS)]
    bob = set(twins.shared.facts(model="BOB"))
    patrick = set(twins.shared.facts(model="PATRICK"))
    assert any("myself" in str(t[0]) and "isNextTo" in str(t[1]) for t in patrick)
    assert not any("myself" in str(t[0]) and "isNextTo" in str(t[1]) for t in bob)
    twins.revise(_all("CUP isOn SHELF", remove=["CUP isOn TABLE", "BOX isNextTo PATRICK"]))
    assert twins.families() == [set(MODELS)]


def test_models_that_diverge_then_reconverge_stay_right_and_share_again(twins: Twins) -> None:
    twins.revise(_all("CUP isOn TABLE"))
    assert twins.families() == [set(MODELS)]
    # Patrick looks away: his model alone keeps the cup on the table
    edits = _all("CUP isOn SHELF", remove=["CUP isOn TABLE"])
    edits["PATRICK"] = Edit(add=["BOOK isOn TABLE"])
    twins.revise(edits)
    assert twins.families() == [{"myself", "BOB"}]
    twins.revise(_all("BOOK isIn BOX"))  # one change for all, but Patrick's state differs
    assert twins.families() == [{"myself", "BOB"}]
    # Bob alone gets nothing this time: the family dissolves, each keeps its own state
    twins.revise({"myself": Edit(add=["PEN isOn TABLE"]), "PATRICK": Edit(add=["PEN isOn TABLE"])})
    assert twins.families() == []
    # everyone ends up believing the same things again, and shares again
    twins.revise(
        {
            "myself": Edit(add=["BOOK isOn TABLE"]),
            "BOB": Edit(add=["BOOK isOn TABLE", "PEN isOn TABLE"]),
            "PATRICK": Edit(add=["CUP isOn SHELF"], remove=["CUP isOn TABLE"]),
        }
    )
    twins.revise(_all("CUP isPartOf TABLE"))
    assert twins.families() == [set(MODELS)]


def test_a_change_to_one_member_alone_takes_it_out_of_its_family(twins: Twins) -> None:
    twins.revise(_all("CUP isOn TABLE"))
    twins.revise({"PATRICK": Edit(add=["CUP isNextTo BOB"])})
    assert twins.families() == [{"myself", "BOB"}]
    twins.revise({"myself": Edit(add=["BOOK isOn CUP"]), "BOB": Edit(add=["BOOK isOn CUP"])})
    twins.revise(_all("PEN isOn BOOK"))
    assert twins.families() == [{"myself", "BOB"}]


def test_a_schema_axiom_asserted_in_one_model_is_reasoned_there_only(twins: Twins) -> None:
    twins.revise(_all("CUP isOn TABLE"))
    edits = _all("X1 rdf:type Box")
    edits["BOB"] = Edit(add=["X1 rdf:type Box", "Box rdfs:subClassOf Furniture"])
    twins.revise(edits)
    twins.revise(_all("X2 rdf:type Box"))  # Bob's T-box is his own: he is no member
    assert all("BOB" not in family for family in twins.families())
    furniture = [t for t in twins.shared.facts(model="BOB") if str(t[2]).endswith("#Furniture>")]
    assert {str(t[0]) for t in furniture} >= {"<http://kb.openrobots.org#X2>"}
    # a schema change given to everyone is reasoned by each model on its own
    twins.revise(_all("Trashbin rdfs:subClassOf Furniture", "X3 rdf:type Trashbin"))
    twins.revise(_all(remove=["Trashbin rdfs:subClassOf Furniture"]))


def test_one_model_with_an_extra_subscription_gets_its_events(twins: Twins) -> None:
    twins.subscribe(["?x isAt ?y", "?y rdf:type PhysicalObject"], "PATRICK")
    twins.subscribe(["myself ?p ?o"], "BOB")
    twins.revise(_all("TABLE rdf:type Table", "CUP isOn TABLE", "CUP isReachableBy BOB"))
    twins.revise(_all("CUP isIn BOX", "BOX rdf:type Box", remove=["CUP isOn TABLE"]))
    assert twins.families() == [set(MODELS)]
    assert len(twins.events["shared"]) > len(MODELS)


def test_a_solution_with_another_support_left_still_holds_for_myself(twins: Twins) -> None:
    # in Patrick's model, `myself` is next to something as long as Patrick is
    twins.subscribe(["?x isNextTo *"], "PATRICK")
    twins.revise(_all("PATRICK isNextTo CUP", "PATRICK isNextTo BOOK"))
    twins.revise(_all(remove=["PATRICK isNextTo CUP"]))
    assert twins.families() == [set(MODELS)]
    # nothing new for ?x (myself and PATRICK still held): the same events as reasoned alone
    twins.revise(_all("PATRICK isNextTo PEN"))


def test_a_member_answers_whether_a_binding_holds_as_reasoning_alone(twins: Twins) -> None:
    twins.revise(_all("CUP isNextTo PATRICK", "BOB isOn TABLE"))
    assert twins.families() == [set(MODELS)]
    me, same, cup, near = oro("myself"), V.sameAs, oro("CUP"), oro("isNextTo")
    patterns = [
        parse_patterns(["?s ?p ?o"]),
        parse_patterns(["?s owl:sameAs ?o"]),
        parse_patterns(["?s isNextTo ?o", "?o rdf:type ?c"]),
    ]
    bindings: list[dict[str, Term]] = [
        {"s": me, "p": same, "o": oro("PATRICK")},
        {"s": oro("PATRICK"), "p": same, "o": me},
        {"s": me, "p": same, "o": oro("BOB")},
        {"s": me, "o": oro("PATRICK")},
        {"s": cup, "p": near, "o": me},
        {"s": me, "p": near, "o": cup},
        {"s": me},
        {"o": me},
    ]
    for model in MODELS:
        for shape in patterns:
            for binding in bindings:
                held = twins.shared._matcher.holds(model, shape, binding)
                assert held == twins.alone._matcher.holds(model, shape, binding), (
                    model,
                    shape,
                    binding,
                )


def test_an_agent_made_the_same_as_something_leaves_the_family(twins: Twins) -> None:
    twins.revise(_all("CUP isOn TABLE"))
    twins.revise(_all("THE_MAN owl:sameAs BOB", "THE_MAN isNextTo CUP"))
    # in Bob's model THE_MAN is myself: that model reasons on its own
    assert twins.families() == [{"myself", "PATRICK"}]
    twins.revise(_all(remove=["THE_MAN owl:sameAs BOB"]))
    twins.revise(_all("X hasOwner BOB", "X hasOwner THE_OWNER"))  # functional: the same again
    twins.revise(_all(remove=["X hasOwner THE_OWNER"]))


def test_a_change_that_names_myself_is_reasoned_by_each_model(twins: Twins) -> None:
    twins.revise(_all("CUP isOn TABLE"))
    twins.revise(_all("myself isNextTo CUP"))
    assert twins.families() == []
    twins.revise(_all(remove=["myself isNextTo CUP"]))
    twins.revise(_all("BOOK isOn TABLE"))
    assert twins.families() == [set(MODELS)]


def test_a_failed_revision_leaves_every_model_as_it_was(twins: Twins) -> None:
    twins.revise(_all("CUP isOn TABLE"))
    for kb in (twins.shared, twins.alone):
        with pytest.raises(Exception, match="inconsistent"):
            kb.revise_each(
                _all("TABLE rdf:type Table", "TABLE rdf:type Human"), refuse_inconsistent=True
            )
    twins.check()
    twins.revise(_all("BOOK isOn TABLE"))


_INDIVIDUALS = ["A", "B", "C", "BOB", "PATRICK", "ROBOT"]
_CLASSES = ["Box", "Human", "Table", "Solo", "Pair", "BobsThing"]
_PROPERTIES = ["isOn", "isIn", "isUnder", "isNextTo", "isPartOf", "hasOwner", "hasId"]
_statement = st.one_of(
    st.builds(
        "{} {} {}".format,
        st.sampled_from(_INDIVIDUALS),
        st.sampled_from(_PROPERTIES),
        st.sampled_from(_INDIVIDUALS),
    ),
    st.builds(
        "{} rdf:type {}".format,
        st.sampled_from(_INDIVIDUALS),
        st.sampled_from(_CLASSES),
    ),
    st.builds(
        "{} owl:sameAs {}".format, st.sampled_from(_INDIVIDUALS), st.sampled_from(_INDIVIDUALS)
    ),
    st.sampled_from(
        ["myself isNextTo A", "Box rdfs:subClassOf Table", "isOn rdfs:subPropertyOf isNextTo"]
    ),
)
_change = st.tuples(st.lists(_statement, max_size=4), st.lists(_statement, max_size=3))
#: what each model gets at a step: the common change, its own, or nothing
_fate = st.sampled_from(["common", "common", "common", "own", "none"])


@settings(
    max_examples=60,
    deadline=None,
    suppress_health_check=[HealthCheck.too_slow, HealthCheck.function_scoped_fixture],
)
@given(
    st.lists(st.tuples(_change, st.tuples(*[_fate] * len(MODELS)), _change), min_size=1, max_size=8)
)
def test_any_revisions_give_every_model_what_it_would_reason_alone(
    ontology: Path,
    steps: list[tuple[tuple[list[str], list[str]], tuple[str, ...], tuple[list[str], list[str]]]],
) -> None:
    twins = Twins(ontology)
    try:
        for (add, remove), fates, (own_add, own_remove) in steps:
            edits = {}
            for model, fate in zip(MODELS, fates, strict=True):
                if fate == "common":
                    edits[model] = Edit(add=add, remove=remove)
                elif fate == "own":
                    edits[model] = Edit(add=own_add, remove=own_remove)
            if edits:
                twins.revise(edits)
    finally:
        twins.close()
