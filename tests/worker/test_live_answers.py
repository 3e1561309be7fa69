"""The frames socket's writer: every message answered, in order, whatever a frame raised."""

from __future__ import annotations

import asyncio
from typing import Any

from worker.live import Answer, _write_answers


class _Socket:
    """What the writer sends through: the messages, kept; the test's event once ``wanted``
    came."""

    def __init__(self, wanted: int) -> None:
        self.sent: list[Any] = []
        self.wanted = wanted
        self.done = asyncio.Event()

    async def send_json(self, data: Any) -> None:
        self.sent.append(data)
        if len(self.sent) == self.wanted:
            self.done.set()


def test_a_frame_failing_unexpectedly_is_answered_and_the_next_answers_still_go() -> None:
    async def scenario() -> tuple[list[Any], bool]:
        loop = asyncio.get_running_loop()
        failing: asyncio.Future[Any] = loop.create_future()
        failing.set_exception(RuntimeError("the sink broke"))
        answers: asyncio.Queue[Answer] = asyncio.Queue()
        answers.put_nowait(failing)
        answers.put_nowait({"error": "parse_error", "message": "not JSON", "detail": {}})
        socket = _Socket(wanted=2)
        writer = asyncio.create_task(_write_answers(socket, answers))  # type: ignore[arg-type]
        told = asyncio.ensure_future(socket.done.wait())
        await asyncio.wait({writer, told}, return_when=asyncio.FIRST_COMPLETED)
        stopped = writer.done()
        writer.cancel()
        told.cancel()
        return socket.sent, stopped

    sent, stopped = asyncio.run(scenario())
    assert not stopped  # the writer carries on: the client waiting on its answers gets them
    assert [m["error"] for m in sent] == ["internal", "parse_error"]
    assert "RuntimeError" in sent[0]["message"]
