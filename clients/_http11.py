"""A keep-alive HTTP/1.1 transport for httpx, and the client's direct way over it.

httpx's default transport reads HTTP in pure Python (httpcore over h11), and building an
``httpx.Request`` then sending it through ``httpx.Client`` costs more than the exchange itself.
:class:`KeepAliveTransport` is what :class:`~clients.knowledge.KnowledgeClient` sends its
``http://`` requests through unless it is given a transport or an http client, and only where it
reaches the server directly (:func:`reaches_directly`: ``https://``, or a proxy of the
environment, go through httpx's own); such a client sends through :meth:`Origin.request`, past
``httpx.Client``, over the same pool. What it promises:

- **A pool, safe across threads.** A request takes an idle connection to its host and port (or
  opens one) and gives it back once its response is read whole; threads at once each get their
  own. At most ``max_idle`` idle connections are kept per host; the rest are closed.
- **No stale connection reused.** Before a kept connection is used it is checked: one the server
  has closed meanwhile (or that holds bytes nobody asked for) is closed and another taken, as
  httpcore checks. A response that says the connection closes (``Connection: close``, HTTP/1.0)
  leaves it closed.
- **httpx's timeouts and errors.** The request's own timeouts (``connect`` to open a connection,
  ``write`` for each socket operation sending the request, ``read`` for each reading its
  response); failures raise httpx's exceptions (:class:`httpx.ConnectTimeout`,
  :class:`httpx.ConnectError`, :class:`httpx.WriteTimeout`, :class:`httpx.WriteError`,
  :class:`httpx.ReadTimeout`, :class:`httpx.ReadError`, :class:`httpx.RemoteProtocolError`, and
  :class:`httpx.LocalProtocolError` for a request HTTP cannot carry), so the client maps them as
  it maps httpcore's. A connection a request failed on is closed, never given back.
- **The request as httpx built it.** Its headers, in order, and its body (read whole, sent with
  its length); the response's status, headers and body (:mod:`clients._http_wire` reads it), as
  an ``httpx.Response``.
- **The direct way sends what httpx would**, for the server's purposes: ``Host``,
  ``Accept: */*`` (unless the call names its own), a JSON body compact and UTF-8 as httpx encodes
  it with ``Content-Type: application/json``, the query parameters form-encoded; no
  ``Accept-Encoding``, so the answer comes uncompressed.
"""

from __future__ import annotations

import json
import threading
import urllib.request
from collections.abc import Mapping
from typing import Any, Final
from urllib.parse import urlencode

import httpx

from clients._http_wire import Answer, Wire, header_lines, request_head

#: idle connections kept per host and port, by default
MAX_IDLE: Final = 20
_Key = tuple[str, int]
#: request headers this transport writes itself (the body is always sent whole, with its length)
_OWN_HEADERS: Final = frozenset({b"content-length", b"transfer-encoding"})
_USER_AGENT: Final = "oro-shoes-client"


def reaches_directly(base_url: str) -> bool:
    """Whether ``base_url`` is ``http://`` reached directly: no proxy of the environment
    (``HTTP_PROXY``, ``ALL_PROXY``, unless ``NO_PROXY`` names the host) applies to it, so
    :class:`KeepAliveTransport` may carry it; otherwise httpx's own does, proxy and all."""
    if not base_url.startswith("http://"):
        return False
    proxies = urllib.request.getproxies_environment()
    if not (proxies.get("http") or proxies.get("all")):
        return True
    return bool(urllib.request.proxy_bypass(httpx.URL(base_url).host))


class KeepAliveTransport(httpx.BaseTransport):
    """``httpx.Client(transport=KeepAliveTransport())``: ``http://`` over kept-alive
    connections (module doc)."""

    def __init__(self, max_idle: int = MAX_IDLE) -> None:
        self.max_idle = max_idle
        self._idle: dict[_Key, list[Wire]] = {}
        self._lock = threading.Lock()
        self._closed = False

    def handle_request(self, request: httpx.Request) -> httpx.Response:
        url = request.url
        if url.scheme != "http":
            raise httpx.UnsupportedProtocol(
                f"this transport speaks http:// only, not {url.scheme}://", request=request
            )
        timeouts: dict[str, float | None] = request.extensions.get("timeout", {})
        body = request.read()
        lines = header_lines(
            (name, value) for name, value in request.headers.raw if name.lower() not in _OWN_HEADERS
        )
        head = request_head(request.method, url.raw_path.decode("ascii"), lines, body)
        answer = self.exchange((url.host, url.port or 80), request.method, head, body, timeouts)
        return _response(answer, request)

    def exchange(
        self,
        key: _Key,
        method: str,
        head: bytes,
        body: bytes | None,
        timeouts: Mapping[str, float | None],
    ) -> Answer:
        """One request (its head built by :func:`~clients._http_wire.request_head`) over a kept
        connection to ``key`` (or a new one), its response read whole."""
        wire = self._take(key) or Wire.open(*key, timeouts.get("connect"))
        try:
            answer = wire.exchange(method, head, body, timeouts.get("write"), timeouts.get("read"))
        except BaseException:
            wire.close()
            raise
        if answer.will_close:
            wire.close()
        else:
            self._give(key, wire)
        return answer

    def close(self) -> None:
        with self._lock:
            self._closed = True
            idle, self._idle = self._idle, {}
        for connections in idle.values():
            for connection in connections:
                connection.close()

    def _take(self, key: _Key) -> Wire | None:
        """An idle connection to ``key`` still open and quiet, if one is kept."""
        while True:
            with self._lock:
                kept = self._idle.get(key)
                if not kept:
                    return None
                connection = kept.pop()
            if connection.quiet():
                return connection
            connection.close()

    def _give(self, key: _Key, connection: Wire) -> None:
        with self._lock:
            kept = self._idle.setdefault(key, [])
            if not self._closed and len(kept) < self.max_idle:
                kept.append(connection)
                return
        connection.close()


