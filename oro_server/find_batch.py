"""Several finds, over several models, answered together at one revision.

Finds asked one after the other may each see another revision: a write (a perception frame,
which revises every model at once) can commit between two of them, and a reader then sees the
robot's model before it and Patrick's after. :meth:`~oro_server.kb.KnowledgeBase.find_each`
answers a batch of :class:`Find` under the knowledge base's lock, which every write commits
under, so all of it is one revision's, and says which (:class:`Answers`).

This module holds what the batch needs besides the lock: its values, its time budget
(:class:`Deadline`), and the parsing of every find before any is answered, each error naming
the find's place in the batch (``finds.3.patterns``: the fourth find's patterns) in its
``detail["field"]`` and its message.
"""

from __future__ import annotations

import time
from collections.abc import Sequence
from dataclasses import dataclass

from contracts.errors import OroError
from oro_server.exceptions import FilterError, InvalidArgument, QueryTimeout
from oro_server.grammar import parse_patterns
from oro_server.queries import Query, build_query
from oro_server.settings import CoreSettings
from oro_server.types import Term

__all__ = ["Answers", "Deadline", "Find", "named", "queries"]


@dataclass(frozen=True, slots=True)
class Find:
    """One find of a batch: its model, its patterns, the variables to answer (``None``: every
    named one) and SPARQL FILTER constraints, as :meth:`~oro_server.kb.KnowledgeBase.find`
    takes them."""

    model: str
    patterns: Sequence[str]
    vars: Sequence[str] | None = None
    filters: Sequence[str] = ()


@dataclass(frozen=True, slots=True)
class Answers:
    """A batch's answers: the revision they are all at, and each find's solutions, in the
    order of the batch."""

    revision: int
    results: tuple[list[dict[str, Term]], ...]


class Deadline:
    """A batch's time budget (``budget_s``; ``None``: no limit), shared by its finds."""

    __slots__ = ("budget_s", "deadline")

    def __init__(self, budget_s: float | None) -> None:
        self.budget_s = budget_s
        self.deadline = None if budget_s is None else time.perf_counter() + budget_s

    def left(self) -> float | None:
        """The seconds left for the next find (``None``: no limit); :class:`QueryTimeout`
        when none are."""
        if self.deadline is None:
            return None
        left = self.deadline - time.perf_counter()
        if left <= 0:
            raise QueryTimeout(
                f"the batch's in-memory evaluation took more than {self.budget_s:g} s",
                budget_s=self.budget_s,
            )
        return left


def named(error: OroError, where: str, index: int, field: str) -> OroError:
    """``error``, raised by the find at ``index`` of a batch, renamed to its place:
    ``detail["field"]`` becomes ``{where}.{index}.{field}`` (the field the error named, else
    ``field``), ``detail["find"]`` the index, and the message starts with that place."""
    inner = error.detail.get("field")
    place = f"{where}.{index}.{inner if isinstance(inner, str) else field}"
    error.message = f"{place}: {error.message}"
    error.args = (error.message,)
    error.detail = {**error.detail, "field": place, "find": index}
    return error


def queries(finds: Sequence[Find], settings: CoreSettings, where: str) -> list[Query]:
    """Every find parsed and validated, in order; the first that is not raises its error,
    :func:`named` at its place under ``where``."""
    parsed: list[Query] = []
    for index, find in enumerate(finds):
        try:
            if isinstance(find.patterns, str):
                raise _one_string(find.patterns)
            patterns = parse_patterns(find.patterns, max_chars=settings.max_statement_chars)
            parsed.append(build_query(patterns, find.vars, find.filters, settings.query_limits))
        except OroError as error:
            field = "filters" if isinstance(error, FilterError) else "patterns"
            raise named(error, where, index, field) from None
    return parsed


def _one_string(text: str) -> OroError:
    return InvalidArgument(
        f"patterns must be a list of patterns, not one string ({text[:80]!r})", field="patterns"
    )
