"""The OWL 2 RL conformance bench: its cases load as statements, and it prints its table."""

from __future__ import annotations

from pathlib import Path

import pytest

from bench import owl_conformance
from bench.owl_rl_cases import CASES
from oro_server.grammar import parse_statements
from oro_server.kb import KnowledgeBase
from oro_server.settings import CoreSettings


def test_every_case_is_in_the_statement_syntax() -> None:
    for case in CASES:
        if "ill-typed" in case.rule:
            continue
        assert parse_statements(list(case.premise + case.conclusion)), case.rule
    assert {c.kind for c in CASES} == {"entailment", "inconsistency", "consistency"}
    assert len({c.rule for c in CASES}) == len(CASES)


@pytest.mark.parametrize("rule", ["cax-sco", "cax-dw", "dt-not-type (range)", "dt-eq (functional)"])
def test_a_case_both_reasoners_pass(rule: str) -> None:
    (case,) = [c for c in CASES if c.rule == rule]
    with KnowledgeBase(CoreSettings(load_commonsense=False)) as kb:
        assert owl_conformance.run_ours(kb, "case", case)
    if not rule.startswith("dt-not-type"):  # owlrl does not check literals against ranges
        assert owl_conformance.run_owlrl(case)


def test_a_failing_case_fails() -> None:
    (case,) = [c for c in CASES if c.rule == "cax-sco"]
    wrong = type(case)(case.rule, case.family, "entailment", case.premise, ("a rdf:type C3",))
    with KnowledgeBase(CoreSettings(load_commonsense=False)) as kb:
        assert not owl_conformance.run_ours(kb, "case", wrong)
    assert not owl_conformance.run_owlrl(wrong)


def test_the_schema_loaded_as_the_ontology(tmp_path: Path) -> None:
    (case,) = [c for c in CASES if c.rule == "cax-dw"]
    schema, facts = owl_conformance.schema_part(case)
    assert len(schema) == 1 and facts == ["a rdf:type C1", "a rdf:type C2"]
    assert owl_conformance.run_ours_loaded(case, tmp_path)
    (sco,) = [c for c in CASES if c.rule == "scm-sco"]
    assert owl_conformance.schema_part(sco)[1] == []
    assert owl_conformance.run_ours_loaded(sco, tmp_path)
