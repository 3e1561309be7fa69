"""The durable store's write-behind (:mod:`oro_server.store_journal`): a commit is acknowledged
once journaled, reads see every acknowledged commit, commits that wait are written as one, and
the journal is applied when a store is opened again (the store contract suite runs over this
backend too, and kills a process whose commits are in the journal only)."""

from __future__ import annotations

import errno
import os
import threading
from collections.abc import Iterator
from pathlib import Path

import pytest
from pyoxigraph import NamedNode

from oro_server.exceptions import StorageError
from oro_server.kb import KnowledgeBase
from oro_server.namespaces import oro
from oro_server.oxigraph_store import OxigraphStore
from oro_server.settings import CoreSettings
from oro_server.store import Transaction, asserted_graph
from oro_server.store_journal import JOURNAL_NAME, Journal, Record, read_records
from oro_server.types import Triple

GRAPH = asserted_graph("myself")
WAIT_S = 30.0  # only ever reached if the code under test is broken


def _thing(i: int) -> Triple:
    return (oro(f"THING_{i}"), oro("isOn"), oro("TABLE"))


def _adding(*triples: Triple) -> Transaction:
    tx = Transaction()
    tx.add_triples(GRAPH, triples)
    return tx


def _raw(store: OxigraphStore) -> set[Triple]:
    """What the store's graph holds now, read past the write-behind (the test looks inside)."""
    raw = store._store
    assert raw is not None
    quads = raw.quads_for_pattern(None, None, None, GRAPH)
    return {(q.subject, q.predicate, q.object) for q in quads}  # type: ignore[misc]


class HeldWrites:
    """Stands between the write-behind and the store: records each write; the first one waits
    until the test lets it go (``fail_first``: it raises instead)."""

    def __init__(self, store: OxigraphStore, *, fail_first: bool = False) -> None:
        behind = store._behind
        assert behind is not None
        self._write = behind._apply
        behind._apply = self
        self.fail_first = fail_first
        self.writes: list[Transaction] = []
        self.started = threading.Event()
        self.release = threading.Event()

    def __call__(self, tx: Transaction, record: Record | None) -> None:
        first = not self.started.is_set()
        self.started.set()
        if first and self.fail_first:
            raise StorageError("the disk is full")
        if first:
            assert self.release.wait(WAIT_S)
        self.writes.append(tx)
        self._write(tx, record)


@pytest.fixture
def store(tmp_path: Path) -> Iterator[OxigraphStore]:
    opened = OxigraphStore(tmp_path / "kb", write_behind=True)
    yield opened
    opened.close()


def test_a_read_sees_every_acknowledged_commit_while_the_writes_wait(
    store: OxigraphStore, tmp_path: Path
) -> None:
    held = HeldWrites(store)
    store.commit(_adding(_thing(0)))
    assert held.started.wait(WAIT_S)
    store.commit(_adding(_thing(1)))  # acknowledged while the first is being written
    assert _raw(store) == set()
    assert len(read_records(tmp_path / "kb" / JOURNAL_NAME)) == 2
    held.release.set()
    assert set(store.triples(GRAPH)) == {_thing(0), _thing(1)}
    assert read_records(tmp_path / "kb" / JOURNAL_NAME) == []  # all applied: emptied


def test_commits_that_wait_are_written_as_one_and_a_passing_statement_not_at_all(
    store: OxigraphStore,
) -> None:
    held = HeldWrites(store)
    store.commit(_adding(_thing(0)))
    assert held.started.wait(WAIT_S)
    store.commit(_adding(_thing(1), _thing(2)))
    gone = Transaction()
    gone.remove_triples(GRAPH, [_thing(1), _thing(0)])
    store.commit(gone)
    held.release.set()
    assert set(store.triples(GRAPH)) == {_thing(2)}
    first, folded = held.writes
    assert first.add == {GRAPH: {_thing(0)}}
    assert folded.add == {GRAPH: {_thing(2)}}  # THING_1 came and went: never added
    assert folded.remove == {GRAPH: {_thing(0), _thing(1)}}


def test_at_the_most_commits_waiting_the_committing_thread_writes_them(tmp_path: Path) -> None:
    store = OxigraphStore(tmp_path / "kb", write_behind=True, max_pending_commits=1)
    try:
        store.commit(_adding(_thing(0)))
        assert _raw(store) == {_thing(0)}  # written before the commit returned
        assert read_records(tmp_path / "kb" / JOURNAL_NAME) == []
    finally:
        store.close()


