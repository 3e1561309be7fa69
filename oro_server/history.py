"""Each model's timeline of asserted changes, and its compact RDF encoding.

The :class:`Timeline` of a model records, revision after revision, which asserted statements
were added (with the time they expire, if any) and removed. It answers what the model held at a
past time (:meth:`Timeline.asserted_at`), lists the changes (:meth:`Timeline.entries`), forgets
old changes without losing exactness after the cut (:meth:`Timeline.prune`; asked about a time
it forgot, it refuses, naming the horizon and the retention), and gives the
deadlines the expiry queue must be rebuilt with after a restart
(:meth:`Timeline.latest_expiries`). Inferred facts are not recorded: they follow from the
asserted ones.

The durable store keeps a model's timeline in a history graph, one resource per revision::

    <urn:oro:revision/42> hist:time "1700000000.5"^^xsd:double ;
        hist:adds "<http://kb.openrobots.org#a> <http://kb.openrobots.org#p> \\"x\\"@en .\\n..." ;
        hist:removes "..." ;
        hist:expires "1700000010.5"^^xsd:double .

with ``hist:`` = ``urn:oro:history#``: the statements a revision added (and those it removed)
written as one N-Triples document, one line per statement, sorted, in one literal (a frame's
changes are a few quads to store, not one per statement), and an expiry only with added
statements. Stores written before hold ``hist:added`` and ``hist:removed``, one statement per
literal: they are read the same (and :func:`encode_timeline` gives what to write instead).
A pruned timeline also records its horizon: ``<urn:oro:history> hist:horizon "t"^^xsd:double``.
The graph always holds the encoding of the timeline's changes, so a prune changes it from what
:meth:`Timeline.prune` reports (:class:`Pruned`), without reading it back; a store's graph in the
older encoding is rewritten when the store is opened.
"""

from __future__ import annotations

import bisect
import math
from collections.abc import Iterable
from dataclasses import dataclass
from typing import Final

from pyoxigraph import RdfFormat, parse

from contracts.enums import ChangeKind
from oro_server.exceptions import InvalidArgument, StorageError
from oro_server.namespaces import XSD
from oro_server.types import BlankNode, Literal, NamedNode, Term, Triple

HIST: Final = "urn:oro:history#"
REVISION_PREFIX: Final = "urn:oro:revision/"
#: The subject of the timeline-wide facts of a history graph (its horizon).
HISTORY_NODE: Final = NamedNode("urn:oro:history")
_TIME: Final = NamedNode(HIST + "time")
_ADDS: Final = NamedNode(HIST + "adds")
_REMOVES: Final = NamedNode(HIST + "removes")
#: one statement per literal: what stores written before the batched encoding hold
_ADDED: Final = NamedNode(HIST + "added")
_REMOVED: Final = NamedNode(HIST + "removed")
_EXPIRES: Final = NamedNode(HIST + "expires")
_HORIZON: Final = NamedNode(HIST + "horizon")
_DOUBLE: Final = NamedNode(XSD + "double")


class Lines(dict[Triple, str]):
    """Statements and their N-Triples lines, each written once: one revision changes the same
    statements in many models (every agent's model sees the same scene), and both its history
    encoding and the timelines' order need the lines. A set of statements given again (the
    same change in many models) is also sorted and written out once."""

    __slots__ = ("_documents", "_entries", "_ordered")

    def __init__(self) -> None:
        super().__init__()
        self._ordered: dict[frozenset[Triple], list[Triple]] = {}
        self._documents: dict[frozenset[Triple], str] = {}
        self._entries: dict[tuple[object, ...], list[Entry]] = {}

    def line(self, triple: Triple) -> str:
        """The line of ``triple`` (``<s> <p> <o> .``), written at the first call."""
        text = self.get(triple)
        if text is None:
            text = self[triple] = _line(triple)
        return text

    def ordered(self, triples: Iterable[Triple]) -> list[Triple]:
        """The distinct statements, sorted by their lines (the list is shared: do not change
        it)."""
        key = triples if isinstance(triples, frozenset) else frozenset(triples)
        found = self._ordered.get(key)
        if found is None:
            found = self._ordered[key] = sorted(key, key=self.line)
        return found

    def entries(
        self,
        revision: int,
        time: float,
        kind: ChangeKind,
        triples: Iterable[Triple],
        expires_at: float | None,
    ) -> list[Entry]:
        """The entries of one change of the statements, in their lines' order (the list and its
        entries are shared by every timeline the same change is recorded in: do not change
        it)."""
        ordered = self.ordered(triples)
        key = (revision, time, kind, id(ordered), expires_at)
        found = self._entries.get(key)
        if found is None:
            found = self._entries[key] = [
                Entry(revision, time, kind, triple, expires_at) for triple in ordered
            ]
        return found

    def document(self, triples: Iterable[Triple]) -> str:
        """The statements' lines, sorted, one a line (no final newline)."""
        key = triples if isinstance(triples, frozenset) else frozenset(triples)
        found = self._documents.get(key)
        if found is None:
            found = self._documents[key] = "\n".join(self.line(t) for t in self.ordered(key))
        return found


