from __future__ import annotations

import math

import pytest
from hypothesis import given
from hypothesis import strategies as st

from contracts.enums import ChangeKind
from oro_server.exceptions import InvalidArgument, StorageError
from oro_server.history import (
    HIST,
    Entry,
    Timeline,
    decode_timeline,
    encode_revision,
    encode_timeline,
)
from oro_server.namespaces import XSD, oro
from oro_server.types import BlankNode, Literal, NamedNode, Triple

A = (oro("cup"), oro("isIn"), oro("table"))
B = (oro("book"), oro("isIn"), oro("shelf"))
C = (oro("cup"), oro("hasColor"), Literal("blue"))


def test_asserted_at_before_and_after_changes() -> None:
    timeline = Timeline()
    timeline.record(1, 10.0, [A, B], [])
    timeline.record(2, 20.0, [C], [A])
    timeline.record(3, 30.0, [], [B])

    assert timeline.asserted_at(5.0) == set()
    assert timeline.asserted_at(10.0) == {A, B}
    assert timeline.asserted_at(15.0) == {A, B}
    assert timeline.asserted_at(20.0) == {B, C}
    assert timeline.asserted_at(29.9) == {B, C}
    assert timeline.asserted_at(30.0) == {C}
    assert timeline.asserted_at(1e12) == {C}
    assert timeline.current() == {C}


def test_readding_after_removal_revives() -> None:
    timeline = Timeline()
    timeline.record(1, 1.0, [A], [])
    timeline.record(2, 2.0, [], [A])
    timeline.record(3, 3.0, [A], [])
    assert timeline.asserted_at(1.5) == {A}
    assert timeline.asserted_at(2.5) == set()
    assert timeline.asserted_at(3.0) == {A}


def test_removed_and_added_in_one_revision_holds() -> None:
    timeline = Timeline()
    timeline.record(1, 1.0, [A], [A])
    assert timeline.asserted_at(1.0) == {A}
    assert [e.kind for e in timeline.entries()] == [ChangeKind.REMOVED, ChangeKind.ADDED]


def test_entries_filters() -> None:
    timeline = Timeline()
    timeline.record(1, 10.0, [A, B], [], expires_at=20.0)
    timeline.record(2, 20.0, [C], [A])
    assert timeline.entries(since=15.0) == [
        Entry(2, 20.0, ChangeKind.REMOVED, A, None),
        Entry(2, 20.0, ChangeKind.ADDED, C, None),
    ]
    assert timeline.entries(until=10.0, subject=oro("cup")) == [
        Entry(1, 10.0, ChangeKind.ADDED, A, 20.0)
    ]
    assert [e.triple for e in timeline.entries(predicate=oro("isIn"))] == [B, A, A]
    assert [e.triple for e in timeline.entries(object=Literal("blue"))] == [C]
    assert timeline.entries(since=11.0, until=19.0) == []
    assert len(timeline) == 4


def test_record_rejects_out_of_order() -> None:
    timeline = Timeline()
    timeline.record(5, 10.0, [A], [])
    with pytest.raises(InvalidArgument):
        timeline.record(5, 11.0, [B], [])
    with pytest.raises(InvalidArgument):
        timeline.record(6, 9.0, [B], [])
    with pytest.raises(InvalidArgument):
        timeline.record(7, math.nan, [B], [])
    timeline.record(6, 10.0, [B], [])  # the same time is fine
    assert timeline.current() == {A, B}


def test_latest_expiries() -> None:
    timeline = Timeline()
    timeline.record(1, 0.0, [A, B], [], expires_at=10.0)
    timeline.record(2, 1.0, [C], [], expires_at=11.0)
    timeline.record(3, 2.0, [A], [], expires_at=None)  # re-added forever
    timeline.record(4, 3.0, [], [C])
    timeline.record(5, 4.0, [B], [], expires_at=300.0)  # re-scheduled
    assert timeline.latest_expiries() == {B: 300.0}


