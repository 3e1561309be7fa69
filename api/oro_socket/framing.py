"""The ORO socket's framing, sans I/O: bytes in, requests out; replies, errors and events as bytes.

A request is a method name on the first line, one argument per further line, then the five bytes
``#end#`` (matched anywhere, no escaping; whitespace after it belongs to the next request and is
stripped). Each request is decoded as UTF-8 whole, split on ``\\n``, each line stripped (``\\r\\n``
and indentation are accepted); blank argument lines are skipped.

:class:`FrameReader` bounds what it holds: a request over ``max_request_bytes`` or with a line
over ``max_line_bytes`` is not kept; everything up to its ``#end#`` is discarded and it comes out
as one :class:`BadFrame`, so the connection stays usable. A request that is not UTF-8 text, or
whose first line is no method name, is a :class:`BadFrame` too.

Every server message ends with ``#end#\\n``: ``ok\\n<json>\\n#end#\\n`` (or ``ok\\n#end#\\n`` when
there is no value), ``error\\n<name>\\n<message>\\n#end#\\n`` and
``event\\n<id>\\n<json>\\n#end#\\n``. The JSON is one line; a ``#`` in it is written ``\\u0023``,
so that no value can hold the terminator; a lone surrogate is written as its escape.
"""

from __future__ import annotations

import enum
import json
import re
from dataclasses import dataclass
from typing import Any, Final

END: Final = b"#end#"
#: a method name: what the first line of a request must be
_METHOD: Final = re.compile(r"[A-Za-z_][A-Za-z0-9_]*")
_SEPARATORS: Final = (", ", ": ")


@dataclass(frozen=True, slots=True)
class Request:
    """One framed request: its method name and its argument lines (stripped, none blank)."""

    method: str
    lines: tuple[str, ...]


class FrameProblem(enum.Enum):
    """Why a frame is no request."""

    TOO_LARGE = "too_large"
    LINE_TOO_LONG = "line_too_long"
    NOT_TEXT = "not_text"
    NO_METHOD = "no_method"
    STALLED = "stalled"


@dataclass(frozen=True, slots=True)
class BadFrame:
    """A frame that is no request, and what to tell its sender."""

    problem: FrameProblem
    message: str
    #: the method named on its first line, when it could be read
    method: str | None = None


Frame = Request | BadFrame


class FrameReader:
    """Cuts a byte stream into frames, holding at most one bounded, unfinished request."""

    def __init__(self, max_request_bytes: int, max_line_bytes: int) -> None:
        self.max_request_bytes = max_request_bytes
        self.max_line_bytes = max_line_bytes
        self._within = min(max_request_bytes, max_line_bytes)
        self._buffer = bytearray()
        #: where the search for the terminator resumes in the buffer
        self._scan_from = 0
        #: what makes the request being discarded bad, until its ``#end#``
        self._discarding: BadFrame | None = None

    @property
    def holds_partial(self) -> bool:
        """Whether part of a request (not only whitespace) has come without its ``#end#``."""
        return self._discarding is not None or bool(self._buffer.strip())

    def feed(self, data: bytes) -> list[Frame]:
        """The frames ``data`` completes, in order."""
        self._buffer += data
        frames: list[Frame] = []
        while True:
            at = self._buffer.find(END, self._scan_from)
            if at < 0:
                break
            raw = bytes(self._buffer[:at])
            del self._buffer[: at + len(END)]
            self._scan_from = 0
            if self._discarding is not None:
                frames.append(self._discarding)
                self._discarding = None
            else:
                frames.append(self._frame(raw))
        self._scan_from = max(0, len(self._buffer) - len(END) + 1)
        if self._discarding is None:
            self._discarding = self._over_a_limit()
        if self._discarding is not None:
            # keep only what may be the start of the terminator
            del self._buffer[: self._scan_from]
            self._scan_from = 0
        return frames

    def drop_partial(self, why: str) -> BadFrame | None:
        """Forget the unfinished request (its sender stalled): the frame to answer it with."""
        if not self.holds_partial:
            return None
        method = self._discarding.method if self._discarding is not None else None
        if method is None:
            method = _first_line_method(bytes(self._buffer))
        self._buffer.clear()
        self._scan_from = 0
        self._discarding = None
        return BadFrame(FrameProblem.STALLED, why, method)

    def _over_a_limit(self) -> BadFrame | None:
        buffer = self._buffer
        if len(buffer) <= self._within:
            return None  # no longer than the smaller limit: within both
        method = _first_line_method(bytes(buffer[:256]))
        if len(buffer) > self.max_request_bytes:
            return BadFrame(FrameProblem.TOO_LARGE, self._too_large(), method)
        tail = len(buffer) - (buffer.rfind(b"\n") + 1)
        if tail > self.max_line_bytes:
            return BadFrame(FrameProblem.LINE_TOO_LONG, self._line_too_long(), method)
        return None

    def _too_large(self) -> str:
        return f"request too large: over the {self.max_request_bytes} byte limit (discarded)"

    def _line_too_long(self) -> str:
        return f"request too large: a line over the {self.max_line_bytes} byte limit (discarded)"

    def _frame(self, raw: bytes) -> Frame:
        # the method's name is read for a bad frame only (its error names it)
        if len(raw) > self.max_request_bytes:
            return BadFrame(
                FrameProblem.TOO_LARGE, self._too_large(), _first_line_method(raw[:256])
            )
        limit = self.max_line_bytes
        if len(raw) > limit and any(len(line) > limit for line in raw.split(b"\n")):
            return BadFrame(
                FrameProblem.LINE_TOO_LONG, self._line_too_long(), _first_line_method(raw[:256])
            )
        try:
            text = raw.decode("utf-8")
        except UnicodeDecodeError as error:
            return BadFrame(
                FrameProblem.NOT_TEXT,
                f"request is not UTF-8 text (byte {error.start} of the request)",
                _first_line_method(raw[:256]),
            )
        lines = [line.strip() for line in text.strip().split("\n")]
        if not lines[0]:
            return BadFrame(
                FrameProblem.NO_METHOD, "empty request: no method name before the terminator"
            )
        if _METHOD.fullmatch(lines[0]) is None:
            shown = lines[0] if len(lines[0]) <= 80 else lines[0][:80] + "…"
            return BadFrame(
                FrameProblem.NO_METHOD,
                f"{shown!r} is no method name (letters, digits and '_', not starting with a digit)",
            )
        return Request(lines[0], tuple(line for line in lines[1:] if line))