@dataclass(frozen=True, slots=True)
class Entry:
    """One asserted statement added to or removed from a model, at one revision."""

    revision: int
    time: float
    kind: ChangeKind
    triple: Triple
    #: When an added statement expires (epoch seconds); ``None`` for forever and for removals.
    expires_at: float | None


@dataclass(frozen=True, slots=True)
class Pruned:
    """What one :meth:`Timeline.prune` changed: the changes of the revisions it forgot some of,
    as they were recorded (``before``) and as they are kept (``after``), in revision order."""

    before: list[Entry]
    after: list[Entry]

    def __bool__(self) -> bool:
        return bool(self.before)


class Timeline:
    """One model's asserted changes, in revision order (times never go backwards).

    Within a revision, removals are applied before additions: a statement both removed and
    added by one revision holds after it.
    """

    def __init__(self, *, horizon: float | None = None) -> None:
        """An empty timeline; ``horizon`` is for a timeline decoded after a prune."""
        #: The retention this timeline is pruned under, in seconds (named in the errors about
        #: what it no longer holds); ``None`` when unknown or unbounded.
        self.retention_s: float | None = None
        self._entries: list[Entry] = []
        #: ``_entries[i].time``, for bisection.
        self._times: list[float] = []
        #: The statements asserted now, with the expiry their latest addition carried.
        self._current: dict[Triple, float | None] = {}
        self._last_revision: int | None = None
        self._last_time: float | None = None
        self._horizon = horizon
        #: ``_entries[:_examined]`` were all still needed at the last prune (the baseline, and
        #: additions still held): the next prune has nothing to do before a later change is due.
        self._examined = 0

    def record(
        self,
        revision: int,
        time: float,
        added: Iterable[Triple],
        removed: Iterable[Triple],
        expires_at: float | None = None,
        *,
        lines: Lines | None = None,
    ) -> None:
        """Record what ``revision`` (at ``time``) changed in the model's asserted statements.

        Revisions must come in increasing order and times must not go backwards (the core passes
        a monotonic commit time); ``InvalidArgument`` otherwise. ``expires_at`` applies to every
        added statement. ``lines``: the N-Triples lines of statements already written (see
        :class:`Lines`), shared with the other models of the revision and its encoding.
        """
        _check_time(time, "time")
        if expires_at is not None:
            _check_time(expires_at, "expires_at")
        if self._last_revision is not None and revision <= self._last_revision:
            raise InvalidArgument(
                f"revision {revision} recorded after revision {self._last_revision}",
                field="revision",
                revision=revision,
            )
        if self._last_time is not None and time < self._last_time:
            raise InvalidArgument(
                f"revision {revision} at time {time} is earlier than the last recorded time "
                f"{self._last_time}",
                field="time",
                revision=revision,
            )
        self._last_revision = revision
        self._last_time = time
        if lines is None:
            lines = Lines()
        gone = lines.entries(revision, time, ChangeKind.REMOVED, removed, None)
        come = lines.entries(revision, time, ChangeKind.ADDED, added, expires_at)
        current = self._current
        for entry in gone:
            current.pop(entry.triple, None)
        for entry in come:
            current[entry.triple] = expires_at
        self._entries += gone
        self._entries += come
        self._times += [time] * (len(gone) + len(come))

    def entries(
        self,
        *,
        since: float | None = None,
        until: float | None = None,
        subject: Term | None = None,
        predicate: Term | None = None,
        object: Term | None = None,
    ) -> list[Entry]:
        """The recorded changes with ``since <= time <= until``, whose statement matches the
        given terms (``None`` matches anything), in revision order.

        Once pruned, the changes at or before the :attr:`horizon` are only partly kept (the
        baseline: the latest addition of each statement that still held): a ``since`` or an
        ``until`` at or before it is refused with ``InvalidArgument`` naming the horizon and the
        retention. Without either, the baseline comes first."""
        if since is not None:
            self._refuse_forgotten(since, "since", inclusive=True)
        if until is not None:
            self._refuse_forgotten(until, "until", inclusive=True)
        start = 0 if since is None else bisect.bisect_left(self._times, since)
        stop = len(self._entries) if until is None else bisect.bisect_right(self._times, until)
        return [
            entry
            for entry in self._entries[start:stop]
            if (subject is None or entry.triple[0] == subject)
            and (predicate is None or entry.triple[1] == predicate)
            and (object is None or entry.triple[2] == object)
        ]

    def asserted_at(self, time: float) -> set[Triple]:
        """The asserted statements the model held at ``time`` (after every revision at or
        before it). Expiry is not applied here: an expired statement was removed by a revision
        of its own. Before the :attr:`horizon` the answer is lost: ``InvalidArgument`` naming
        the horizon and the retention."""
        self._refuse_forgotten(time, "time", inclusive=False)
        if self._last_time is not None and time >= self._last_time:
            return set(self._current)
        held: set[Triple] = set()
        for entry in self._entries[: bisect.bisect_right(self._times, time)]:
            if entry.kind is ChangeKind.ADDED:
                held.add(entry.triple)
            else:
                held.discard(entry.triple)
        return held

    def current(self) -> set[Triple]:
        """The asserted statements the model holds now (after the last revision)."""
        return set(self._current)

    @property
    def horizon(self) -> float | None:
        """The earliest time :meth:`asserted_at` is exact from, once something was pruned."""
        return self._horizon

    @property
    def oldest_change_time(self) -> float | None:
        """The time of the oldest change a :meth:`prune` has not yet examined: nothing is to be
        forgotten before the cut passes it."""
        return self._times[self._examined] if self._examined < len(self._times) else None

    @property
    def last_revision(self) -> int | None:
        return self._last_revision

    def prune(self, before: float, *, retention_s: float | None = None) -> Pruned:
        """Forget the changes older than ``before``, keeping what :meth:`asserted_at` needs for
        every time from ``before`` on: of the older changes, only the latest addition of each
        statement that still held at the cut is kept (that is the baseline snapshot, with its
        original revision, time and expiry). :attr:`horizon` becomes the time of the last older
        change. ``retention_s``, when given, is recorded as :attr:`retention_s`. The statements
        held now are never forgotten.

        Returns the revisions some of whose changes were forgotten, as they were and as they
        are kept (what a store holding their encoding replaces); empty if nothing was."""
        if retention_s is not None:
            self.retention_s = retention_s
        cut = bisect.bisect_left(self._times, before)
        if cut <= self._examined:
            return Pruned([], [])
        latest_add: dict[Triple, int] = {}
        for index, entry in enumerate(self._entries[:cut]):
            if entry.kind is ChangeKind.ADDED:
                latest_add[entry.triple] = index
            else:
                latest_add.pop(entry.triple, None)
        if len(latest_add) == cut:
            self._examined = cut  # every older change is still needed: nothing to forget
            return Pruned([], [])
        horizon = self._times[cut - 1]
        self._horizon = horizon if self._horizon is None else max(self._horizon, horizon)
        keep = set(latest_add.values())
        older = self._entries[:cut]
        # a revision's changes share its time: each revision is wholly before the cut or after
        touched = {e.revision for i, e in enumerate(older) if i not in keep}
        kept = [older[index] for index in sorted(keep)]
        self._entries = kept + self._entries[cut:]
        self._times = [entry.time for entry in self._entries]
        self._examined = len(kept)
        return Pruned(
            [e for e in older if e.revision in touched],
            [e for e in kept if e.revision in touched],
        )

    def latest_expiries(self) -> dict[Triple, float]:
        """For the statements asserted now whose latest addition carried an expiry: that expiry
        (to rebuild the expiry queue after a restart)."""
        return {triple: at for triple, at in self._current.items() if at is not None}

    def __len__(self) -> int:
        """How many changes are recorded (after pruning)."""
        return len(self._entries)

    def _refuse_forgotten(self, time: float, field: str, *, inclusive: bool) -> None:
        """``InvalidArgument`` when ``time`` is before the horizon (or at it, if
        ``inclusive``): what the timeline can no longer tell."""
        horizon = self._horizon
        if horizon is None or time > horizon or (time == horizon and not inclusive):
            return
        kept = (
            "the history retention"
            if self.retention_s is None
            else f"the history retention of {self.retention_s:g} s"
        )
        raise InvalidArgument(
            f"{field}={time!r} is too far back: changes up to {horizon!r} are no longer kept "
            f"({kept}); ask for times after {horizon!r}",
            field=field,
            horizon=horizon,
            retention_s=self.retention_s,
        )


