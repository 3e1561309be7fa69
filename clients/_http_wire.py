"""HTTP/1.1 on one socket: a request written in one send, its response read whole.

What :mod:`clients._http11`'s pool sends over each kept connection. :class:`Wire` owns the
socket and a read buffer; :meth:`Wire.exchange` writes a request (its head built by
:func:`request_head`) and reads the response (:class:`Answer`). What it reads, as RFC 9112
frames a response:

- the status line (``HTTP/1.1`` or ``HTTP/1.0``) and the header fields (an obsolete folded line
  joins the field before it); an interim ``1xx`` answer (not ``101``) is skipped;
- the body: none for ``HEAD``, ``204`` and ``304``; ``Transfer-Encoding: chunked`` read chunk by
  chunk (trailers skipped); else ``Content-Length`` bytes; else up to the server's close;
- whether the connection closes after it: ``Connection: close``, HTTP/1.0 without
  ``keep-alive``, or a body read up to the close.

Failures are httpx's exceptions: a header value that would break the head (CR, LF or NUL), or a
name that is no token, :class:`httpx.LocalProtocolError` before anything is sent; a server that
closes early or answers what is not HTTP/1.x, :class:`httpx.RemoteProtocolError`; the socket's
timeouts and errors :class:`httpx.WriteTimeout` / :class:`httpx.WriteError` while sending,
:class:`httpx.ReadTimeout` / :class:`httpx.ReadError` while reading.
"""

from __future__ import annotations

import re
import select
import socket
from collections.abc import Iterable
from typing import Final

import httpx

Headers = list[tuple[bytes, bytes]]

#: the longest response head read (status line and fields)
MAX_HEAD_BYTES: Final = 64 * 1024
_READ_BYTES: Final = 256 * 1024
#: a field name: an RFC 9110 token
_TOKEN: Final = re.compile(rb"[!#$%&'*+\-.^_`|~0-9A-Za-z]+")
_BAD_VALUE: Final = re.compile(rb"[\r\n\x00]")
#: a chunk's size: hex digits (RFC 9112's chunk-size)
_HEX: Final = re.compile(rb"[0-9A-Fa-f]+")
_NO_BODY_STATUSES: Final = frozenset({204, 304})


def _bytes(text: str | bytes) -> bytes:
    return text if isinstance(text, bytes) else text.encode("latin-1")


def header_lines(headers: Iterable[tuple[str | bytes, str | bytes]]) -> bytes:
    """``Name: value\\r\\n`` for each header, checked: a name that is no token, or a value with
    CR, LF or NUL, is :class:`httpx.LocalProtocolError` (a text not in Latin-1 too)."""
    lines = []
    for given_name, given_value in headers:
        try:
            name, value = _bytes(given_name), _bytes(given_value)
        except UnicodeEncodeError as error:
            raise httpx.LocalProtocolError(f"a header not in Latin-1: {error}") from error
        if _TOKEN.fullmatch(name) is None:
            raise httpx.LocalProtocolError(f"invalid header name {name!r}")
        if _BAD_VALUE.search(value) is not None:
            raise httpx.LocalProtocolError(f"invalid header value {value!r} (of {name!r})")
        lines.append(name + b": " + value.strip(b" \t") + b"\r\n")
    return b"".join(lines)


def request_head(method: str, target: str, lines: bytes, body: bytes | None) -> bytes:
    """A request's head: the request line, the checked ``lines`` (:func:`header_lines`), and
    ``Content-Length`` for a body (or for a method that carries one, with none)."""
    head = f"{method} {target} HTTP/1.1\r\n".encode("ascii") + lines
    if body or method in ("POST", "PUT", "PATCH"):
        head += b"Content-Length: %d\r\n" % len(body or b"")
    return head + b"\r\n"


class Answer:
    """A response read whole."""

    __slots__ = ("content", "headers", "reason", "status", "will_close")

    def __init__(
        self, status: int, reason: str, headers: Headers, content: bytes, will_close: bool
    ) -> None:
        self.status = status
        self.reason = reason
        self.headers = headers
        self.content = content
        self.will_close = will_close


