"""User queries evaluated in forked processes, ended at their time limit.

pyoxigraph's engine cannot be interrupted: a query past its limit on a thread would go on
burning CPU, and a bounded pool of such threads fills. So each user SPARQL query (and each find
or check too long for the event loop) is evaluated by a child process, which the server ends at
the deadline. What :class:`QueryProcesses` promises:

- **A consistent, read-only snapshot.** The child is forked from the event loop's thread while
  the knowledge base is :meth:`~oro_server.kb.KnowledgeBase.quiescent` (no other thread is inside
  it or its store, so none holds a lock the child's copy of the store needs, and no write is
  mid-flight). It has a copy-on-write image of the store as it was at the fork, with either
  backend (in memory, or RocksDB on disk: its background threads do not exist in the child). The
  call it runs only reads the store and serialises the answer; the child writes one frame to a
  pipe and leaves with ``os._exit``: no flush, no destructor, nothing written to the store.
- **A cut query stops using CPU at its limit.** At the deadline the child is killed (SIGKILL)
  and reaped before the client gets its 503. As a backstop the child's own ``RLIMIT_CPU`` is the
  limit plus a second, so it ends even if the server could not end it.
- **Small queries keep being answered while heavy ones are cut.** Nothing is queued behind a
  query that runs: each has its own process, up to ``query_processes`` at once and
  ``query_processes_per_client`` per client address (a query over a cap waits for a slot within
  its own limit, then is 503 naming the cap). A child that has used ``query_demote_after_s``
  of CPU time is re-niced to ``query_demote_nice`` (CPU time, not wall time: a short query
  waiting for a busy CPU keeps its priority): the scheduler then gives the CPU to the event loop
  and to the short queries first.
- **Bounded memory.** A child may allocate ``query_max_memory_bytes`` beyond what it was
  forked with (``RLIMIT_AS``); past it, a 503 (or a 500 when the engine aborts on the failed
  allocation).
- **Errors as from the core.** An :class:`~contracts.errors.OroError` raised in the child is
  the same JSON error, at the same status (:class:`~api.errors.RelayedError`); a child ended by a
  signal (an engine crash) is a 500 naming the signal, and the server goes on serving.

Linux only (``os.pidfd_open``): the child's exit is awaited on the loop, without a SIGCHLD
handler.
"""

from __future__ import annotations

import asyncio
import contextlib
import errno
import gc
import json
import math
import os
import resource
import signal
import sys
import traceback
import warnings
from collections import Counter
from collections.abc import AsyncIterator, Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Final, NoReturn

from api.errors import Busy, QueryCrashed, QueryOutOfMemory, RelayedError
from contracts.errors import OroError
from oro_server.exceptions import QueryTimeout

_OK: Final = b"O"
_ERROR: Final = b"E"
_READ_CHUNK: Final = 1 << 16
#: a frame is its length (this many bytes, big-endian), its kind (``O`` or ``E``), its payload
_LENGTH: Final = 8


@dataclass(frozen=True, slots=True)
class ProcessLimits:
    """The settings :class:`QueryProcesses` runs by (taken from the server's settings)."""

    #: a query is cut (its process killed, the client answered 503) after this long, in seconds
    timeout_s: float
    #: at most this many query processes at once
    processes: int
    #: at most this many query processes at once for one client address
    per_client: int
    #: a query process that has used this much CPU time is re-niced, in seconds
    demote_after_s: float
    #: the niceness it then gets (0 to 19)
    demote_nice: int
    #: a query process may allocate this much beyond what it was forked with, in bytes
    max_memory_bytes: int


