"""The activity log's client: :class:`ActivityClient`, sync, over HTTP (``POST`` and ``GET
/activity``, ``docs/http-api.md``).

A program that talks or acts for the robot posts what it says and does, and a viewer (the
server's ``/viewer`` page) shows it::

    from clients.activity import ActivityClient, ActivityEntry

    with ActivityClient("http://127.0.0.1:6970") as log:
        log.post(ActivityEntry("said", "Where is the white box?", who="BOB", to="ROBOT"))
        log.read()        # [LoggedEntry(number=1, time=..., kind="said", ...)]

A text longer than the server takes for one entry (:data:`~contracts.limits.ACTIVITY_TEXT_CHARS`)
is posted as several entries of the same kind, cut between lines where it can be, and more
entries than one post may hold go in several posts, in order.

Errors are the client's one tree (:mod:`clients.errors`): a refused entry is
:class:`~clients.errors.BadRequest` naming the field, a wrong token
:class:`~clients.errors.Unauthorized`, a server that cannot be reached
:class:`~clients.errors.TransportError`.
"""

from __future__ import annotations

from collections.abc import Iterator
from dataclasses import asdict, dataclass, replace
from types import TracebackType
from typing import Any, Self

import httpx

from clients import _protocol as P
from clients._parsing import bad, json_object
from clients.errors import TransportError
from contracts.limits import ACTIVITY_ENTRIES_PER_POST, ACTIVITY_TEXT_CHARS

__all__ = ["ActivityClient", "ActivityEntry", "LoggedEntry"]


@dataclass(frozen=True, slots=True)
class ActivityEntry:
    """One thing said or done: ``kind`` is ``said`` (``who`` says ``text`` to ``to``), ``plan``
    (its text, one step a line), ``step`` (an executed step's outcome; ``who`` acts) or
    ``story`` (a step of the story played)."""

    kind: str
    text: str
    who: str | None = None
    to: str | None = None


@dataclass(frozen=True, slots=True)
class LoggedEntry:
    """An entry as the server keeps it: its place in the log (from 1) and when it came (epoch
    seconds)."""

    number: int
    time: float
    kind: str
    text: str
    who: str | None
    to: str | None


def text_pieces(text: str, longest: int = ACTIVITY_TEXT_CHARS) -> list[str]:
    """``text`` cut into pieces of at most ``longest`` characters that join back into it: cut
    after a line's end where one falls within the piece, else at ``longest``."""
    pieces: list[str] = []
    start = 0
    while len(text) - start > longest:
        end = text.rfind("\n", start, start + longest) + 1
        if end <= start:
            end = start + longest
        pieces.append(text[start:end])
        start = end
    pieces.append(text[start:])
    return pieces


def _postable(entries: tuple[ActivityEntry, ...]) -> Iterator[ActivityEntry]:
    for entry in entries:
        for piece in text_pieces(entry.text):
            yield replace(entry, text=piece)


def _fields(entry: ActivityEntry) -> dict[str, str]:
    return {k: v for k, v in asdict(entry).items() if v is not None}


def _logged(raw: Any, where: str) -> LoggedEntry:
    try:
        return LoggedEntry(
            number=int(raw["number"]),
            time=float(raw["time"]),
            kind=str(raw["kind"]),
            text=str(raw["text"]),
            who=None if raw.get("who") is None else str(raw["who"]),
            to=None if raw.get("to") is None else str(raw["to"]),
        )
    except (KeyError, TypeError, ValueError) as error:
        raise bad(where, f"an entry that is not one ({error!r})") from error


class ActivityClient:
    """A sync client of a knowledge server's activity log.

    :param base_url: the server's address
    :param token: the bearer token the server requires, if any
    :param transport: an httpx transport to send through (a mock, or the app in-process)
    :param timeout: seconds to wait for an answer (``None``: forever)
    """

    def __init__(
        self,
        base_url: str = P.DEFAULT_URL,
        *,
        token: str | None = None,
        transport: httpx.BaseTransport | None = None,
        timeout: float | None = 10.0,
    ) -> None:
        self.base_url = base_url.rstrip("/")
        self.timeout = timeout
        self._http = httpx.Client(transport=transport, timeout=timeout)
        self._headers = P.auth_headers(token)
        self._closed = False

    def post(self, *entries: ActivityEntry) -> list[LoggedEntry]:
        """Append ``entries``, in order; returns them as the server keeps them (a long text's
        entry as its pieces). More than one post holds go in several posts, one after the
        other: one refused or failed raises, the posts before it staying logged."""
        postable = list(_postable(entries))
        logged: list[LoggedEntry] = []
        for first in range(0, len(postable), ACTIVITY_ENTRIES_PER_POST):
            batch = postable[first : first + ACTIVITY_ENTRIES_PER_POST]
            body = {"entries": [_fields(entry) for entry in batch]}
            logged += self._send("POST", {}, body)
        return logged

    def read(self, after: int = 0) -> list[LoggedEntry]:
        """The entries kept numbered above ``after`` (default: all kept), oldest first."""
        return self._send("GET", {"after": str(after)}, None)

    def _send(
        self, method: str, params: dict[str, str], body: dict[str, Any] | None
    ) -> list[LoggedEntry]:
        if self._closed:
            raise TransportError("closed", f"this client of {self.base_url} is closed", {})
        url = self.base_url + "/activity"
        where = f"{method} /activity"
        try:
            response = self._http.request(
                method, url, params=params, json=body, headers=self._headers
            )
        except httpx.TransportError as error:
            raise P.transport_error(error, url, self.timeout) from error
        if not response.is_success:
            raise P.error_from_response(response)
        entries = json_object(response, where).get("entries")
        if not isinstance(entries, list):
            raise bad(where, "no list of entries")
        return [_logged(raw, where) for raw in entries]

    def close(self) -> None:
        if not self._closed:
            self._closed = True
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
