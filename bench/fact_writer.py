"""The viewer benchmark's load: fact updates written to one model over HTTP at a steady rate.

:class:`FactWriter` sends ``rate`` revisions a second to a model for a while, each one
``POST /models/{model}/statements`` adding a fact and removing the one it added
:data:`KEPT` writes before (so the model's size stays put), paced by the clock: write ``i``
goes at ``start + i / rate``, or as soon as it can once late. The writes go over
:data:`CONNECTIONS` keep-alive connections, one thread each, taking every
:data:`CONNECTIONS`-th write, so that one slow answer (a server waiting for a core) does not
hold back the writes due meanwhile. Its threads run on the cores it is given, and it counts
the CPU time they take.
"""

from __future__ import annotations

import http.client
import json
import os
import threading
import time
from collections.abc import Collection
from dataclasses import dataclass, field
from typing import Final

#: the facts each connection's writes keep: a write removes the one added this many before
KEPT: Final = 20
#: connections (threads), each taking every CONNECTIONS-th write (KEPT is a multiple of it,
#: so the fact a write removes is one its own connection added)
CONNECTIONS: Final = 4
REQUEST_TIMEOUT_S: Final = 10.0
assert KEPT % CONNECTIONS == 0


@dataclass
class Writes:
    """What a :class:`FactWriter` did: writes answered, over how long, the last revision
    answered (the highest) and when the last answer came (``time.perf_counter``), and the CPU
    time its threads took."""

    sent: int = 0
    seconds: float = 0.0
    last_revision: int = 0
    last_answered: float = 0.0
    cpu_seconds: float = 0.0
    _lock: threading.Lock = field(default_factory=threading.Lock, repr=False)

    @property
    def rate(self) -> float:
        """Writes answered a second."""
        return self.sent / self.seconds if self.seconds else 0.0

    def took_cpu(self, seconds: float) -> None:
        with self._lock:
            self.cpu_seconds += seconds

    def answered(self, revision: int, at: float) -> None:
        with self._lock:
            self.sent += 1
            self.last_revision = max(self.last_revision, revision)
            self.last_answered = max(self.last_answered, at)


class FactWriter:
    """``rate`` revisions a second to ``model`` on the server at ``url`` for ``seconds`` (or
    ``count`` writes, if that comes first), from threads on ``cores`` (``None``: wherever this
    process runs); ``tag`` names the facts of one run apart from another's
    (``NOTE{tag}_{i} isOn TABLE``)."""

    def __init__(
        self,
        url: str,
        rate: float,
        seconds: float,
        tag: str,
        model: str = "PATRICK",
        cores: Collection[int] | None = None,
        count: int | None = None,
    ) -> None:
        if rate <= 0 or seconds <= 0:
            raise ValueError(f"a writer needs a rate and a duration above 0, got {rate}, {seconds}")
        host, port = url.removeprefix("http://").rsplit(":", 1)
        self._address = (host, int(port))
        self._rate = rate
        self._seconds = seconds
        self._count = count
        self._tag = tag
        self._path = f"/models/{model}/statements"
        self._cores = cores
        self.writes = Writes()
        self._errors: list[Exception] = []
        self._threads = [
            threading.Thread(target=self._run, args=(k,), name=f"fact-writer-{k}", daemon=True)
            for k in range(CONNECTIONS)
        ]
        self._start = 0.0

    def start(self) -> None:
        self._start = time.perf_counter()
        for thread in self._threads:
            thread.start()

    def join(self) -> Writes:
        """Wait for the writes to end; what they did (a failed write raises here)."""
        for thread in self._threads:
            thread.join()
        self.writes.seconds = time.perf_counter() - self._start
        if self._errors:
            raise RuntimeError(f"a fact write failed: {self._errors[0]!r}") from self._errors[0]
        return self.writes

    def _run(self, first: int) -> None:
        if self._cores is not None:
            os.sched_setaffinity(threading.get_native_id(), self._cores)
        cpu = time.thread_time()
        connection = http.client.HTTPConnection(*self._address, timeout=REQUEST_TIMEOUT_S)
        try:
            i = first
            while (self._count is None or i < self._count) and (
                (now := time.perf_counter()) - self._start < self._seconds
            ):
                due = self._start + i / self._rate
                if now < due:
                    time.sleep(due - now)
                self._write(connection, i)
                i += CONNECTIONS
        except (OSError, http.client.HTTPException, RuntimeError, ValueError, KeyError) as error:
            # (reported by join, on the caller's thread)
            self._errors.append(error)
        finally:
            connection.close()
            self.writes.took_cpu(time.thread_time() - cpu)

    def _write(self, connection: http.client.HTTPConnection, i: int) -> None:
        fact = f"NOTE{self._tag}_{i} isOn TABLE"
        gone = [f"NOTE{self._tag}_{i - KEPT} isOn TABLE"] if i >= KEPT else []
        body = json.dumps({"add": [fact], "remove": gone})
        connection.request("POST", self._path, body, {"Content-Type": "application/json"})
        answer = connection.getresponse()
        text = answer.read()
        if answer.status != 200:
            raise RuntimeError(f"POST {self._path}: HTTP {answer.status}: {text[:200]!r}")
        self.writes.answered(int(json.loads(text)["revision"]), time.perf_counter())