class QueryProcesses:
    """Runs calls that read the store in forked children, each with its deadline."""

    def __init__(
        self,
        quiescent: Callable[[], contextlib.AbstractContextManager[None]],
        limits: ProcessLimits,
    ) -> None:
        self._quiescent = quiescent
        self.limits = limits
        self._running: Counter[str] = Counter()
        self._changed = asyncio.Condition()
        self._children: dict[int, _Child] = {}
        self._watch: asyncio.TimerHandle | None = None

    @property
    def live(self) -> list[int]:
        """The process ids of the children running now."""
        return list(self._children)

    async def run(self, call: Callable[[], bytes], what: str, client: str) -> bytes:
        """What ``call`` returns, evaluated in a child process; 503 past the time limit."""
        loop = asyncio.get_running_loop()
        deadline = loop.time() + self.limits.timeout_s
        async with self._slot(client, deadline, what):
            child = self._fork(call)
            payload: bytes | None = None
            status = 0
            try:
                async with asyncio.timeout_at(deadline):
                    frame = await child.output
                    payload = _payload(frame)
                    if payload is None:  # it ended without a whole answer: how?
                        status = await child.exited
            except TimeoutError:
                raise self._cut(what) from None
            finally:
                if payload is None:  # cut, crashed or cancelled: ended and reaped before answering
                    child.kill()
                    status = await asyncio.shield(child.exited)
        if payload is None:
            raise _crashed(status, what)
        return _unframe(payload)

    def close(self) -> None:
        """End every child still running (the server is stopping)."""
        if self._watch is not None:
            self._watch.cancel()
            self._watch = None
        for child in list(self._children.values()):
            child.kill()
            child.reap_now()
        self._children.clear()

    def _cut(self, what: str) -> QueryTimeout:
        return QueryTimeout(
            f"{what} ran past the {self.limits.timeout_s:g} s limit and was cut",
            limit_s=self.limits.timeout_s,
        )

    @contextlib.asynccontextmanager
    async def _slot(self, client: str, deadline: float, what: str) -> AsyncIterator[None]:
        limits = self.limits

        def free() -> bool:
            return (
                sum(self._running.values()) < limits.processes
                and self._running[client] < limits.per_client
            )

        try:
            async with asyncio.timeout_at(deadline), self._changed:
                await self._changed.wait_for(free)
        except TimeoutError:
            busy = self._running[client] >= limits.per_client
            raise Busy(
                f"{what} waited {limits.timeout_s:g} s for a query process and got none: "
                + (
                    f"this client already runs {self._running[client]}"
                    f" (query_processes_per_client is {limits.per_client})"
                    if busy
                    else f"{limits.processes} are running (query_processes)"
                ),
                limit="query_processes_per_client" if busy else "query_processes",
                maximum=limits.per_client if busy else limits.processes,
                limit_s=limits.timeout_s,
            ) from None
        self._running[client] += 1
        try:
            yield
        finally:
            self._running[client] -= 1
            if not self._running[client]:
                del self._running[client]
            async with self._changed:
                self._changed.notify_all()

    def _fork(self, call: Callable[[], bytes]) -> _Child:
        cpu_s = math.ceil(self.limits.timeout_s) + 1
        read, write = os.pipe2(os.O_CLOEXEC)
        with self._quiescent(), warnings.catch_warnings():
            # Python 3.12+ warns about forking a threaded process: the child here runs no code
            # that needs another thread's locks (see the module's doc)
            warnings.simplefilter("ignore", DeprecationWarning)
            try:
                pid = os.fork()
            except OSError as error:  # out of processes or memory: the server goes on
                os.close(read)
                os.close(write)
                raise Busy(f"cannot start a query process: {error.strerror}") from None
            if pid == 0:
                _child(call, read, write, cpu_s, self.limits.max_memory_bytes)
        os.close(write)
        child = _Child(pid, read)
        self._children[pid] = child
        child.exited.add_done_callback(lambda _: self._children.pop(pid, None))
        loop = asyncio.get_running_loop()
        if self._watch is None:
            self._watch = loop.call_later(self.limits.demote_after_s / 2, self._demote_heavy)
        return child

    def _demote_heavy(self) -> None:
        """Re-nice each child that has used ``demote_after_s`` of CPU time (not of wall time:
        a short query waiting for a busy CPU keeps its priority); looks again while any runs."""
        self._watch = None
        for child in list(self._children.values()):
            if not child.demoted and (_cpu_seconds(child.pid) or 0.0) >= self.limits.demote_after_s:
                _renice(child.pid, self.limits.demote_nice)
                child.demoted = True
        if self._children:
            loop = asyncio.get_running_loop()
            self._watch = loop.call_later(self.limits.demote_after_s / 2, self._demote_heavy)


class _Child:
    """A forked child: its output (read on the loop until the pipe closes) and its exit."""

    def __init__(self, pid: int, read: int) -> None:
        loop = asyncio.get_running_loop()
        self.pid = pid
        self._loop = loop
        self._read = read
        self._chunks: list[bytes] = []
        self.output: asyncio.Future[bytes] = loop.create_future()
        self.exited: asyncio.Future[int] = loop.create_future()
        self.demoted = False
        self._alive = True
        os.set_blocking(read, False)
        loop.add_reader(read, self._on_output)
        self._pidfd = os.pidfd_open(pid)
        loop.add_reader(self._pidfd, self._on_exit)

    def _on_output(self) -> None:
        try:
            chunk = os.read(self._read, _READ_CHUNK)
        except BlockingIOError:
            return
        if chunk:
            self._chunks.append(chunk)
            return
        self._loop.remove_reader(self._read)
        os.close(self._read)
        if not self.output.done():
            self.output.set_result(b"".join(self._chunks))

    def _on_exit(self) -> None:
        self._loop.remove_reader(self._pidfd)
        os.close(self._pidfd)
        self._finish(os.waitpid(self.pid, 0)[1])

    def _finish(self, status: int) -> None:
        self._alive = False
        if not self.exited.done():
            self.exited.set_result(status)
        if not self.output.done():  # what it wrote and the loop has not read yet
            self._loop.remove_reader(self._read)
            with contextlib.suppress(BlockingIOError):
                while chunk := os.read(self._read, _READ_CHUNK):
                    self._chunks.append(chunk)
            os.close(self._read)
            self.output.set_result(b"".join(self._chunks))

    def kill(self) -> None:
        if self._alive:
            with contextlib.suppress(ProcessLookupError):
                os.kill(self.pid, signal.SIGKILL)

    def reap_now(self) -> None:
        """Wait for the exit here and now (when the loop will not run again)."""
        if self._alive:
            self._loop.remove_reader(self._pidfd)
            os.close(self._pidfd)
            self._finish(os.waitpid(self.pid, 0)[1])