class Wire:
    """One connection to ``host``:``port`` (opened by :meth:`open`), with its read buffer."""

    __slots__ = ("_buffer", "_timeout", "sock")

    def __init__(self, sock: socket.socket) -> None:
        self.sock = sock
        self._buffer = b""
        self._timeout: float | None = sock.gettimeout()

    @classmethod
    def open(cls, host: str, port: int, timeout: float | None) -> Wire:
        """A new connection; :class:`httpx.ConnectTimeout` or :class:`httpx.ConnectError`."""
        try:
            sock = socket.create_connection((host, port), timeout)
        except TimeoutError as error:
            raise httpx.ConnectTimeout(f"connecting to {host}:{port}: {error}") from error
        except OSError as error:
            raise httpx.ConnectError(f"connecting to {host}:{port}: {error}") from error
        sock.setsockopt(socket.IPPROTO_TCP, socket.TCP_NODELAY, 1)
        return cls(sock)

    def quiet(self) -> bool:
        """Whether the connection is still open with nothing to read (a kept connection that
        is readable has been closed by the server, or holds bytes no request asked for)."""
        if self._buffer:
            return False
        poller = select.poll()
        poller.register(self.sock, select.POLLIN | select.POLLPRI)
        return not poller.poll(0)

    def close(self) -> None:
        self.sock.close()

    def _set_timeout(self, timeout: float | None) -> None:
        if timeout != self._timeout:
            self.sock.settimeout(timeout)
            self._timeout = timeout

    def exchange(
        self,
        method: str,
        head: bytes,
        body: bytes | None,
        write_timeout: float | None,
        read_timeout: float | None,
    ) -> Answer:
        """Send ``head`` (:func:`request_head`) and ``body``, then read the response whole."""
        try:
            self._set_timeout(write_timeout)
            self.sock.sendall(head + body if body else head)
        except TimeoutError as error:
            raise httpx.WriteTimeout(str(error) or "write timed out") from error
        except OSError as error:
            raise httpx.WriteError(str(error) or type(error).__name__) from error
        try:
            self._set_timeout(read_timeout)
            return self._response(method)
        except TimeoutError as error:
            raise httpx.ReadTimeout(str(error) or "read timed out") from error
        except OSError as error:
            raise httpx.ReadError(str(error) or type(error).__name__) from error

    # -- reading -------------------------------------------------------------------------------

    def _fill(self, what: str) -> None:
        """Read more into the buffer; the server's close is a protocol error (``what`` it
        was in the middle of)."""
        chunk = self.sock.recv(_READ_BYTES)
        if not chunk:
            raise httpx.RemoteProtocolError(f"the server closed the connection {what}")
        self._buffer += chunk

    def _line(self, what: str) -> bytes:
        while True:
            end = self._buffer.find(b"\r\n")
            if end >= 0:
                line, self._buffer = self._buffer[:end], self._buffer[end + 2 :]
                return line
            if len(self._buffer) > MAX_HEAD_BYTES:
                raise httpx.RemoteProtocolError(f"a line over {MAX_HEAD_BYTES} bytes ({what})")
            self._fill(what)

    def _take(self, size: int, what: str) -> bytes:
        buffer = self._buffer
        if len(buffer) < size:  # read the rest in as few reads as it comes, joined once
            parts, have = [buffer], len(buffer)
            while have < size:
                chunk = self.sock.recv(max(_READ_BYTES, size - have))
                if not chunk:
                    raise httpx.RemoteProtocolError(f"the server closed the connection {what}")
                parts.append(chunk)
                have += len(chunk)
            buffer = b"".join(parts)
        taken, self._buffer = buffer[:size], buffer[size:]
        return taken

    def _head(self) -> tuple[bytes, int, str, Headers]:
        """The next final response's head: its version, status, reason and fields."""
        while True:
            what = "before its response" if not self._buffer else "in a response's head"
            while (end := self._buffer.find(b"\r\n\r\n")) < 0:
                if len(self._buffer) > MAX_HEAD_BYTES:
                    raise httpx.RemoteProtocolError(f"a response head over {MAX_HEAD_BYTES} bytes")
                self._fill(what)
            head, self._buffer = self._buffer[:end], self._buffer[end + 4 :]
            status_line, *lines = head.split(b"\r\n")
            version, _, rest = status_line.partition(b" ")
            code, _, reason = rest.partition(b" ")
            if version not in (b"HTTP/1.1", b"HTTP/1.0") or not (len(code) == 3 and code.isdigit()):
                problem = f"not an HTTP/1.x status line: {status_line!r:.200}"
                raise httpx.RemoteProtocolError(problem)
            status = int(code)
            if 100 <= status < 200 and status != 101:
                continue  # an interim answer: the final one follows
            return version, status, reason.decode("latin-1"), _fields(lines)

    def _response(self, method: str) -> Answer:
        version, status, reason, headers = self._head()
        connection = b""
        chunked = False
        length: bytes | None = None
        for name, value in headers:
            lower = name.lower()
            if lower == b"content-length":
                length = value
            elif lower == b"transfer-encoding":
                chunked = b"chunked" in value.lower()
            elif lower == b"connection":
                connection = value.lower()
        will_close = b"close" in connection or (
            version == b"HTTP/1.0" and b"keep-alive" not in connection
        )
        if method == "HEAD" or status in _NO_BODY_STATUSES or status < 200:
            content = b""
        elif chunked:
            content = self._chunked()
        elif length is not None:
            if not length.strip().isdigit():
                raise httpx.RemoteProtocolError(f"a Content-Length that is no length: {length!r}")
            content = self._take(int(length), "in a response's body")
        else:
            content, will_close = self._to_close(), True
        return Answer(status, reason, headers, content, will_close)

    def _chunked(self) -> bytes:
        parts: list[bytes] = []
        while True:
            size_line = self._line("in a chunked body")
            size_text = size_line.split(b";", 1)[0].strip()
            if _HEX.fullmatch(size_text) is None:  # int(text, 16) takes "-2", "0x2", "1_0" too
                problem = f"a chunk size that is no size: {size_line!r:.200}"
                raise httpx.RemoteProtocolError(problem)
            size = int(size_text, 16)
            if size == 0:
                while self._line("in a chunked body's trailers"):
                    pass
                return b"".join(parts)
            parts.append(self._take(size, "in a chunked body"))
            if self._take(2, "in a chunked body") != b"\r\n":
                raise httpx.RemoteProtocolError("a chunk not followed by CRLF")

    def _to_close(self) -> bytes:
        parts = [self._buffer]
        self._buffer = b""
        while chunk := self.sock.recv(_READ_BYTES):
            parts.append(chunk)
        return b"".join(parts)


def _fields(lines: list[bytes]) -> Headers:
    fields: Headers = []
    for line in lines:
        if line[:1] in (b" ", b"\t") and fields:  # an obsolete folded line
            name, value = fields[-1]
            fields[-1] = (name, value + b" " + line.strip())
            continue
        name, colon, value = line.partition(b":")
        if not colon or _TOKEN.fullmatch(name) is None:
            raise httpx.RemoteProtocolError(f"not a header field: {line!r:.200}")
        fields.append((name, value.strip(b" \t")))
    return fields