def _first_line_method(raw: bytes) -> str | None:
    first = raw.lstrip().split(b"\n", 1)[0].strip()
    try:
        name = first.decode("ascii")
    except UnicodeDecodeError:
        return None
    return name if _METHOD.fullmatch(name) else None


# -- what the server sends ------------------------------------------------------------------------


class NoValue(enum.Enum):
    """A success with no value (``ok\\n#end#\\n``)."""

    NONE = "none"


NO_VALUE: Final = NoValue.NONE


@dataclass(frozen=True, slots=True)
class Raw:
    """A success whose value line is sent as it is, not as JSON (oro-server's bare event ids)."""

    line: str


@dataclass(frozen=True, slots=True)
class Json:
    """A success whose value is already JSON text (one line; its ``#`` are escaped here)."""

    text: str


_ENCODER: Final = json.JSONEncoder(ensure_ascii=False, separators=_SEPARATORS, allow_nan=False)


def json_line(value: Any) -> bytes:
    """``value`` as one line of JSON, UTF-8, with no ``#`` (written ``\\u0023``)."""
    return _line(_ENCODER.encode(value))


def _line(text: str) -> bytes:
    # a lone surrogate (echoed input) becomes its JSON escape: the bytes stay valid UTF-8
    return text.replace("#", "\\u0023").encode("utf-8", "backslashreplace")


def ok(value: Any | NoValue | Raw | Json = NO_VALUE) -> bytes:
    if value is NO_VALUE:
        return b"ok\n#end#\n"
    if isinstance(value, Json):
        return b"ok\n" + _line(value.text) + b"\n#end#\n"
    if isinstance(value, Raw):
        return b"ok\n" + value.line.encode("utf-8", "backslashreplace") + b"\n#end#\n"
    return b"ok\n" + json_line(value) + b"\n#end#\n"


def error(name: str, message: str) -> bytes:
    """An error reply: ``message`` on one line, with no terminator in it."""
    line = " ".join(message.splitlines()).replace("#end#", "#end\\x23")
    return f"error\n{name}\n{line}\n#end#\n".encode("utf-8", "backslashreplace")


def event(subscription: str, payload: Any | Raw) -> bytes:
    line = payload.line.encode() if isinstance(payload, Raw) else json_line(payload)
    return f"event\n{subscription}\n".encode() + line + b"\n#end#\n"