def _cpu_seconds(pid: int) -> float | None:
    """A process's user + system CPU time (``None`` once it is gone)."""
    try:
        stat = Path(f"/proc/{pid}/stat").read_text()
    except OSError:
        return None
    fields = stat.rsplit(")", 1)[1].split()  # after the command name, which may hold spaces
    return (int(fields[11]) + int(fields[12])) / os.sysconf("SC_CLK_TCK")


def _renice(pid: int, nice: int) -> None:
    # the child may have just exited (ProcessLookupError); lowering a priority needs no privilege
    with contextlib.suppress(ProcessLookupError):
        os.setpriority(os.PRIO_PROCESS, pid, nice)


def _child(
    call: Callable[[], bytes], read: int, write: int, cpu_s: int, memory_bytes: int
) -> NoReturn:
    """The child's whole life: run the call, write its frame, leave without any clean-up."""
    code = 0
    try:
        os.close(read)
        # a signal must not reach the server's loop through the inherited wake-up fd
        signal.set_wakeup_fd(-1)
        for number in (signal.SIGINT, signal.SIGTERM):
            signal.signal(number, signal.SIG_DFL)
        gc.disable()  # nothing to collect in a short life; and no page copied for it
        resource.setrlimit(resource.RLIMIT_CORE, (0, 0))
        resource.setrlimit(resource.RLIMIT_CPU, (cpu_s, cpu_s))
        # its address space: what it was forked with (shared, copy-on-write) and its allowance
        with open("/proc/self/statm", "rb") as statm:
            forked_bytes = int(statm.read().split()[0]) * resource.getpagesize()
        limit = forked_bytes + memory_bytes
        resource.setrlimit(resource.RLIMIT_AS, (limit, limit))
        kind = _OK
        try:
            payload = call()
        except MemoryError:
            kind, payload = (
                _ERROR,
                _error_payload(
                    QueryOutOfMemory.status,
                    QueryOutOfMemory.kind,
                    f"the query needed more than the {memory_bytes:,} bytes a query may allocate"
                    " (query_max_memory_bytes) and was stopped",
                    {"limit": "query_max_memory_bytes", "maximum": memory_bytes},
                ),
            )
        except OroError as error:
            kind = _ERROR
            payload = _error_payload(error.status, error.kind, error.message, error.detail)
        # written in parts: a large answer is not copied once more (within the memory limit)
        _write_all(write, (len(payload) + 1).to_bytes(_LENGTH, "big") + kind)
        _write_all(write, payload)
        os.close(write)  # the answer is whole: the server need not wait for the exit
    except BaseException:  # noqa: BLE001 - reported on stderr; the parent answers 500
        code = 1
        traceback.print_exc(file=sys.stderr)
    finally:
        os._exit(code)


def _error_payload(status: int, kind: str, message: str, detail: Any) -> bytes:
    body = {"status": status, "kind": kind, "message": message, "detail": dict(detail)}
    return json.dumps(body, default=str).encode()


def _write_all(fd: int, data: bytes) -> None:
    view = memoryview(data)
    while view:
        try:
            view = view[os.write(fd, view) :]
        except OSError as error:
            if error.errno == errno.EPIPE:  # the server stopped listening: nobody to answer
                return
            raise


def _payload(frame: bytes) -> bytes | None:
    """The frame's kind and payload, if the child wrote all of it; ``None`` if not."""
    if len(frame) < _LENGTH or int.from_bytes(frame[:_LENGTH], "big") != len(frame) - _LENGTH:
        return None
    return frame[_LENGTH:]


def _unframe(payload: bytes) -> bytes:
    if payload[:1] == _ERROR:
        error = json.loads(payload[1:])
        raise RelayedError(error["status"], error["kind"], error["message"], **error["detail"])
    return payload[1:]


def _crashed(status: int, what: str) -> QueryCrashed:
    code = os.waitstatus_to_exitcode(status)
    ended = f"signal {signal.Signals(-code).name}" if code < 0 else f"exit code {code}"
    # the engine aborts when an allocation fails: past the memory limit, most likely
    hint = " (most likely past query_max_memory_bytes)" if code == -signal.SIGABRT else ""
    return QueryCrashed(
        f"{what} ended its process with {ended}{hint} before answering; the server goes on serving",
        exit=ended,
    )
