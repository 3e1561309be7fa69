"""Write-behind for the durable store: a commit is acknowledged once its write-ahead record is
written, and its graphs are brought up to date on a thread of their own.

A perception frame changes the same few dozen statements in every agent's model: several hundred
quads, whose write into RocksDB's indexes is most of what a commit costs. With write-behind,
:meth:`WriteBehind.submit` appends the commit's record (the SPARQL update that applies it) to a
journal file next to the store, in one ``write`` (as RocksDB writes its own log: no ``fsync``, so
what was acknowledged survives the process being killed, not an OS crash or a power cut), and
folds the transaction into the one pending; an applier thread writes what is pending into the
store, as one transaction, whenever it gets to run. Commits that pile up while it is busy are
folded into one: a statement that comes and goes over them is written once.

What the store promises its readers does not change: every read (and
:meth:`WriteBehind.held`, what forking a reading process needs) first applies what is pending,
so it sees every acknowledged commit. When the store is opened, the records of a journal left
behind (a process killed before its commits were applied) are applied first, in order, before
anything is read. Applying a record again is harmless (a commit drops, removes and adds sets of
triples: doing it twice, or after later ones are applied and then those again, leaves what doing
them once in order leaves), so the journal is emptied only once everything in it is applied.
A journal is applied synchronously by the committing thread when ``max_pending`` commits wait,
which bounds the memory and the file.

Record: ``{sequence} {1 if it needs the blank node function else 0} {bytes}\\n``, the update's
UTF-8 text, ``\\n``. A record cut short (the process died in the middle of the write, before the
commit returned) is ignored.
"""

from __future__ import annotations

import contextlib
import logging
import os
import threading
from collections.abc import Callable, Iterator
from dataclasses import dataclass
from pathlib import Path
from typing import Final

from oro_server.exceptions import InvalidArgument, StorageError
from oro_server.store import Transaction

_log = logging.getLogger(__name__)

#: The journal's file name, inside the store's directory (RocksDB leaves files it does not name
#: alone).
JOURNAL_NAME: Final = "oro-write-ahead.journal"


@dataclass(frozen=True, slots=True)
class Record:
    """One commit as the journal keeps it: the SPARQL update that applies it."""

    sequence: int
    request: str
    needs_functions: bool


class Journal:
    """The append-only file of the records of the commits not yet applied to the store."""

    def __init__(self, path: Path) -> None:
        self.path = path
        try:
            self._fd = os.open(path, os.O_WRONLY | os.O_CREAT | os.O_APPEND, 0o600)
        except OSError as e:
            raise StorageError(f"cannot open the journal {path}: {e}", path=str(path)) from e
        self._sequence = 0

    def append(self, request: str, needs_functions: bool) -> None:
        """Write one record, in one ``write`` (``StorageError`` if it cannot be written: what
        was written of it is cut off again)."""
        body = request.encode()
        self._sequence += 1
        header = f"{self._sequence} {int(needs_functions)} {len(body)}\n".encode()
        data = header + body + b"\n"
        try:
            end = os.fstat(self._fd).st_size
        except OSError as e:
            raise StorageError(f"cannot write the journal {self.path}: {e}") from e
        try:
            written = os.write(self._fd, data)
            while written < len(data):
                written += os.write(self._fd, data[written:])
        except OSError as e:
            self._cut_back(end)
            raise StorageError(f"cannot write the journal {self.path}: {e}") from e

    def _cut_back(self, end: int) -> None:
        """Drop a record written in part, so that the records appended after it can be read."""
        try:
            os.ftruncate(self._fd, end)
        except OSError as e:
            _log.warning("cannot cut the journal %s back: %s", self.path, e)

    def empty(self) -> None:
        """Forget every record (they are all applied)."""
        try:
            os.ftruncate(self._fd, 0)
        except OSError as e:
            _log.warning("cannot empty the journal %s: %s", self.path, e)

    def close(self) -> None:
        os.close(self._fd)


