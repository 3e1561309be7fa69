"""The geometry worker's client: :class:`WorkerClient`, sync, over HTTP.

It speaks the live worker's endpoints (``worker/live.py``'s documentation): the stand-alone
``oro worker --listen PORT`` (base URL ``http://host:port``) or the worker embedded in
``oro serve --scenario`` (base URL ``http://host:port/geometry``, where the story's ``play`` and
``replay`` exist too)::

    from clients import WorkerClient

    with WorkerClient("http://127.0.0.1:6970/geometry") as worker:
        worker.act("PATRICK", "go_to", "W_BOX")      # FrameChanges(time=8.0, changes={...})
        worker.act("PATRICK", "pick", "W_BOX")       # ActionRefused: not within his reach
        worker.tell("PATRICK", "W_BOX")
        worker.play("c_patrick_back")                # a step of the story, now
        worker.state()                               # WorkerState(time=..., frames=..., ...)

Every answer that changes the worker (a frame, a tell, an action, a step played) is a
:class:`FrameChanges`: the time of the (last) frame, and per model the statements it gained and
lost (only the models that changed). Errors are the client's one tree (:mod:`clients.errors`):
an action the worker cannot simulate is :class:`~clients.errors.ActionRefused` (``detail``:
``agent``, ``action``, ``field``), another refused request :class:`~clients.errors.BadRequest`
(a bad frame: ``invalid_frame``; an unknown step: ``geometry_error``), a wrong token
:class:`~clients.errors.Unauthorized`, a worker that cannot be reached
:class:`~clients.errors.TransportError`, a route this worker does not have (``play`` on the
stand-alone worker) :class:`~clients.errors.NotFound`.

The client does not import the server's packages: it speaks HTTP only. It may be called from
several threads at once (the executive's streams act through one client): each call is one
request, and the worker applies them one at a time, each action's frames together.
"""

from __future__ import annotations

import enum
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from types import MappingProxyType, TracebackType
from typing import Any, Self, TypeVar

import httpx

from clients import _protocol as P
from clients._parsing import (
    bad,
    json_object,
    key_number,
    key_of,
    key_opt_number,
    key_strings,
)
from clients.errors import TransportError

__all__ = [
    "DEFAULT_WORKER_URL",
    "FrameChanges",
    "ModelChanges",
    "Replayed",
    "WorkerClient",
    "WorkerState",
]

T = TypeVar("T")

#: The stand-alone worker's default address (``oro worker --listen 6971``).
DEFAULT_WORKER_URL = "http://127.0.0.1:6971"

_EMPTY: Mapping[str, ModelChanges] = MappingProxyType({})


@dataclass(frozen=True, slots=True)
class ModelChanges:
    """What one model gained and lost (statements in ORO's syntax, sorted)."""

    added: tuple[str, ...] = ()
    removed: tuple[str, ...] = ()


@dataclass(frozen=True, slots=True)
class FrameChanges:
    """What a frame (or a tell, an action, a step played) changed: the time of its (last)
    frame and, per model that changed, its :class:`ModelChanges`. A frame the worker folded into a
    newer one (it arrived while the worker was busy) has no changes of its own:
    ``coalesced_into`` is the time of the frame whose answer carries them."""

    time: float
    changes: Mapping[str, ModelChanges] = field(default_factory=lambda: _EMPTY)
    coalesced_into: float | None = None

    def __bool__(self) -> bool:
        """Whether any model changed."""
        return bool(self.changes)

    def of(self, model: str) -> ModelChanges:
        """One model's changes (none when it did not change)."""
        return self.changes.get(model, ModelChanges())


@dataclass(frozen=True, slots=True)
class WorkerState:
    """The last frame's time (``None`` before the first), how many frames were applied, and the
    agents present."""

    time: float | None
    frames: int
    present: tuple[str, ...]


@dataclass(frozen=True, slots=True)
class Replayed:
    """A story replayed (embedded worker): the scenario, the steps replayed, in order, how many
    frames, the last one's time."""

    scenario: str
    steps: tuple[str, ...]
    frames: int
    time: float | None


# -- reading the answers ------------------------------------------------------------------------


def _frame_changes(doc: dict[str, object], where: str) -> FrameChanges:
    changes: dict[str, ModelChanges] = {}
    for model, change in key_of(doc, "changes", dict, where).items():
        if not isinstance(change, dict):
            raise bad(where, f"changes[{model!r}]: expected an object, got {change!r:.200}")
        inner = f"{where} changes[{model!r}]"
        changes[str(model)] = ModelChanges(
            key_strings(change, "added", inner), key_strings(change, "removed", inner)
        )
    return FrameChanges(
        key_number(doc, "time", where),
        MappingProxyType(changes),
        key_opt_number(doc, "coalesced_into", where) if "coalesced_into" in doc else None,
    )


def _worker_state(doc: dict[str, object], where: str) -> WorkerState:
    return WorkerState(
        time=key_opt_number(doc, "time", where),
        frames=key_of(doc, "frames", int, where),
        present=key_strings(doc, "present", where),
    )


