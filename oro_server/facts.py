"""The read-only view of one model's facts that pure operations work on.

The reasoner's triple index implements it (asserted and inferred together); tests pass a plain
set-backed :class:`SetFacts`. ``None`` in :meth:`FactView.match` is a wildcard.
"""

from __future__ import annotations

from collections.abc import Iterable, Iterator
from typing import Protocol

from oro_server.types import Term, Triple


class FactView(Protocol):
    def match(
        self, s: Term | None = None, p: Term | None = None, o: Term | None = None
    ) -> Iterator[Triple]:
        """Every fact that matches; ``None`` matches anything."""
        ...

    def __contains__(self, triple: object) -> bool: ...

    def __len__(self) -> int: ...


class SetFacts:
    """A :class:`FactView` over a plain set of triples (linear scans; for tests and snapshots)."""

    def __init__(self, triples: Iterable[Triple] = ()) -> None:
        self._triples = set(triples)

    def match(
        self, s: Term | None = None, p: Term | None = None, o: Term | None = None
    ) -> Iterator[Triple]:
        for t in self._triples:
            if (s is None or t[0] == s) and (p is None or t[1] == p) and (o is None or t[2] == o):
                yield t

    def __contains__(self, triple: object) -> bool:
        return triple in self._triples

    def __len__(self) -> int:
        return len(self._triples)