def test_prune_keeps_asserted_at_exact() -> None:
    timeline = Timeline()
    timeline.record(1, 1.0, [A, B], [])
    timeline.record(2, 2.0, [], [A])
    timeline.record(3, 3.0, [A, C], [], expires_at=50.0)
    timeline.record(4, 4.0, [], [B])
    timeline.record(5, 5.0, [B], [])
    before = {t: timeline.asserted_at(t) for t in (3.0, 3.5, 4.0, 4.5, 5.0, 6.0)}

    timeline.prune(3.5)
    assert timeline.horizon == 3.0
    assert {t: timeline.asserted_at(t) for t in before} == before
    # only the latest additions of what held at the cut are kept from before it
    kept = timeline.entries(until=3.5)
    assert [e.revision for e in kept] == [1, 3, 3]
    assert {e.triple for e in kept} == {A, B, C}
    assert all(e.kind is ChangeKind.ADDED for e in kept)
    assert timeline.latest_expiries() == {A: 50.0, C: 50.0}
    with pytest.raises(InvalidArgument):
        timeline.asserted_at(2.0)


def test_prune_with_nothing_to_forget() -> None:
    timeline = Timeline()
    timeline.record(1, 1.0, [A], [])
    timeline.prune(0.5)
    timeline.prune(2.0)  # the only older change is still needed
    assert timeline.horizon is None
    assert timeline.asserted_at(0.0) == set()


_TRIPLES: list[Triple] = [
    A,
    B,
    C,
    (oro("cup"), oro("label"), Literal('a "quoted"\nline', language="en")),
]


@st.composite
def _histories(draw: st.DrawFn) -> list[tuple[float, frozenset[Triple], frozenset[Triple]]]:
    revisions = []
    time = 0.0
    for _ in range(draw(st.integers(0, 12))):
        time += draw(st.sampled_from([0.0, 0.5, 1.0, 2.0]))
        added = frozenset(draw(st.sets(st.sampled_from(_TRIPLES))))
        removed = frozenset(draw(st.sets(st.sampled_from(_TRIPLES))))
        revisions.append((time, added, removed))
    return revisions


def _replay(
    revisions: list[tuple[float, frozenset[Triple], frozenset[Triple]]], at: float
) -> set[Triple]:
    held: set[Triple] = set()
    for time, added, removed in revisions:
        if time <= at:
            held -= removed
            held |= added
    return held


@given(_histories(), st.floats(0.0, 30.0), st.lists(st.floats(-1.0, 30.0), max_size=8))
def test_asserted_at_matches_replay_and_survives_prune(
    revisions: list[tuple[float, frozenset[Triple], frozenset[Triple]]],
    cut: float,
    queries: list[float],
) -> None:
    timeline = Timeline()
    for number, (time, added, removed) in enumerate(revisions, start=1):
        timeline.record(number, time, added, removed)
    for at in [*queries, cut]:
        assert timeline.asserted_at(at) == _replay(revisions, at)

    timeline.prune(cut)
    if timeline.horizon is not None:
        assert timeline.horizon < cut
    for at in [cut, *(q for q in queries if q >= cut)]:
        assert timeline.asserted_at(at) == _replay(revisions, at)
    assert timeline.current() == _replay(revisions, math.inf)

    # the pruned timeline survives the store
    decoded = decode_timeline(encode_timeline(timeline))
    assert decoded.entries() == timeline.entries()
    assert decoded.horizon == timeline.horizon
    for at in [cut, *(q for q in queries if q >= cut)]:
        assert decoded.asserted_at(at) == _replay(revisions, at)


def test_encode_revision_shape() -> None:
    triples = encode_revision(7, 12.5, [A], [B], 22.5)
    node = NamedNode("urn:oro:revision/7")
    double = NamedNode(XSD + "double")
    assert set(triples) == {
        (node, NamedNode(HIST + "time"), Literal("12.5", datatype=double)),
        (node, NamedNode(HIST + "adds"), Literal(_line(A))),
        (node, NamedNode(HIST + "removes"), Literal(_line(B))),
        (node, NamedNode(HIST + "expires"), Literal("22.5", datatype=double)),
    }
    assert not any(
        p == NamedNode(HIST + "expires") for _, p, _ in encode_revision(8, 1.0, [A], [], None)
    )


def test_a_revision_is_a_few_quads_however_many_statements_it_changes() -> None:
    added = [(oro(f"obj{i}"), oro("isOn"), oro("table")) for i in range(50)]
    removed = [(oro(f"obj{i}"), oro("isOn"), oro("shelf")) for i in range(30)]
    triples = encode_revision(3, 1.0, added, removed, None)
    assert len(triples) == 3  # the time, one literal of additions, one of removals
    adds = next(o for _, p, o in triples if p == NamedNode(HIST + "adds"))
    assert isinstance(adds, Literal)
    assert adds.value.split("\n") == sorted(_line(t) for t in added)
    timeline = decode_timeline(triples)
    assert timeline.current() == set(added)
    assert {e.triple for e in timeline.entries() if e.kind is ChangeKind.REMOVED} == set(removed)