def _replayed(doc: dict[str, object], where: str) -> Replayed:
    return Replayed(
        scenario=key_of(doc, "scenario", str, where),
        steps=key_strings(doc, "steps", where),
        frames=key_of(doc, "frames", int, where),
        time=key_opt_number(doc, "time", where),
    )


def _kind(kind: str | enum.Enum) -> str:
    """An action's kind on the wire: a string, or an enum whose value is one (the planner's
    ``ActionKind``, the worker's)."""
    value = kind.value if isinstance(kind, enum.Enum) else kind
    if not isinstance(value, str):
        raise TypeError(f"an action's kind is a string or a string enum, not {kind!r}")
    return value


# -- the client ---------------------------------------------------------------------------------


class WorkerClient:
    """A sync client of a live geometry worker (see the module's documentation).

    :param base_url: the worker's address: ``http://host:port`` for ``oro worker --listen``,
        ``http://host:port/geometry`` for the one embedded in ``oro serve --scenario``
    :param token: the bearer token the worker (or the server) requires, if any
    :param transport: an httpx transport to send through (a mock, or the app in-process: the
        tests adapt a Starlette ``TestClient``, whose own client is httpx2's, into one)
    :param http: an ``httpx.Client`` of your own to send through instead (not closed by
        :meth:`close`)
    :param timeout: seconds to wait for an answer (``None``: forever)
    """

    def __init__(
        self,
        base_url: str = DEFAULT_WORKER_URL,
        *,
        token: str | None = None,
        transport: httpx.BaseTransport | None = None,
        http: httpx.Client | None = None,
        timeout: float | None = 10.0,
    ) -> None:
        if http is not None and transport is not None:
            raise ValueError("give a transport or an http client, not both")
        self.base_url = base_url.rstrip("/")
        self.timeout = timeout
        self._owned = http is None
        self._http = (
            http if http is not None else httpx.Client(transport=transport, timeout=timeout)
        )
        self._headers = P.auth_headers(token)
        self._closed = False

    # -- the endpoints

    def frame(self, frame: Mapping[str, Any]) -> FrameChanges:
        """One perception frame (the wire's JSON: ``{"time": ..., "objects": {...}, "agents":
        {...}, "removed": [...]}``) in, each model's changes out."""
        return self._send("POST", "/frames", _frame_changes, dict(frame))

    def tell(self, agent: str, obj: str, *, private: bool = False) -> FrameChanges:
        """Inform or contradict: ``agent`` now believes the robot's position of ``obj``; said in
        public, whoever is within hearing believes it too, and that he does (``private``: only
        ``agent`` hears it)."""
        body = {"agent": agent, "object": obj, "private": private}
        return self._send("POST", "/tell", _frame_changes, body)

    def act(
        self, agent: str, kind: str | enum.Enum, obj: str, target: str | None = None
    ) -> FrameChanges:
        """Scenario mode: ``agent`` does ``kind`` (``go_to``, ``pick``, ``throw``, ``place``) with
        ``obj`` (``target``: a throw's container, a place's support), simulated as perception
        would report it; the net changes of its frames. Refused:
        :class:`~clients.errors.ActionRefused`."""
        body = {"agent": agent, "action": _kind(kind), "object": obj, "target": target}
        return self._send("POST", "/actions", _frame_changes, body)

    def play(self, step: str) -> FrameChanges:
        """The loaded scenario's step ``step``, played now (re-timed to follow the last frame);
        embedded worker only."""
        return self._send("POST", "/play", _frame_changes, {"step": step})

    def state(self) -> WorkerState:
        return self._send("GET", "/state", _worker_state)

    def replay(self, until: str | None = None) -> Replayed:
        """The story again from its start (up to the step ``until``); embedded worker only."""
        body = {} if until is None else {"until": until}
        return self._send("POST", "/replay", _replayed, body)

    # -- the connection

    def _send(
        self,
        method: str,
        path: str,
        parse: Callable[[dict[str, object], str], T],
        body: Mapping[str, Any] | None = None,
    ) -> T:
        if self._closed:
            raise TransportError("closed", f"this client of {self.base_url} is closed", {})
        url = self.base_url + path
        where = f"{method} {path}"
        try:
            response = self._http.request(method, url, json=body, headers=self._headers)
        except httpx.TransportError as error:
            raise P.transport_error(error, url, self.timeout) from error
        if not response.is_success:
            raise P.error_from_response(response)
        return parse(json_object(response, where), where)

    def close(self) -> None:
        """Close the connection (not an ``http`` client given to it)."""
        if self._closed:
            return
        self._closed = True
        if self._owned:
            self._http.close()

    def __enter__(self) -> Self:
        return self

    def __exit__(
        self,
        kind: type[BaseException] | None,
        error: BaseException | None,
        traceback: TracebackType | None,
    ) -> None:
        self.close()