def _response(answer: Answer, request: httpx.Request) -> httpx.Response:
    return httpx.Response(
        answer.status,
        headers=answer.headers,
        content=answer.content,
        extensions={"http_version": b"HTTP/1.1", "reason_phrase": answer.reason.encode()},
        request=request,
    )


class _DirectResponse(httpx.Response):
    """An answer of :meth:`Origin.request`: its ``request`` (method and URL) made only when
    asked for (few parsers ask)."""

    _asked: tuple[str, str] | None = None

    @property
    def request(self) -> httpx.Request:
        if self._request is None and self._asked is not None:
            self._request = httpx.Request(*self._asked)
        return super().request

    @request.setter
    def request(self, value: httpx.Request) -> None:
        self._request = value


class Origin:
    """The direct way to one server (``base_url``, ``http://``) over a transport's pool:
    requests built as bytes, answers as ``httpx.Response`` (module doc)."""

    def __init__(
        self,
        transport: KeepAliveTransport,
        base_url: str,
        headers: Mapping[str, str],
        timeout: float | None,
    ) -> None:
        url = httpx.URL(base_url)
        if url.scheme != "http":
            raise ValueError(f"the direct way speaks http:// only, not {base_url!r}")
        self._transport = transport
        self._key: _Key = (url.host, url.port or 80)
        self._prefix = url.raw_path.decode("ascii").rstrip("/")
        self._base = base_url.rstrip("/")
        self._timeouts = {"connect": timeout, "write": timeout, "read": timeout}
        host = url.netloc.decode("ascii")
        self._defaults = {"host": ("Host", host), "accept": ("Accept", "*/*")}
        self._defaults["user-agent"] = ("User-Agent", _USER_AGENT)
        for name, value in headers.items():
            self._defaults[name.lower()] = (name, value)
        #: the head's lines when a call adds no header of its own (checked once, on first use)
        self._lines: dict[bool, bytes] = {}

    def request(
        self,
        method: str,
        path: str,
        *,
        params: Mapping[str, str] | None = None,
        json_body: Any = None,
        content: bytes | None = None,
        headers: Mapping[str, str] | None = None,
    ) -> httpx.Response:
        """``method`` ``path`` (under the base URL's path) with the query ``params``, a JSON
        body (``json_body``, unless ``content`` is given) and the call's own ``headers``."""
        target = self._prefix + path
        if params:
            target += "?" + urlencode(params)
        body = content
        as_json = body is None and json_body is not None
        if as_json:
            body = json.dumps(
                json_body, ensure_ascii=False, separators=(",", ":"), allow_nan=False
            ).encode("utf-8")
        lines = self._header_lines(as_json, headers)
        head = request_head(method, target, lines, body)
        answer = self._transport.exchange(self._key, method, head, body, self._timeouts)
        # the body is read already: given as a stream, and kept as read, as httpx keeps it
        response = _DirectResponse(
            answer.status,
            headers=answer.headers,
            stream=httpx.ByteStream(answer.content),
            extensions={"http_version": b"HTTP/1.1", "reason_phrase": answer.reason.encode()},
        )
        response._content = answer.content
        response.is_stream_consumed = response.is_closed = True
        response._asked = (method, self._base + target)
        return response

    def _header_lines(self, as_json: bool, headers: Mapping[str, str] | None) -> bytes:
        if not headers:
            kept = self._lines.get(as_json)
            if kept is None:
                kept = self._lines[as_json] = header_lines(self._merged(as_json, {}))
            return kept
        return header_lines(self._merged(as_json, headers))

    def _merged(self, as_json: bool, headers: Mapping[str, str]) -> list[tuple[str, str]]:
        merged = dict(self._defaults)
        if as_json:
            merged["content-type"] = ("Content-Type", "application/json")
        for name, value in headers.items():
            merged[name.lower()] = (name, value)
        return list(merged.values())
