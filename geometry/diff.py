"""Fact changes between two frames, per model: only what changed is pushed."""

from __future__ import annotations

from collections.abc import Mapping

from contracts.facts import ModelFact
from geometry.types import FactChanges


def diff(
    before: Mapping[str, frozenset[ModelFact]], after: Mapping[str, frozenset[ModelFact]]
) -> dict[str, FactChanges]:
    """For each model in ``after``: what it gains and loses since ``before`` (models absent
    from ``after`` are left alone: an agent away keeps its beliefs)."""
    changes: dict[str, FactChanges] = {}
    for model, facts in after.items():
        old = before.get(model, frozenset())
        change = FactChanges(added=facts - old, removed=old - facts)
        if change:
            changes[model] = change
    return changes
