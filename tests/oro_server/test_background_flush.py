"""The durable store's flush on a thread of its own: commits do not wait for it, what they wrote
is kept, and :meth:`~oro_server.oxigraph_store.OxigraphStore.idle` (what the knowledge base's
``quiescent`` holds before a query process forks) waits for it and holds the next back."""

from __future__ import annotations

import threading
from pathlib import Path
from typing import Any, cast

import pyoxigraph

from oro_server.kb import KnowledgeBase
from oro_server.namespaces import oro
from oro_server.oxigraph_store import OxigraphStore
from oro_server.settings import CoreSettings
from oro_server.store import Transaction, asserted_graph

GRAPH = asserted_graph("myself")
WAIT_S = 30.0  # only ever reached if the code under test is broken


class HeldFlush:
    """The raw pyoxigraph store, whose flushes wait until the test lets them go."""

    def __init__(self, inner: Any) -> None:
        self._inner = inner
        self.started = threading.Event()
        self.release = threading.Event()
        self.flushes = 0

    def flush(self) -> None:
        self.started.set()
        assert self.release.wait(WAIT_S)
        self._inner.flush()
        self.flushes += 1

    def __getattr__(self, name: str) -> Any:
        return getattr(self._inner, name)


def _tx(i: int) -> Transaction:
    tx = Transaction()
    tx.add_triples(GRAPH, [(oro(f"THING_{i}"), oro("isOn"), oro("TABLE"))])
    return tx


def _hold(store: OxigraphStore) -> HeldFlush:
    held = HeldFlush(store._store)  # the test stands between the store and pyoxigraph
    store._store = cast(pyoxigraph.Store, held)
    return held


def test_a_commit_returns_while_its_flush_runs_and_what_it_wrote_is_kept(tmp_path: Path) -> None:
    store = OxigraphStore(tmp_path / "kb", flush_every_commits=1, flush_in_background=True)
    held = _hold(store)
    store.commit(_tx(0))  # the flush it makes due is held
    assert held.started.wait(WAIT_S)
    store.commit(_tx(1))  # returns though the flush has not
    assert {t[0] for t in store.triples(GRAPH)} == {oro("THING_0"), oro("THING_1")}
    assert held.flushes == 0
    held.release.set()
    store.close()  # waits for the flush
    assert held.flushes >= 1
    del held  # the last reference to the closed store: its directory's lock goes
    again = OxigraphStore(tmp_path / "kb")
    assert {t[0] for t in again.triples(GRAPH)} == {oro("THING_0"), oro("THING_1")}
    again.close()


def test_idle_waits_for_a_running_flush(tmp_path: Path) -> None:
    store = OxigraphStore(tmp_path / "kb", flush_every_commits=1, flush_in_background=True)
    held = _hold(store)
    store.commit(_tx(0))
    assert held.started.wait(WAIT_S)
    entered = threading.Event()

    def quiet() -> None:
        with store.idle():
            entered.set()

    waiter = threading.Thread(target=quiet)
    waiter.start()
    assert not entered.is_set()  # it cannot be while the flush runs
    held.release.set()
    waiter.join(WAIT_S)
    assert entered.is_set()
    assert held.flushes == 1
    store.close()


def test_no_flush_starts_while_the_knowledge_base_is_quiescent(tmp_path: Path) -> None:
    settings = CoreSettings(
        data_dir=tmp_path / "kb", store_flush_every_commits=1, store_write_behind=False
    )
    kb = KnowledgeBase(settings)
    store = kb._store
    assert isinstance(store, OxigraphStore)
    if store._flusher is not None:
        store._flusher.join(WAIT_S)  # the flush the knowledge base's opening made due
    held = _hold(store)
    held.release.set()
    with kb.quiescent():
        # a flush made due now (by a write of this thread: no other can get in) must wait
        store.commit(_tx(0))
        assert held.flushes == 0
        flusher = store._flusher
        assert flusher is not None
    flusher.join(WAIT_S)
    assert held.flushes == 1
    kb.add(["CUP isOn TABLE"])
    kb.close()
    del held, store, kb  # the last references to the closed store: its directory's lock goes
    with KnowledgeBase(CoreSettings(data_dir=tmp_path / "kb")) as again:
        assert (oro("CUP"), oro("isOn"), oro("TABLE")) in again.facts(inferred=False)