def encode_revision(
    revision: int,
    time: float,
    added: Iterable[Triple],
    removed: Iterable[Triple],
    expires_at: float | None,
    *,
    lines: Lines | None = None,
) -> list[Triple]:
    """The history-graph triples of one revision of one model (see the module docstring);
    ``lines`` as for :meth:`Timeline.record`."""
    _check_time(time, "time")
    node = revision_node(revision)
    if lines is None:
        lines = Lines()
    added_lines = lines.document(added)
    removed_lines = lines.document(removed)
    triples: list[Triple] = [(node, _TIME, _double(time))]
    if added_lines:
        triples.append((node, _ADDS, Literal(added_lines)))
    if removed_lines:
        triples.append((node, _REMOVES, Literal(removed_lines)))
    if expires_at is not None:
        _check_time(expires_at, "expires_at")
        # the expiry is the added statements': a revision that only removes has none
        if added_lines:
            triples.append((node, _EXPIRES, _double(expires_at)))
    return triples


def revision_node(revision: int) -> NamedNode:
    """The subject of one revision's triples in a history graph."""
    return NamedNode(f"{REVISION_PREFIX}{revision}")


def encode_horizon(horizon: float) -> Triple:
    """The history graph's record of a pruned timeline's horizon."""
    return (HISTORY_NODE, _HORIZON, _double(horizon))


