"""The incremental reasoner's closure and deltas, change by change, against a fresh closure.

Each example draws a T-box over the whole profile (the generated ontologies of
:mod:`tests.oro_server.test_owl_rules_owlrl`), loads part of it as the shared ontology, and then
changes the model in steps that add and remove at once: facts, the rest of the T-box told as
schema axioms, and what is asserted already. After each step the closure must be the one a new
model makes of what is asserted, and the reported deltas exactly what became and stopped being
visible: an asserted triple added or removed, an inference new or gone (a triple that moves
between asserted and inferred is reported on both sides); reverting the change (as a failed
revision does) gives back the model as it was.
"""

from __future__ import annotations

from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from pyoxigraph import Literal

from oro_server.namespaces import V
from oro_server.reasoner import IncrementalReasoner
from oro_server.tbox import CompiledTBox
from oro_server.types import Triple
from tests.oro_server.test_owl_rules_owlrl import axiom, cls, fact, person, prop

#: what the generated ontologies of test_owl_rules_owlrl leave out: the hierarchies' other
#: axioms, and properties' domains, ranges and identifying characteristics
_more = st.one_of(
    st.tuples(prop, st.just(V.domain), cls),
    st.tuples(prop, st.just(V.range), cls),
    st.tuples(prop, st.just(V.equivalentProperty), prop),
    st.tuples(cls, st.just(V.equivalentClass), cls),
    st.tuples(
        prop, st.just(V.type), st.sampled_from([V.FunctionalProperty, V.InverseFunctionalProperty])
    ),
).map(lambda t: [t])
ontology = st.lists(axiom(keys=True) | _more, min_size=1, max_size=6).map(
    lambda xs: [t for x in xs for t in x]
)
#: facts as the owlrl comparison draws them, and literal values
fact = fact | st.tuples(person, prop, st.sampled_from([Literal("1"), Literal("2")]))


def _inferred(r: IncrementalReasoner) -> set[Triple]:
    return {t for t in r.facts if r.is_inferred(t)}


@settings(max_examples=150, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(ontology, st.data())
def test_each_change_s_deltas_are_what_became_and_stopped_being_visible(
    tbox: list[Triple], data: st.DataObject
) -> None:
    loaded = tbox[: data.draw(st.integers(0, len(tbox)), label="loaded")]
    told = tbox[len(loaded) :]
    shared = CompiledTBox.compile(loaded)
    reasoner = IncrementalReasoner(shared)
    pool = st.sampled_from(told) | fact if told else fact
    for _ in range(data.draw(st.integers(1, 8), label="steps")):
        held = sorted(reasoner.asserted, key=str)
        gone = st.sampled_from(held) | fact if held else fact
        add = data.draw(st.lists(pool, max_size=4), label="add")
        remove = data.draw(st.lists(gone, max_size=4), label="remove")
        asserted_before = set(reasoner.asserted)
        # the first change reports what the T-box alone entails, as new inferences
        inferred_before = _inferred(reasoner) if reasoner.settled else set()

        facts_before, settled = set(reasoner.facts), reasoner.settled
        asserted, inferred = reasoner.apply(add, remove)
        if settled:  # the first change's report of what the T-box alone entails is not undone
            # undone, the model is as it was (a failed revision reverts its change), then redone
            reasoner.revert(asserted, inferred)
            assert set(reasoner.facts) == facts_before
            assert set(reasoner.asserted) == asserted_before
            assert reasoner.apply(add, remove) == (asserted, inferred)

        fresh = IncrementalReasoner(shared, reasoner.asserted)
        assert set(reasoner.facts) == set(fresh.facts)
        assert set(reasoner.asserted) == (asserted_before - set(remove)) | set(add)
        inferred_after = _inferred(reasoner)
        assert asserted.added == reasoner.asserted - asserted_before
        assert asserted.removed == asserted_before - reasoner.asserted
        assert inferred.added == inferred_after - inferred_before
        assert inferred.removed == inferred_before - inferred_after