def test_the_older_encoding_one_statement_a_literal_is_read_the_same() -> None:
    node = NamedNode("urn:oro:revision/1")
    double = NamedNode(XSD + "double")
    older = [
        (node, NamedNode(HIST + "time"), Literal("5.0", datatype=double)),
        (node, NamedNode(HIST + "added"), Literal(_line(A))),
        (node, NamedNode(HIST + "added"), Literal(_line(B))),
        (node, NamedNode(HIST + "expires"), Literal("9.0", datatype=double)),
    ]
    timeline = decode_timeline(older)
    assert timeline.current() == {A, B}
    assert timeline.latest_expiries() == {A: 9.0, B: 9.0}
    assert set(encode_timeline(timeline)) == set(encode_revision(1, 5.0, [A, B], [], 9.0))


def test_encode_decode_round_trip_with_awkward_literals() -> None:
    s = oro("cup")
    awkward: list[Triple] = [
        (s, oro("label"), Literal('say "hi"\nthen\tleave \\ now', language="en-GB")),
        (s, oro("label"), Literal("tasse", language="fr")),
        (s, oro("weight"), Literal("0.25", datatype=NamedNode(XSD + "decimal"))),
        (s, oro("note"), Literal("unicode: é 漢字 \u2028")),
        (BlankNode("b0"), oro("isIn"), BlankNode("b1")),
    ]
    graph = [
        *encode_revision(1, 1700000000.123456, awkward[:3], [], 1700000010.5),
        *encode_revision(2, 1700000001.0, awkward[3:], [awkward[0]], None),
        *encode_revision(3, 1700000002.0, [], [], None),
    ]
    timeline = decode_timeline(graph)
    assert timeline.entries() == [
        *sorted(
            (Entry(1, 1700000000.123456, ChangeKind.ADDED, t, 1700000010.5) for t in awkward[:3]),
            key=lambda e: _line(e.triple),
        ),
        Entry(2, 1700000001.0, ChangeKind.REMOVED, awkward[0], None),
        *sorted(
            (Entry(2, 1700000001.0, ChangeKind.ADDED, t, None) for t in awkward[3:]),
            key=lambda e: _line(e.triple),
        ),
    ]
    assert timeline.current() == set(awkward[1:])
    assert timeline.latest_expiries() == {awkward[1]: 1700000010.5, awkward[2]: 1700000010.5}
    assert timeline.last_revision == 3
    assert set(encode_timeline(timeline)) == set(graph) - set(
        encode_revision(3, 1700000002.0, [], [], None)
    )


def _line(triple: Triple) -> str:
    return f"{triple[0]} {triple[1]} {triple[2]} ."


def _bad(p: str, o: Literal | NamedNode, revision: int = 4) -> list[Triple]:
    node = NamedNode(f"urn:oro:revision/{revision}")
    return [
        *encode_revision(revision, 1.0, [A], [], None),
        (node, NamedNode(HIST + p), o),
    ]


@pytest.mark.parametrize(
    "graph",
    [
        _bad("added", Literal("<urn:a> <urn:b> .")),
        _bad("added", Literal('<urn:a> <urn:b> "unterminated .')),
        _bad("added", Literal("<urn:a> <urn:b> <urn:c> . <urn:a> <urn:b> <urn:d> .")),
        _bad("added", Literal("")),
        _bad("removed", NamedNode("urn:not-a-line")),
        _bad("time", Literal("2.0", datatype=NamedNode(XSD + "double"))),
        _bad("expires", Literal("soon", datatype=NamedNode(XSD + "double"))),
        _bad("expires", Literal("NaN", datatype=NamedNode(XSD + "double"))),
        _bad("unknown", Literal("x")),
        [
            (
                NamedNode("urn:oro:revision/4"),
                NamedNode(HIST + "added"),
                Literal(_line(A)),
            )
        ],
    ],
)
def test_malformed_history_names_the_revision(graph: list[Triple]) -> None:
    with pytest.raises(StorageError) as error:
        decode_timeline(graph)
    assert "revision 4" in str(error.value)
    assert error.value.detail["revision"] == 4


def test_malformed_history_graph() -> None:
    with pytest.raises(StorageError):
        decode_timeline([(NamedNode("urn:elsewhere"), NamedNode(HIST + "time"), Literal("1"))])
    out_of_order = [
        *encode_revision(1, 5.0, [A], [], None),
        *encode_revision(2, 4.0, [B], [], None),
    ]
    with pytest.raises(StorageError) as error:
        decode_timeline(out_of_order)
    assert "revision 2" in str(error.value)