def encode_timeline(timeline: Timeline) -> list[Triple]:
    """A whole timeline as a history graph (its horizon, then every revision it keeps)."""
    triples: list[Triple] = []
    if timeline.horizon is not None:
        triples.append(encode_horizon(timeline.horizon))
    return triples + encode_entries(timeline.entries())


def encode_entries(entries: Iterable[Entry]) -> list[Triple]:
    """The history-graph triples of changes given in revision order, grouped by revision."""
    triples: list[Triple] = []
    group: list[Entry] = []
    for entry in [*entries, None]:
        if group and (entry is None or entry.revision != group[0].revision):
            adds = [e for e in group if e.kind is ChangeKind.ADDED]
            triples += encode_revision(
                group[0].revision,
                group[0].time,
                [e.triple for e in adds],
                [e.triple for e in group if e.kind is ChangeKind.REMOVED],
                adds[0].expires_at if adds else None,
            )
            group = []
        if entry is not None:
            group.append(entry)
    return triples


class _Revision:
    __slots__ = ("added", "adds", "expires", "removed", "removes", "times")

    def __init__(self) -> None:
        self.times: list[Term] = []
        self.expires: list[Term] = []
        #: one statement per literal (the older encoding)
        self.added: list[Term] = []
        self.removed: list[Term] = []
        #: N-Triples documents, one statement per line
        self.adds: list[Term] = []
        self.removes: list[Term] = []


