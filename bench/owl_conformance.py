"""OWL 2 RL conformance, this project beside owlrl in the same run: a table by rule family.

Run ``python -m bench.owl_conformance [--cases]``. Each case of :mod:`bench.owl_rl_cases` (ours,
one or more per rule of the profile's tables) is loaded into a fresh model as a user would: its
premise added with ``KnowledgeBase.add``, then its conclusion asked with ``check`` (an
entailment), or the model's ``inconsistencies`` read (an inconsistency case must report one, a
consistency case none; a premise the core refuses at ``add``, an ill-typed literal, counts as
reported). A second column loads the premise's schema (:func:`schema_part`) as the server's
ontology file instead, and adds only the rest: the T-box asserted or loaded. owlrl gets the
same triples in an rdflib graph, closed with ``OWLRL_Semantics``: an entailment must be in the
closure, an inconsistency must leave an error message. ``--cases`` also prints each case's
outcome.

The cases are this project's own, labelled so, not the W3C OWL 2 test suite, and so are their
figures: they say which rules run, not how the W3C suite would score.
"""

from __future__ import annotations

import argparse
import sys
import tempfile
from collections import defaultdict
from collections.abc import Iterable
from pathlib import Path
from typing import Final

import owlrl
import rdflib
from pyoxigraph import Literal

from bench._table import Table, machine_line, reference
from bench.owl_rl_cases import CASES, Case
from contracts.errors import OroError
from oro_server.exceptions import IllTypedLiteral
from oro_server.grammar import parse_statement, parse_term
from oro_server.kb import KnowledgeBase
from oro_server.namespaces import OWL, RDF, RDFS
from oro_server.rdflib_store import to_rdflib
from oro_server.settings import CoreSettings
from oro_server.types import Triple

_ERROR = rdflib.URIRef("http://www.daml.org/2002/03/agents/agent-ont#ErrorMessage")


def run_ours(kb: KnowledgeBase, model: str, case: Case) -> bool:
    """Whether this project passes the case, in a fresh model of ``kb``."""
    kb.create_model(model)
    try:
        kb.add(list(case.premise), models=model)
    except OroError:
        # the core refused the premise (an ill-typed literal): the clash is reported at add
        return case.kind == "inconsistency"
    if case.kind == "entailment":
        return kb.check(list(case.conclusion), model=model)
    found = bool(kb.inconsistencies(model=model))
    return found if case.kind == "inconsistency" else not found


#: predicates, and classes of ``rdf:type``, whose triples are schema (an ontology's)
_SCHEMA_PREDICATES: Final = frozenset(
    [RDFS + n for n in ("subClassOf", "subPropertyOf", "domain", "range")]
    + [RDF + n for n in ("first", "rest")]
    + [
        OWL + n
        for n in (
            "equivalentClass",
            "equivalentProperty",
            "inverseOf",
            "disjointWith",
            "propertyDisjointWith",
            "onProperty",
            "someValuesFrom",
            "allValuesFrom",
            "hasValue",
            "maxCardinality",
            "maxQualifiedCardinality",
            "onClass",
            "intersectionOf",
            "unionOf",
            "complementOf",
            "oneOf",
            "propertyChainAxiom",
            "hasKey",
            "members",
            "distinctMembers",
        )
    ]
)
_SCHEMA_CLASSES: Final = frozenset(
    OWL + n
    for n in (
        "Class",
        "ObjectProperty",
        "DatatypeProperty",
        "FunctionalProperty",
        "InverseFunctionalProperty",
        "TransitiveProperty",
        "SymmetricProperty",
        "AsymmetricProperty",
        "IrreflexiveProperty",
        "AllDifferent",
        "AllDisjointClasses",
        "AllDisjointProperties",
    )
)


def schema_part(case: Case) -> tuple[list[Triple], list[str]]:
    """The premise split: its schema triples (what an ontology file would hold), and the other
    statements (facts about individuals)."""
    schema: list[Triple] = []
    facts: list[str] = []
    for text in case.premise:
        try:
            t = parse_statement(text)
        except IllTypedLiteral:
            facts.append(text)
            continue
        p, o = t[1].value, t[2]
        if p in _SCHEMA_PREDICATES or (p == RDF + "type" and o.value in _SCHEMA_CLASSES):
            schema.append(t)
        else:
            facts.append(text)
    return schema, facts