def read_records(path: Path) -> list[Record]:
    """The whole records of a journal file, in order (none if there is no file)."""
    try:
        data = path.read_bytes()
    except FileNotFoundError:
        return []
    except OSError as e:
        raise StorageError(f"cannot read the journal {path}: {e}", path=str(path)) from e
    records: list[Record] = []
    at = 0
    while at < len(data):
        end = data.find(b"\n", at)
        if end < 0:
            break
        fields = data[at:end].split()
        if len(fields) != 3 or not all(f.isdigit() for f in fields):
            raise StorageError(
                f"the journal {path} holds a malformed record header at byte {at}", path=str(path)
            )
        sequence, functions, size = (int(f) for f in fields)
        body = data[end + 1 : end + 1 + size]
        if len(body) < size or data[end + 1 + size : end + 2 + size] != b"\n":
            break  # cut short: never acknowledged
        records.append(Record(sequence, body.decode(), bool(functions)))
        at = end + 2 + size
    return records


class WriteBehind:
    """The commits acknowledged but not yet applied, and the thread that applies them.

    ``apply`` writes one transaction into the store, all or nothing, given the record of the
    update that does it when there is one (one commit's), or ``None`` (commits folded into
    one); it raises ``StorageError`` if it cannot.
    """

    def __init__(
        self,
        journal: Journal,
        apply: Callable[[Transaction, Record | None], None],
        *,
        max_pending: int,
    ) -> None:
        if max_pending < 1:
            raise InvalidArgument(
                f"max_pending_commits must be at least 1, not {max_pending}",
                field="max_pending_commits",
            )
        self._journal = journal
        self._apply = apply
        self._max_pending = max_pending
        #: guards the pending transaction and the journal
        self._lock = threading.Lock()
        #: held while what was pending is written into the store
        self._applying = threading.Lock()
        self._pending: Transaction | None = None
        #: the record of the pending transaction when it is one commit's
        self._single: Record | None = None
        self._count = 0
        #: some acknowledged commit is not in the store yet (pending, or being written)
        self._unwritten = False
        self._wake = threading.Event()
        self._closed = False
        self._thread = threading.Thread(target=self._run, name="oro-store-apply", daemon=True)
        self._thread.start()

    def submit(self, tx: Transaction, record: Record) -> None:
        """Journal a commit (``record``: the update that applies it), durable when this returns,
        and leave it for the applier (at ``max_pending``, write what waits now; a write that
        fails is logged and kept pending, not raised: the commit is acknowledged already)."""
        with self._lock:
            self._journal.append(record.request, record.needs_functions)
            if self._pending is None:
                self._pending = tx.copy()
                self._single = record
            else:
                self._single = None
                self._pending.then(tx)
            self._count += 1
            self._unwritten = True
            full = self._count >= self._max_pending
        if not full:
            self._wake.set()
            return
        try:
            self.settle()
        except (StorageError, InvalidArgument) as e:
            # the commit is journaled (acknowledged): raising would have its caller undo it
            # while the store still writes it; kept pending, the next read or commit retries
            _log.warning("cannot apply the journal %s yet: %s", self._journal.path, e)

    def settle(self) -> None:
        """Apply what is pending now, in the caller's thread (``StorageError`` if it cannot).

        With everything written already, it returns at once, taking no lock: a process forked
        while :meth:`held` reads without waiting for the applier it has no thread of."""
        if not self._unwritten:
            return
        with self._applying:
            self._apply_pending()

    @contextlib.contextmanager
    def held(self) -> Iterator[None]:
        """While held, everything acknowledged is in the store and nothing is being written."""
        with self._applying:
            self._apply_pending()
            yield

    def close(self) -> None:
        """Apply what is pending, stop the applier, close the journal (emptied)."""
        self.settle()
        self._closed = True
        self._wake.set()
        self._thread.join()
        self._journal.close()

    def _apply_pending(self) -> None:
        with self._lock:
            tx, single = self._pending, self._single
            self._pending, self._single, self._count = None, None, 0
        if tx is None:
            return
        try:
            self._apply(tx, single)
        except BaseException:
            with self._lock:  # still pending, before what came since
                later = self._pending
                if later is not None:
                    tx.then(later)
                self._pending, self._single, self._count = tx, None, self._count + 1
            raise
        with self._lock:
            if self._pending is None:
                self._unwritten = False
                self._journal.empty()

    def _run(self) -> None:
        while True:
            self._wake.wait()
            self._wake.clear()
            if self._closed:
                return
            try:
                self.settle()
            except Exception as e:  # noqa: BLE001 -- kept pending: the next read or commit retries
                _log.warning("cannot apply the journal %s yet: %s", self._journal.path, e)