def test_a_failed_write_keeps_the_commit_for_the_next_read(store: OxigraphStore) -> None:
    held = HeldWrites(store, fail_first=True)
    store.commit(_adding(_thing(0)))
    assert held.started.wait(WAIT_S)  # the applier's write failed: logged, kept pending
    assert set(store.triples(GRAPH)) == {_thing(0)}
    assert len(held.writes) == 1


def test_a_commit_journaled_is_acknowledged_when_writing_what_waits_fails(
    tmp_path: Path,
) -> None:
    store = OxigraphStore(tmp_path / "kb", write_behind=True, max_pending_commits=1)
    try:
        held = HeldWrites(store, fail_first=True)
        store.commit(_adding(_thing(0)))  # journaled: the failed write is not the commit's
        assert len(held.writes) == 0
        assert len(read_records(tmp_path / "kb" / JOURNAL_NAME)) == 1
        assert set(store.triples(GRAPH)) == {_thing(0)}  # kept pending: the read writes it
    finally:
        store.close()


def test_a_close_that_cannot_write_what_waits_leaves_it_for_the_reads(
    store: OxigraphStore,
) -> None:
    behind = store._behind
    assert behind is not None
    write = behind._apply

    def disk_full(tx: Transaction, record: Record | None) -> None:
        raise StorageError("the disk is full")

    behind._apply = disk_full
    store.commit(_adding(_thing(0)))
    with pytest.raises(StorageError, match="disk is full"):
        store.close()
    behind._apply = write
    assert set(store.triples(GRAPH)) == {_thing(0)}


def test_a_journal_left_behind_is_applied_in_order_when_the_store_opens(tmp_path: Path) -> None:
    path = tmp_path / "kb"
    store = OxigraphStore(path, write_behind=True)
    held = HeldWrites(store)
    store.commit(_adding(_thing(0)))
    assert held.started.wait(WAIT_S)
    store.commit(_adding(_thing(1)))
    gone = Transaction()
    gone.remove_triples(GRAPH, [_thing(0)])
    store.commit(gone)
    left = (path / JOURNAL_NAME).read_bytes()  # what a process killed now leaves
    held.release.set()
    store.close()
    # the journal as the killed process left it, and a record cut short after it
    (path / JOURNAL_NAME).write_bytes(left + b"4 0 999\nINSERT DATA {")
    again = OxigraphStore(path)
    try:
        assert set(again.triples(GRAPH)) == {_thing(1)}
        assert (path / JOURNAL_NAME).read_bytes() == b""
    finally:
        again.close()


def test_a_record_written_in_part_does_not_hide_the_commits_journaled_after_it(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    path = tmp_path / "kb"
    path.mkdir()
    journal = Journal(path / JOURNAL_NAME)
    write = os.write
    calls: list[int] = []

    def disk_full_midway(fd: int, data: bytes) -> int:
        if fd != journal._fd:
            return write(fd, data)
        calls.append(fd)
        if len(calls) == 1:
            return write(fd, data[: len(data) // 2])
        if len(calls) == 2:
            raise OSError(errno.ENOSPC, "No space left on device")
        return write(fd, data)

    monkeypatch.setattr(os, "write", disk_full_midway)
    with pytest.raises(StorageError, match=JOURNAL_NAME):
        journal.append("INSERT DATA { <urn:a> <urn:b> <urn:c> }", False)
    journal.append("INSERT DATA { <urn:d> <urn:e> <urn:f> }", False)
    journal.close()
    assert [r.request for r in read_records(path / JOURNAL_NAME)] == [
        "INSERT DATA { <urn:d> <urn:e> <urn:f> }"
    ]


def test_a_malformed_journal_is_a_storage_error_naming_it(tmp_path: Path) -> None:
    path = tmp_path / "kb"
    OxigraphStore(path).close()
    (path / JOURNAL_NAME).write_bytes(b"not a header\n")
    with pytest.raises(StorageError, match=JOURNAL_NAME):
        OxigraphStore(path)


def test_a_quiescent_knowledge_base_has_every_revision_in_its_store(tmp_path: Path) -> None:
    kb = KnowledgeBase(CoreSettings(data_dir=tmp_path / "kb"))
    store = kb._store
    assert isinstance(store, OxigraphStore) and store._behind is not None
    kb.add(["CUP isOn TABLE"])
    with kb.quiescent():
        raw = store._store
        assert raw is not None
        quads = raw.quads_for_pattern(None, None, None, NamedNode(GRAPH.value))
        assert (oro("CUP"), oro("isOn"), oro("TABLE")) in {
            (q.subject, q.predicate, q.object) for q in quads
        }
    kb.close()