def run_ours_loaded(case: Case, directory: Path) -> bool:
    """Whether this project passes the case with the premise's schema loaded as the ontology
    (a new knowledge base, the file its one ontology) and the rest added to ``myself``."""
    schema, facts = schema_part(case)
    path = directory / "ontology.nt"
    path.write_text("".join(f"{s} {p} {o} .\n" for s, p, o in schema), encoding="utf-8")
    settings = CoreSettings(load_commonsense=False, ontology_files=(path,))
    with KnowledgeBase(settings) as kb:
        try:
            if facts:
                kb.add(facts)
        except OroError:
            return case.kind == "inconsistency"
        if case.kind == "entailment":
            return kb.check(list(case.conclusion))
        found = bool(kb.inconsistencies())
        return found if case.kind == "inconsistency" else not found


def _graph(statements: Iterable[str]) -> rdflib.Graph:
    graph = rdflib.Graph()
    for text in statements:
        try:
            s, p, o = parse_statement(text)
        except IllTypedLiteral as error:
            # the grammar refuses it; owlrl is given it as written
            subject, predicate, _ = text.split(" ", 2)
            datatype = parse_term(str(error.detail["datatype"]))
            s, p = parse_term(subject), parse_term(predicate)
            o = Literal(str(error.detail["value"]), datatype=datatype)  # type: ignore[arg-type]
        graph.add((to_rdflib(s), to_rdflib(p), to_rdflib(o)))
    return graph


def run_owlrl(case: Case) -> bool:
    """Whether owlrl passes the case."""
    graph = _graph(case.premise)
    owlrl.DeductiveClosure(owlrl.OWLRL_Semantics).expand(graph)
    if case.kind == "entailment":
        return all(t in graph for t in _graph(case.conclusion))
    found = any(True for _ in graph.subjects(rdflib.RDF.type, _ERROR))
    return found if case.kind == "inconsistency" else not found


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--cases", action="store_true", help="print each case's outcome too")
    args = parser.parse_args(argv)

    kb = KnowledgeBase(CoreSettings(load_commonsense=False))
    outcomes: list[tuple[Case, tuple[bool, bool, bool]]] = []
    with tempfile.TemporaryDirectory() as directory:
        for i, case in enumerate(CASES):
            passed = (
                run_ours(kb, f"case{i}", case),
                run_ours_loaded(case, Path(directory)),
                run_owlrl(case),
            )
            outcomes.append((case, passed))
            print(f"{case.rule}: asserted, loaded, owlrl {passed}", file=sys.stderr)
    kb.close()

    print(machine_line(["owlrl", "rdflib", "pyoxigraph"]))
    print(reference())
    print(f"cases: this project's own ({len(CASES)}, bench/owl_rl_cases.py), not a W3C suite")
    by_family: dict[str, list[tuple[bool, bool, bool]]] = defaultdict(list)
    by_kind: dict[str, list[tuple[bool, bool, bool]]] = defaultdict(list)
    for case, passed in outcomes:
        by_family[case.family].append(passed)
        by_kind[case.kind].append(passed)
    columns = ["", "cases", "here, schema asserted", "here, schema loaded", "owlrl (same run)"]
    table = Table(columns, align="lrrrr")
    for name, rows in [*sorted(by_family.items()), *sorted(by_kind.items())]:
        table.add_row(name, *_counts(rows))
    table.add_row("total", *_counts([p for _, p in outcomes]))
    print(table.render())
    only_ours = [c.rule for c, p in outcomes if (p[0] or p[1]) and not p[2]]
    only_theirs = [c.rule for c, p in outcomes if p[2] and not (p[0] or p[1])]
    loaded_only = [c.rule for c, p in outcomes if p[1] and not p[0]]
    print(f"passed here only: {', '.join(only_ours) or 'none'}")
    print(f"passed by owlrl only: {', '.join(only_theirs) or 'none'}")
    print(f"passed here with the schema loaded, not asserted: {', '.join(loaded_only) or 'none'}")
    if args.cases:
        cases = Table(["rule", "family", "kind", "asserted", "loaded", "owlrl"], align="llllll")
        for case, passed in outcomes:
            cases.add_row(case.rule, case.family, case.kind, *map(_mark, passed))
        print(cases.render())
    return 0


def _counts(rows: list[tuple[bool, bool, bool]]) -> list[str]:
    n = len(rows)
    out = [str(n)]
    for column in range(3):
        passed = sum(r[column] for r in rows)
        out.append(f"{passed} ({100 * passed // n} %)")
    return out


def _mark(passed: bool) -> str:
    return "pass" if passed else "FAIL"


if __name__ == "__main__":
    raise SystemExit(main())
