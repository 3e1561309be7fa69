"""One frame in, its reply out: the method looked up, its arguments bound, its handler run.

Every frame gets a reply except ``close`` (:data:`~api.oro_socket.methods.CLOSE`): a bad frame
(:class:`~api.oro_socket.framing.BadFrame`), an unknown method, arguments that do not fit, and
an error of the core or of a handler are each one ``error`` reply whose message names the
method and what it takes. An error as KnowledgeCore writes it: the name ``kberror``, then the
``repr`` of the text.
"""

from __future__ import annotations

import logging
from typing import Final

from api.oro_socket import framing
from api.oro_socket.arguments import ArgumentError
from api.oro_socket.methods import Closing
from api.oro_socket.session import Session
from api.oro_socket.table import METHODS
from contracts.errors import OroError

_log = logging.getLogger(__name__)

#: KnowledgeCore's name for every error
ERROR_NAME: Final = "kberror"


def error_reply(message: str) -> bytes:
    """An error as KnowledgeCore writes it: its name, then the ``repr`` of the text."""
    return framing.error(ERROR_NAME, repr(message))


async def answer(session: Session, frame: framing.Frame) -> bytes | Closing:
    """The reply to one frame (``close``: no reply). Most handlers never suspend: the
    connection runs this eagerly and only makes a task of it when it does."""
    if isinstance(frame, framing.BadFrame):
        where = f"{frame.method}: " if frame.method else ""
        return error_reply(where + frame.message)
    method = METHODS.get(frame.method)
    if method is None:
        return error_reply(
            f"unknown method {frame.method!r} (names are case-sensitive): methods() lists"
            " KnowledgeCore's with their arguments, listMethods() every one served"
        )
    try:  # the signature's text is written only into an error (the method's, once resolved)
        positional, keywords = method.decode(method.signature, frame.lines)
        method = method.resolve(positional, keywords)
        arguments = method.signature.bind(positional, keywords)
        result = await method.handler(session, arguments)
        if isinstance(result, Closing):
            return result
        return framing.ok(result)
    except ArgumentError as error:
        return error_reply(error.message)
    except OroError as error:  # the core's, and the query processes' (cut, busy, crashed)
        return error_reply(f"{method.signature.text()}: {error.message}")
    except (TypeError, ValueError) as error:  # a value JSON cannot hold
        _log.exception("ORO socket: %s failed", frame.method)
        return error_reply(f"{method.signature.text()}: the server failed on this call ({error})")
