"""Facts as the texts a user reads (``"W_BOX isOn TABLE"``), for the geometry tests."""

from __future__ import annotations

from collections.abc import Iterable

from contracts.facts import Fact, ModelFact, fact_text, parse_fact


def texts(facts: Iterable[ModelFact]) -> set[str]:
    """The statements the facts are on the wire."""
    return {fact_text(f) for f in facts}


def fact(text: str) -> Fact:
    """The geometry fact ``text`` writes."""
    parsed = parse_fact(text)
    assert parsed is not None, f"{text!r} is no geometry fact"
    return parsed


def facts(statements: Iterable[str]) -> frozenset[Fact]:
    """The geometry facts the statements write."""
    return frozenset(map(fact, statements))
