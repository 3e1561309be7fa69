"""A websocket's bounded send queue: what a socket that only sends has waiting for its reader.

:class:`SendQueue` holds at most ``limit`` messages. The message that would go past the limit is
replaced by :data:`OVERFLOW`, and nothing after it is kept: :meth:`SendQueue.drain` sends the
messages in order and, on reaching :data:`OVERFLOW`, closes the socket with 1008 and the reason
``send queue over N messages``. The reader can connect again. Used by ``WS /revisions`` and
``WS /activity``.
"""

from __future__ import annotations

import asyncio
import contextlib
import json
from typing import Any, Final

from fastapi import WebSocket, WebSocketDisconnect

POLICY_VIOLATION: Final = 1008

#: what the queue holds, in place of a message, once its reader fell behind
OVERFLOW: dict[str, Any] = {}


class SendQueue:
    """One socket's messages waiting to be sent, at most ``limit`` of them (loop thread only)."""

    def __init__(self, limit: int) -> None:
        self.limit = limit
        #: unbounded, but fed only while it holds fewer than ``limit`` messages
        self.queue: asyncio.Queue[dict[str, Any]] = asyncio.Queue()
        self.overflowed = False

    def put(self, message: dict[str, Any]) -> None:
        """Queue ``message``; past the limit, queue :data:`OVERFLOW` once and nothing more."""
        if self.overflowed:
            return
        if self.queue.qsize() >= self.limit:
            self.overflowed = True
            message = OVERFLOW
        self.queue.put_nowait(message)

    async def drain(self, websocket: WebSocket) -> None:
        """Send the queued messages as they come, until the socket closes or the queue
        overflowed (then close it with 1008)."""
        with contextlib.suppress(WebSocketDisconnect, RuntimeError):
            while True:
                message = await self.queue.get()
                if message is OVERFLOW:
                    await websocket.close(
                        POLICY_VIOLATION, f"send queue over {self.limit} messages"
                    )
                    return
                await websocket.send_text(json.dumps(message, ensure_ascii=False))