def decode_timeline(triples: Iterable[Triple]) -> Timeline:
    """The timeline a history graph encodes (the inverse of :func:`encode_revision` and
    :func:`encode_timeline`). Anything malformed raises ``StorageError`` naming the revision."""
    revisions: dict[int, _Revision] = {}
    horizons: list[Term] = []
    for s, p, o in triples:
        if s == HISTORY_NODE and p == _HORIZON:
            horizons.append(o)
            continue
        revision = _revision_number(s)
        fields = revisions.setdefault(revision, _Revision())
        if p == _TIME:
            fields.times.append(o)
        elif p == _ADDS:
            fields.adds.append(o)
        elif p == _REMOVES:
            fields.removes.append(o)
        elif p == _ADDED:
            fields.added.append(o)
        elif p == _REMOVED:
            fields.removed.append(o)
        elif p == _EXPIRES:
            fields.expires.append(o)
        else:
            raise StorageError(
                f"history entry of revision {revision} has an unknown property {p}",
                revision=revision,
            )
    if len(horizons) > 1:
        raise StorageError(f"history graph has {len(horizons)} horizons, not one")
    timeline = Timeline(horizon=_decode_double(horizons[0], None) if horizons else None)
    for revision in sorted(revisions):
        fields = revisions[revision]
        if not (fields.times or fields.added or fields.removed or fields.adds or fields.removes):
            # only an expiry: what an older encoding kept of a revision that only removed,
            # once its changes were forgotten; it records nothing
            continue
        if len(fields.times) != 1:
            raise StorageError(
                f"history entry of revision {revision} has {len(fields.times)} times, not one",
                revision=revision,
            )
        if len(fields.expires) > 1:
            raise StorageError(
                f"history entry of revision {revision} has {len(fields.expires)} expiries",
                revision=revision,
            )
        time = _decode_double(fields.times[0], revision)
        expires = _decode_double(fields.expires[0], revision) if fields.expires else None
        added = [_decode_line(line, revision) for line in fields.added]
        removed = [_decode_line(line, revision) for line in fields.removed]
        for document in fields.adds:
            added += _decode_lines(document, revision)
        for document in fields.removes:
            removed += _decode_lines(document, revision)
        try:
            timeline.record(revision, time, added, removed, expires)
        except InvalidArgument as error:
            raise StorageError(
                f"history entry of revision {revision} is out of order: {error}",
                revision=revision,
            ) from error
    return timeline


def _line(triple: Triple) -> str:
    s, p, o = triple
    return f"{s} {p} {o} ."


def _double(value: float) -> Literal:
    return Literal(repr(float(value)), datatype=_DOUBLE)


def _check_time(value: float, name: str) -> None:
    if not math.isfinite(value):
        raise InvalidArgument(f"{name} must be a finite time, not {value!r}", field=name)


def _revision_number(subject: Term) -> int:
    if isinstance(subject, NamedNode) and subject.value.startswith(REVISION_PREFIX):
        digits = subject.value[len(REVISION_PREFIX) :]
        if digits.isascii() and digits.isdigit():
            return int(digits)
    raise StorageError(f"history graph holds an unexpected subject {subject}", subject=str(subject))


def _decode_double(term: Term, revision: int | None) -> float:
    where = "history graph" if revision is None else f"history entry of revision {revision}"
    if isinstance(term, Literal) and term.datatype == _DOUBLE:
        try:
            value = float(term.value)
        except ValueError:
            pass
        else:
            if math.isfinite(value):
                return value
    raise StorageError(f"{where} has a malformed time {term}", revision=revision)


def _decode_line(term: Term, revision: int) -> Triple:
    """The one statement of a literal of the older encoding."""
    triples = _decode_lines(term, revision)
    if len(triples) != 1:
        where = f"history entry of revision {revision}"
        shown = term.value if isinstance(term, Literal) else str(term)
        raise StorageError(
            f"{where} holds {len(triples)} statements in one line {shown!r}", revision=revision
        )
    return triples[0]


def _decode_lines(term: Term, revision: int) -> list[Triple]:
    """The statements of a literal holding N-Triples lines (at least one)."""
    where = f"history entry of revision {revision}"
    if not isinstance(term, Literal):
        raise StorageError(f"{where} holds {term}, not a statement line", revision=revision)
    try:
        quads = list(parse(input=term.value, format=RdfFormat.N_TRIPLES))
    except SyntaxError as error:
        raise StorageError(
            f"{where} holds a malformed statement {term.value!r}: {error}", revision=revision
        ) from error
    if not quads:
        raise StorageError(f"{where} holds no statement in {term.value!r}", revision=revision)
    triples: list[Triple] = []
    for quad in quads:
        s, p, o = quad.subject, quad.predicate, quad.object
        if not isinstance(s, NamedNode | BlankNode) or not isinstance(
            o, NamedNode | BlankNode | Literal
        ):
            raise StorageError(
                f"{where} holds a statement with a quoted triple {term.value!r}",
                revision=revision,
            )
        triples.append((s, p, o))
    return triples
