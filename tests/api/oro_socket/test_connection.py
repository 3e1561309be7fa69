"""How a connection runs its requests: eagerly, in a task when a handler suspends or hands a
query to its process, and in request order either way; a handler's unexpected failure is one
``error`` reply, and the connection goes on.

Extra methods are put in the table for these tests only (``monkeypatch``), on a live server.
"""

from __future__ import annotations

import asyncio
import json
import socket

import pytest

from api.oro_socket import dispatch
from api.oro_socket.arguments import Arguments, Param, Signature
from api.oro_socket.methods import Method, Result
from api.oro_socket.session import Session
from api.oro_socket.table import METHODS
from tests.api.oro_socket.conftest import RawClient


async def _suspends(session: Session, args: Arguments) -> Result:
    """Suspends twice (a bare yield, then a future the loop resolves later), then answers."""
    await asyncio.sleep(0)
    future: asyncio.Future[int] = asyncio.get_running_loop().create_future()
    asyncio.get_running_loop().call_soon(future.set_result, args.raw("n"))
    return await future


async def _fails_later(session: Session, args: Arguments) -> Result:
    await asyncio.sleep(0)
    raise RuntimeError("a bug, after a suspension")


async def _fails_at_once(session: Session, args: Arguments) -> Result:
    raise RuntimeError("a bug")


@pytest.fixture(autouse=True)
def extra_methods(monkeypatch: pytest.MonkeyPatch) -> None:
    extra = {
        "suspends": Method(Signature("suspends", (Param("n"),)), _suspends),
        "failsLater": Method(Signature("failsLater"), _fails_later),
        "failsAtOnce": Method(Signature("failsAtOnce"), _fails_at_once),
    }
    monkeypatch.setattr(dispatch, "METHODS", {**METHODS, **extra})


def value(message: list[str]) -> object:
    assert message[0] == "ok", message
    return json.loads(message[1]) if len(message) > 1 else None


def test_a_handler_that_suspends_is_answered_in_request_order(raw: RawClient) -> None:
    raw.send("suspends\n1\n#end#version\n#end#suspends\n2\n#end#")
    fact = '["ball isOn table"]'
    raw.send(f"update\n{fact}\n#end#suspends\n3\n#end#exist\n{fact}\n#end#")
    assert value(raw.message()) == 1
    assert value(raw.message()) == "2.10.1"
    assert value(raw.message()) == 2
    assert raw.message() == ["ok"]
    assert value(raw.message()) == 3
    assert value(raw.message()) is True


def test_a_query_handed_to_its_process_keeps_the_order_of_the_replies(raw: RawClient) -> None:
    raw.send('update\n["ball weighs 1500", "cup weighs 200"]\n#end#')
    assert raw.message() == ["ok"]
    # a filter sends the find to the query process; the requests behind it wait their turn
    raw.send("find\nw\n[?x weighs ?w]\n[?w >= 1000]\n#end#version\n#end#")
    raw.send("find\nx\n[?x weighs ?w]\n[?w < 1000]\n#end#")
    assert value(raw.message()) == [1500]
    assert value(raw.message()) == "2.10.1"
    assert value(raw.message()) == ["cup"]


@pytest.mark.parametrize("method", ["failsAtOnce", "failsLater"])
def test_a_handler_s_unexpected_failure_is_an_error_reply_and_the_connection_goes_on(
    raw: RawClient, method: str
) -> None:
    raw.send(f"{method}\n#end#version\n#end#")
    reply = raw.message()
    assert reply[:2] == ["error", "kberror"] and "the server failed on this call" in reply[2]
    assert value(raw.message()) == "2.10.1"


def test_requests_sent_before_the_client_s_eof_are_answered_then_the_connection_closes(
    raw: RawClient,
) -> None:
    raw.send('update\n["ball weighs 1500"]\n#end#')
    assert raw.message() == ["ok"]
    # the first goes to the query process (a filter): EOF comes while it runs
    raw.send("find\nw\n[?x weighs ?w]\n[?w >= 1000]\n#end#suspends\n4\n#end#version\n#end#")
    raw.sock.shutdown(socket.SHUT_WR)
    assert value(raw.message()) == [1500]
    assert value(raw.message()) == 4
    assert value(raw.message()) == "2.10.1"
    assert raw.at_eof()
