"""The limits more than one layer needs: their defaults, and the JSON depth check.

A server's own limits are settings (``api.settings.ServerSettings``, the geometry worker's
arguments); the defaults they share are here, once, with their units in their names.

JSON parsers recurse once per level (Python's ``json`` stops at its recursion limit, with a
``RecursionError``; pydantic's at 200 levels), and no request of the project nests more than a
few levels, so the depth is bounded first, in one pass that skips strings (:func:`json_too_deep`),
by every server, for every HTTP body read as JSON and for each websocket message.
"""

from __future__ import annotations

import json
from array import array
from functools import partial
from itertools import accumulate
from operator import lt
from typing import Final

from contracts.errors import JsonTooDeep

#: The deepest a JSON document may nest (objects and arrays), levels: the knowledge server's
#: default (``ServerSettings.max_json_depth``) and the stand-alone geometry worker's.
DEFAULT_MAX_JSON_DEPTH: Final = 64
#: The largest request body a server takes by default, bytes: the knowledge server's default
#: (``ServerSettings.max_body_bytes``) and the stand-alone geometry worker's.
DEFAULT_MAX_BODY_BYTES: Final = 4 * 1024 * 1024
#: The most frames one geometry frames websocket may have sent and not had answered before it is
#: no longer read from: the knowledge server's default (``ServerSettings.max_ws_waiting_frames``)
#: and the stand-alone geometry worker's.
DEFAULT_MAX_WAITING_FRAMES: Final = 64
#: The longest request URL (path and query) a server takes, bytes: httptools' own limit, past
#: which the HTTP layer answers 414 (``serving.http_protocol``).
MAX_URL_BYTES: Final = 65_535
#: The longest text of one activity log entry (``POST /activity``), characters: the server
#: refuses a longer one, and :class:`clients.activity.ActivityClient` posts a longer text as
#: several entries.
ACTIVITY_TEXT_CHARS: Final = 4000
#: The most entries one ``POST /activity`` may hold.
ACTIVITY_ENTRIES_PER_POST: Final = 100

# openers as +1, closers as -1 (signed bytes), quotes kept (to cut strings out), all else dropped
_OPEN, _CLOSE = b"\x01", b"\xff"
_AS_STEPS: Final = bytes.maketrans(b"[{]}", _OPEN * 2 + _CLOSE * 2)
_NOT_STEPS: Final = bytes(b for b in range(256) if b not in b'[]{}"')


def json_too_deep(document: bytes | str, max_depth: int) -> JsonTooDeep | None:
    """The 400 for a JSON ``document`` nested more than ``max_depth`` levels (objects and
    arrays, whatever their kind; brackets inside strings do not count), ``None`` when it is
    not. Text that is no JSON is measured all the same (its parser then says what is wrong);
    bytes are read as JSON reads them (UTF-8, or the UTF-16 or UTF-32 its first bytes show).

    Every step runs in C: a document with no more brackets than ``max_depth`` is passed after
    counting them; else its brackets are kept as steps up and down, its strings cut out (JSON
    has no quote outside strings but theirs, and no backslash), and the running depth compared
    with the limit, stopping where it is first passed."""
    if isinstance(document, str):
        if document.count("[") + document.count("{") <= max_depth:
            return None
        raw = document.encode("utf-8", "surrogatepass")
    else:
        if document.count(b"[") + document.count(b"{") <= max_depth:
            return None
        raw = document
        encoding = json.detect_encoding(document)
        if encoding not in ("utf-8", "utf-8-sig"):
            try:
                raw = document.decode(encoding).encode("utf-8", "surrogatepass")
            except UnicodeDecodeError:
                return None  # no text: its parser refuses it before any nesting
    if b"\\" in raw:  # escapes: an escaped backslash, then an escaped quote, is no quote
        raw = raw.replace(b"\\\\", b"").replace(b'\\"', b"")
    steps = raw.translate(_AS_STEPS, _NOT_STEPS)
    if b'"' in steps:  # what is between quotes is inside a string: every other piece
        steps = b"".join(steps.split(b'"')[::2])
    if steps.count(_OPEN) <= max_depth:
        return None
    # a run of openers nests one level each: the usual deep document is found here, at once
    too_deep = _OPEN * (max_depth + 1) in steps or (
        next(filter(partial(lt, max_depth), accumulate(array("b", steps))), None) is not None
    )
    if not too_deep:
        return None
    return JsonTooDeep(
        f"the JSON document nests more than {max_depth} levels of objects and arrays (the "
        "limit, the setting max_json_depth)",
        max_json_depth=max_depth,
    )