# -- what a pruned timeline no longer tells -------------------------------------------------------


def _pruned() -> Timeline:
    """A added at 1, B added at 2 and removed at 3, C added at 4; pruned at 3.5 under 60 s."""
    timeline = Timeline()
    timeline.record(1, 1.0, [A], [])
    timeline.record(2, 2.0, [B], [])
    timeline.record(3, 3.0, [], [B])
    timeline.record(4, 4.0, [C], [])
    timeline.prune(3.5, retention_s=60.0)
    return timeline


@pytest.mark.parametrize("field", ["since", "until"])
@pytest.mark.parametrize("time", [0.0, 2.0, 3.0])
def test_listing_from_a_forgotten_time_is_refused_naming_the_horizon_and_the_retention(
    field: str, time: float
) -> None:
    timeline = _pruned()

    with pytest.raises(InvalidArgument) as refused:
        if field == "since":
            timeline.entries(since=time)
        else:
            timeline.entries(until=time)

    assert refused.value.detail == {"field": field, "horizon": 3.0, "retention_s": 60.0}
    assert "retention of 60 s" in refused.value.message
    assert f"{field}={time!r}" in refused.value.message


def test_listing_after_the_horizon_answers_and_without_bounds_starts_with_the_baseline() -> None:
    timeline = _pruned()

    assert [(e.revision, e.triple) for e in timeline.entries(since=3.1)] == [(4, C)]
    # B's addition and removal are forgotten; A, which still holds, is the baseline
    assert [(e.revision, e.triple) for e in timeline.entries()] == [(1, A), (4, C)]


def test_what_held_before_the_horizon_is_refused_naming_the_retention() -> None:
    timeline = _pruned()

    with pytest.raises(InvalidArgument) as refused:
        timeline.asserted_at(2.5)

    assert refused.value.detail["field"] == "time"
    assert refused.value.detail["retention_s"] == 60.0
    assert timeline.asserted_at(3.0) == {A}  # the horizon itself is still exact


def test_pruning_never_forgets_what_is_held_now() -> None:
    timeline = Timeline()
    timeline.record(1, 1.0, [A, B], [])
    for number in range(2, 200):
        timeline.record(number, float(number), [C] if number % 2 else [], [] if number % 2 else [C])

    timeline.prune(1_000.0)

    assert timeline.current() == {A, B, C}
    assert {e.triple for e in timeline.entries()} == {A, B, C}
    assert len(timeline) == 3
    assert decode_timeline(encode_timeline(timeline)).current() == {A, B, C}


def test_an_unpruned_timeline_lists_any_time() -> None:
    timeline = Timeline()
    timeline.record(1, 1.0, [A], [])

    assert timeline.entries(since=-1e9, until=0.5) == []
    assert timeline.asserted_at(0.5) == set()


def test_a_revision_that_only_removes_records_no_expiry() -> None:
    triples = encode_revision(9, 1.0, [], [A], expires_at=20.0)

    assert not any(p == NamedNode(HIST + "expires") for _, p, _ in triples)


def test_an_expiry_left_alone_by_an_older_prune_is_skipped_on_decoding() -> None:
    timeline = Timeline()
    timeline.record(1, 1.0, [A], [])
    orphan = (
        NamedNode("urn:oro:revision/7"),
        NamedNode(HIST + "expires"),
        Literal("9.0", datatype=NamedNode(XSD + "double")),
    )

    decoded = decode_timeline([*encode_timeline(timeline), orphan])

    assert decoded.entries() == timeline.entries()


def test_a_prune_reports_the_forgotten_revisions_as_they_were_and_as_kept() -> None:
    timeline = Timeline()
    timeline.record(1, 1.0, [A, B], [])
    timeline.record(2, 2.0, [], [B])
    timeline.record(3, 3.0, [C], [])

    pruned = timeline.prune(2.5)

    assert sorted((e.revision, e.kind, str(e.triple)) for e in pruned.before) == sorted(
        [
            (1, ChangeKind.ADDED, str(A)),
            (1, ChangeKind.ADDED, str(B)),
            (2, ChangeKind.REMOVED, str(B)),
        ]
    )
    assert [(e.revision, e.triple) for e in pruned.after] == [(1, A)]
    assert not timeline.prune(2.5)  # nothing more to forget at the same cut
