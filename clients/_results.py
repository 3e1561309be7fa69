"""The server's answers read into typed results (:mod:`clients.types`), for
:mod:`clients._protocol`'s operations.

Each parser takes the answer's JSON object and ``where`` it came from (``"GET /health"``); a
wrong answer is a :class:`~clients.errors.ProtocolError` naming the place (:mod:`clients._parsing`).
"""

from __future__ import annotations

from collections.abc import Callable
from typing import TypeVar

from clients._parsing import (
    boolean,
    get,
    integer,
    items,
    member,
    number,
    obj,
    opt_number,
    opt_string,
    per_resource,
    string,
    strings,
    term,
)
from clients.types import (
    Change,
    Consistency,
    Difference,
    Discrimination,
    Health,
    HistoryEntry,
    Inconsistency,
    LookupResult,
    Revision,
    Similarity,
)
from contracts.enums import ChangeKind, LookupKind

T = TypeVar("T")


def parse_revision(doc: dict[str, object], where: str) -> Revision:
    changes: dict[str, Change] = {}
    for model, raw in obj(doc.get("changes", {}), f"{where}.changes").items():
        here = f"{where}.changes.{model}"
        change = obj(raw, here)
        changes[model] = Change(
            model=model,
            added=strings(change.get("added", []), f"{here}.added"),
            removed=strings(change.get("removed", []), f"{here}.removed"),
            inferred_added=strings(change.get("inferred_added", []), f"{here}.inferred_added"),
            inferred_removed=strings(
                change.get("inferred_removed", []), f"{here}.inferred_removed"
            ),
        )
    return Revision(
        number=integer(get(doc, "revision", where), f"{where}.revision"),
        changes=changes,
        created_models=strings(doc.get("created_models", []), f"{where}.created_models"),
    )


def one_key(key: str, parse: Callable[[object, str], T]) -> Callable[[dict[str, object], str], T]:
    """A parser for an answer whose result is one key of the object."""

    def read(doc: dict[str, object], where: str) -> T:
        return parse(get(doc, key, where), f"{where}.{key}")

    return read


def as_list(parse: Callable[[object, str], tuple[T, ...]]) -> Callable[[object, str], list[T]]:
    def read(value: object, where: str) -> list[T]:
        return list(parse(value, where))

    return read


def parse_lookup_results(value: object, where: str) -> list[LookupResult]:
    results = []
    for i, raw in enumerate(items(value, where)):
        here = f"{where}[{i}]"
        item = obj(raw, here)
        results.append(
            LookupResult(
                id=term(get(item, "id", here), f"{here}.id"),
                kind=member(LookupKind, get(item, "kind", here), f"{here}.kind"),
                label=opt_string(item.get("label"), f"{here}.label"),
            )
        )
    return results


def parse_similarities(value: object, where: str) -> list[Similarity]:
    results = []
    for i, raw in enumerate(items(value, where)):
        here = f"{where}[{i}]"
        item = obj(raw, here)
        results.append(
            Similarity(
                property=string(get(item, "property", here), f"{here}.property"),
                value=term(get(item, "value", here), f"{here}.value"),
            )
        )
    return results


def parse_differences(value: object, where: str) -> list[Difference]:
    results = []
    for i, raw in enumerate(items(value, where)):
        here = f"{where}[{i}]"
        item = obj(raw, here)
        results.append(
            Difference(
                property=string(get(item, "property", here), f"{here}.property"),
                values=per_resource(get(item, "values", here), f"{here}.values"),
            )
        )
    return results


def parse_discrimination(doc: dict[str, object], where: str) -> Discrimination:
    values = {
        prop: per_resource(raw, f"{where}.values.{prop}")
        for prop, raw in obj(doc.get("values", {}), f"{where}.values").items()
    }
    return Discrimination(
        complete=strings(get(doc, "complete", where), f"{where}.complete"),
        partial=strings(get(doc, "partial", where), f"{where}.partial"),
        values=values,
    )


def parse_consistency(doc: dict[str, object], where: str) -> Consistency:
    found = []
    for i, raw in enumerate(items(doc.get("inconsistencies", []), f"{where}.inconsistencies")):
        here = f"{where}.inconsistencies[{i}]"
        item = obj(raw, here)
        found.append(
            Inconsistency(
                rule=string(get(item, "rule", here), f"{here}.rule"),
                message=string(get(item, "message", here), f"{here}.message"),
                statements=strings(item.get("statements", []), f"{here}.statements"),
            )
        )
    return Consistency(
        consistent=boolean(get(doc, "consistent", where), f"{where}.consistent"),
        inconsistencies=tuple(found),
    )


def parse_history(value: object, where: str) -> list[HistoryEntry]:
    entries = []
    for i, raw in enumerate(items(value, where)):
        here = f"{where}[{i}]"
        item = obj(raw, here)
        entries.append(
            HistoryEntry(
                revision=integer(get(item, "revision", here), f"{here}.revision"),
                time=number(get(item, "time", here), f"{here}.time"),
                change=member(ChangeKind, get(item, "change", here), f"{here}.change"),
                statement=string(get(item, "statement", here), f"{here}.statement"),
                expires_at=opt_number(item.get("expires_at"), f"{here}.expires_at"),
            )
        )
    return entries


def parse_health(doc: dict[str, object], where: str) -> Health:
    return Health(
        status=string(get(doc, "status", where), f"{where}.status"),
        models=integer(get(doc, "models", where), f"{where}.models"),
        revision=integer(get(doc, "revision", where), f"{where}.revision"),
        version=string(get(doc, "version", where), f"{where}.version"),
    )


def parse_nothing(doc: dict[str, object], where: str) -> None:
    return None
