"""A keep-alive HTTP/1.1 transport for httpx over the standard library's ``http.client``.

httpx's default transport reads HTTP in pure Python (httpcore over h11); ``http.client`` reads
a response's head in C. :class:`KeepAliveTransport` is what
:class:`~clients.knowledge.KnowledgeClient` sends its ``http://`` requests through unless it is
given a transport or an http client, and only where it reaches the server directly
(:func:`reaches_directly`: ``https://``, or a proxy of the environment, go through httpx's own).
What it promises:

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
  it maps httpcore's. A connection a request failed on is closed, never
  given back.
- **The request as httpx built it.** Its headers, in order, and its body (read whole, sent with
  its length); the response's status, headers and body, which httpx decodes as it decodes
  httpcore's.
"""

from __future__ import annotations

import http.client
import select
import socket
import threading
import urllib.request
from typing import Final

import httpx

#: idle connections kept per host and port, by default
MAX_IDLE: Final = 20
_Key = tuple[str, int]
#: request headers this transport writes itself (the body is always sent whole, with its length)
_OWN_HEADERS: Final = frozenset({b"content-length", b"transfer-encoding"})
_WITH_BODY: Final = frozenset({"POST", "PUT", "PATCH"})


def reaches_directly(base_url: str) -> bool:
    """Whether ``base_url`` is ``http://`` reached directly: no proxy of the environment
    (``HTTP_PROXY``, ``ALL_PROXY``, unless ``NO_PROXY`` names the host) applies to it, so the
    kept-alive ``http.client`` transport may carry it; otherwise httpx's own does, proxy and
    all."""
    if not base_url.startswith("http://"):
        return False
    proxies = urllib.request.getproxies_environment()
    if not (proxies.get("http") or proxies.get("all")):
        return True
    return bool(urllib.request.proxy_bypass(httpx.URL(base_url).host))


class KeepAliveTransport(httpx.BaseTransport):
    """``httpx.Client(transport=KeepAliveTransport())``: ``http://`` over kept-alive
    ``http.client`` connections (module doc)."""

    def __init__(self, max_idle: int = MAX_IDLE) -> None:
        self.max_idle = max_idle
        self._idle: dict[_Key, list[http.client.HTTPConnection]] = {}
        self._lock = threading.Lock()
        self._closed = False

    def handle_request(self, request: httpx.Request) -> httpx.Response:
        url = request.url
        if url.scheme != "http":
            raise httpx.UnsupportedProtocol(
                f"this transport speaks http:// only, not {url.scheme}://", request=request
            )
        timeouts: dict[str, float | None] = request.extensions.get("timeout", {})
        key = (url.host, url.port or 80)
        connection = self._take(key) or _open(key, timeouts.get("connect"), request)
        try:
            response = _exchange(connection, request, timeouts)
        except BaseException:
            connection.close()
            raise
        if response.will_close:
            connection.close()
        else:
            self._give(key, connection)
        return httpx.Response(
            response.status,
            headers=response.headers,
            content=response.content,
            extensions={"http_version": b"HTTP/1.1", "reason_phrase": response.reason.encode()},
            request=request,
        )

    def close(self) -> None:
        with self._lock:
            self._closed = True
            idle, self._idle = self._idle, {}
        for connections in idle.values():
            for connection in connections:
                connection.close()

    def _take(self, key: _Key) -> http.client.HTTPConnection | None:
        """An idle connection to ``key`` still open and quiet, if one is kept."""
        while True:
            with self._lock:
                kept = self._idle.get(key)
                if not kept:
                    return None
                connection = kept.pop()
            if _quiet(connection):
                return connection
            connection.close()

    def _give(self, key: _Key, connection: http.client.HTTPConnection) -> None:
        with self._lock:
            kept = self._idle.setdefault(key, [])
            if not self._closed and len(kept) < self.max_idle:
                kept.append(connection)
                return
        connection.close()


class _Answer:
    """A response read whole: what :class:`httpx.Response` is built from."""

    __slots__ = ("content", "headers", "reason", "status", "will_close")

    def __init__(self, response: http.client.HTTPResponse) -> None:
        self.content = response.read()
        self.status = response.status
        self.reason = response.reason
        self.headers = response.getheaders()
        self.will_close = response.will_close


def _open(key: _Key, timeout: float | None, request: httpx.Request) -> http.client.HTTPConnection:
    host, port = key
    connection = http.client.HTTPConnection(host, port, timeout=timeout)
    try:
        connection.connect()
    except TimeoutError as error:
        connection.close()
        raise httpx.ConnectTimeout(
            f"connecting to {host}:{port}: {error}", request=request
        ) from error
    except OSError as error:
        connection.close()
        raise httpx.ConnectError(
            f"connecting to {host}:{port}: {error}", request=request
        ) from error
    assert connection.sock is not None
    connection.sock.setsockopt(socket.IPPROTO_TCP, socket.TCP_NODELAY, 1)
    return connection


def _quiet(connection: http.client.HTTPConnection) -> bool:
    """Whether a kept connection is still open with nothing to read (an idle one that is
    readable has been closed by the server, or holds bytes no request asked for)."""
    sock = connection.sock
    if sock is None:
        return False
    poller = select.poll()
    poller.register(sock, select.POLLIN | select.POLLPRI)
    return not poller.poll(0)


def _exchange(
    connection: http.client.HTTPConnection,
    request: httpx.Request,
    timeouts: dict[str, float | None],
) -> _Answer:
    """Send ``request`` and read its response whole, failures as httpx's exceptions."""
    body = request.read()
    sock = connection.sock
    assert sock is not None
    try:
        sock.settimeout(timeouts.get("write"))
        connection.putrequest(
            request.method,
            request.url.raw_path.decode("ascii"),
            skip_host=True,
            skip_accept_encoding=True,
        )
        for name, value in request.headers.raw:
            if name.lower() not in _OWN_HEADERS:
                connection.putheader(name, value)
        if body or request.method in _WITH_BODY:
            connection.putheader(b"Content-Length", str(len(body)).encode("ascii"))
        connection.endheaders(body or None)
    except TimeoutError as error:
        raise httpx.WriteTimeout(str(error) or "write timed out", request=request) from error
    except OSError as error:
        raise httpx.WriteError(str(error) or type(error).__name__, request=request) from error
    except (ValueError, http.client.HTTPException) as error:  # a header HTTP cannot carry
        raise httpx.LocalProtocolError(str(error), request=request) from error
    try:
        sock.settimeout(timeouts.get("read"))
        return _Answer(connection.getresponse())
    except TimeoutError as error:
        raise httpx.ReadTimeout(str(error) or "read timed out", request=request) from error
    except http.client.HTTPException as error:
        message = str(error) or type(error).__name__
        raise httpx.RemoteProtocolError(message, request=request) from error
    except OSError as error:
        raise httpx.ReadError(str(error) or type(error).__name__, request=request) from error
