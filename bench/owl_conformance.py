"""OWL 2 RL conformance, this project beside owlrl in the same run: a table by rule family.

Run ``python -m bench.owl_conformance [--cases]``. Each case of :mod:`bench.owl_rl_cases` (ours,
one or more per rule of the profile's tables) is loaded into a fresh model as a user would: its
premise added with ``KnowledgeBase.add``, then its conclusion asked with ``check`` (an
entailment), or the model's ``inconsistencies`` read (an inconsistency case must report one, a
consistency case none; a premise the core refuses at ``add``, an ill-typed literal, counts as
reported). owlrl gets the same triples in an rdflib graph, closed with ``OWLRL_Semantics``: an
entailment must be in the closure, an inconsistency must leave an error message. ``--cases``
also prints each case's outcome.

Why not the W3C OWL 2 test cases: no copy was reachable in a form this bench can take in.
No package on the registries this machine reaches was found to bundle them (the PyPI list in
the environment's package lists has none by name; the installed owlrl 7.6.2 ships no test
data). The search tool's index holds a verbatim copy of the W3C export (``approved/all.rdf``,
2,100,744 bytes, 355 approved cases, redistributed in a public repository under the W3C
Document License) and pages of the RDF-Based Semantics suite (about 300 OWL 2 RL cases), but
only through a reader of 16,000 characters a call, which cannot bring megabytes into this
tree; nothing else beyond the package registries is reached. The cases here are ours,
labelled so, and so are their figures: they say which rules run, not how the W3C suite would
score.
"""

from __future__ import annotations

import argparse
import sys
from collections import defaultdict
from collections.abc import Iterable

import owlrl
import rdflib
from pyoxigraph import Literal

from bench._table import Table, machine_line
from bench.owl_rl_cases import CASES, Case
from contracts.errors import OroError
from oro_server.exceptions import IllTypedLiteral
from oro_server.grammar import parse_statement, parse_term
from oro_server.kb import KnowledgeBase
from oro_server.rdflib_store import to_rdflib
from oro_server.settings import CoreSettings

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
    outcomes: list[tuple[Case, bool, bool]] = []
    for i, case in enumerate(CASES):
        ours = run_ours(kb, f"case{i}", case)
        theirs = run_owlrl(case)
        outcomes.append((case, ours, theirs))
        print(f"{case.rule}: ours {ours}, owlrl {theirs}", file=sys.stderr)

    print(machine_line(["owlrl", "rdflib", "pyoxigraph"]))
    print(f"cases: this project's own ({len(CASES)}, bench/owl_rl_cases.py), not a W3C suite")
    by_family: dict[str, list[tuple[bool, bool]]] = defaultdict(list)
    by_kind: dict[str, list[tuple[bool, bool]]] = defaultdict(list)
    for case, ours, theirs in outcomes:
        by_family[case.family].append((ours, theirs))
        by_kind[case.kind].append((ours, theirs))
    table = Table(["", "cases", "this project", "owlrl (same run)"], align="lrrr")
    for name, rows in [*sorted(by_family.items()), *sorted(by_kind.items())]:
        table.add_row(name, *_counts(rows))
    table.add_row("total", *_counts([(o, t) for _, o, t in outcomes]))
    print(table.render())
    only_ours = [c.rule for c, o, t in outcomes if o and not t]
    only_theirs = [c.rule for c, o, t in outcomes if t and not o]
    print(f"passed here only: {', '.join(only_ours) or 'none'}")
    print(f"passed by owlrl only: {', '.join(only_theirs) or 'none'}")
    if args.cases:
        cases = Table(["rule", "family", "kind", "this project", "owlrl"], align="lllll")
        for case, ours, theirs in outcomes:
            cases.add_row(case.rule, case.family, case.kind, _mark(ours), _mark(theirs))
        print(cases.render())
    kb.close()
    return 0


def _counts(rows: list[tuple[bool, bool]]) -> tuple[str, str, str]:
    n = len(rows)
    ours = sum(o for o, _ in rows)
    theirs = sum(t for _, t in rows)
    return str(n), f"{ours} ({100 * ours // n} %)", f"{theirs} ({100 * theirs // n} %)"


def _mark(passed: bool) -> str:
    return "pass" if passed else "FAIL"


if __name__ == "__main__":
    raise SystemExit(main())
