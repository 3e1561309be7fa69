"""The ORO socket by hand, over a live loopback server: framing, pipelining, events between
replies, malformed frames, errors that keep the connection, limits, a storm of clients."""

from __future__ import annotations

import json
import socket
import threading
from collections.abc import Iterator

import pytest

from api.settings import ServerSettings
from oro_server.kb import KnowledgeBase
from tests.api.oro_socket.conftest import READ_TIMEOUT_S, Live, RawClient, serve


def ok_value(message: list[str]) -> object:
    assert message[0] == "ok", message
    return json.loads(message[1]) if len(message) > 1 else None


def test_methods_lists_every_call_with_its_arguments_and_close(raw: RawClient) -> None:
    listed = ok_value(raw.call("methods"))
    assert isinstance(listed, list)
    assert "find(patterns, vars=None, models=None)" in listed
    assert "close()" in listed and "subscribe(patterns, one_shot=False, models=None)" in listed
    assert not any(entry.startswith(("events", "debugger", "_")) for entry in listed)


def test_pipelined_requests_are_answered_in_order(raw: RawClient) -> None:
    raw.send(
        'update\n["ball isOn table"]\n#end#'
        "version\n#end#\n"
        'exist\n["ball isOn table"]\n#end#'
        'find\n["?x isOn table"]\n#end#'
    )
    assert raw.message() == ["ok"]
    assert ok_value(raw.message()) == "2.10.1"
    assert ok_value(raw.message()) is True
    assert ok_value(raw.message()) == [{"x": "ball"}]


def test_an_event_comes_before_the_reply_to_the_write_that_caused_it(raw: RawClient) -> None:
    subscribed = raw.call("subscribe", '["?o isIn room"]', "false", "null")
    # KnowledgeCore's id: md5 of the sorted patterns, the one-shot flag, the sorted models
    assert ok_value(subscribed) == "evt_91c4412090e4ec3a3d42f3a35c01b6ab"
    raw.send('update\n["alfred isIn room"]\n#end#')
    assert raw.message() == ["event", "evt_91c4412090e4ec3a3d42f3a35c01b6ab", '[{"o": "alfred"}]']
    assert raw.message() == ["ok"]


def test_events_from_another_connection_interleave_whole_with_pipelined_replies(
    live: Live,
) -> None:
    watcher = RawClient(live.oro_port)
    subscription = ok_value(watcher.call("subscribe", '["?o isIn room"]'))
    finds = 60
    watcher.send('find\n["?o isIn room"]\n#end#' * finds)
    writer = RawClient(live.oro_port)
    for i in range(10):
        assert writer.call("update", f'["robot{i} isIn room"]') == ["ok"]
    replies: list[list[object]] = []
    events: list[object] = []
    while len(replies) < finds or len(events) < 10:
        message = watcher.message()
        if message[0] == "event":
            assert message[1] == subscription and len(message) == 3, message
            events.append(json.loads(message[2]))
        else:
            rows = ok_value(message)
            assert isinstance(rows, list)
            replies.append(rows)
    assert sorted(events, key=str) == sorted(([{"o": f"robot{i}"}] for i in range(10)), key=str)
    sizes = [len(rows) for rows in replies]
    assert sizes == sorted(sizes)  # in request order: a later find never sees less
    assert ok_value(watcher.call("version")) == "2.10.1"  # nothing left over
    watcher.close()
    writer.close()


def test_a_subscription_made_twice_on_one_connection_fires_once(raw: RawClient) -> None:
    first = ok_value(raw.call("subscribe", '["?o isIn room"]'))
    assert ok_value(raw.call("subscribe", '["?o isIn room"]')) == first
    raw.send('update\n["alfred isIn room"]\n#end#version\n#end#')
    assert raw.message()[0] == "event"
    assert raw.message() == ["ok"]
    assert ok_value(raw.message()) == "2.10.1"  # no second event in between


@pytest.mark.parametrize(
    ("request_text", "named"),
    [
        ("nosuch\n#end#", "unknown method 'nosuch'"),
        ("find\n#end#", "find(patterns, vars=None, models=None): argument 'patterns' is missing"),
        ("hello\n1\n#end#", "hello() takes 0 arguments, 1 given"),
        ('find\n["?x a b"]\n{"kwargs": {"modles": []}}\n#end#', "has no argument 'modles'"),
        ("update\n[not json]\n#end#", "update(stmts, models=None, lifespan=0): argument line 1"),
        ('update\n["abc"]\n#end#', "cannot parse statement 'abc'"),
        ('update\n"ball isOn table"\n{"kwargs": {"lifespan": -1}}\n#end#', "'lifespan'"),
        ('subscribe\n["ball isOn table"]\n#end#', "have no variable"),
        ('revise\n["a b c"]\n{"models": []}\n#end#', "the policy has no 'method'"),
        ("\x00\x01binary\n#end#", "no method name"),
        ("#end#", "empty request"),
        (b'update\n["caf\xe9 isOn t"]\n#end#', "not UTF-8 text"),
    ],
)
def test_a_bad_request_gets_an_error_naming_it_and_the_connection_goes_on(
    raw: RawClient, request_text: str | bytes, named: str
) -> None:
    raw.send(request_text)
    reply = raw.message()
    assert reply[0] == "error" and reply[1] == "kberror" and len(reply) == 3, reply
    assert named in reply[2]
    assert ok_value(raw.call("version")) == "2.10.1"


def test_a_multibyte_character_split_across_writes_is_read_whole(raw: RawClient) -> None:
    data = 'update\n["caf\u00e9 hasColor \\"cr\u00e8me\\""]\n#end#'.encode()
    cut = data.index("\u00e8".encode()) + 1  # in the middle of the character
    raw.send(data[:cut])
    raw.send(data[cut:])
    assert raw.message() == ["ok"]
    assert ok_value(raw.call("find", '["caf\u00e9 hasColor ?c"]')) == [{"c": "cr\u00e8me"}]


def test_a_terminator_inside_a_value_cannot_break_a_reply(raw: RawClient) -> None:
    # a request cannot hold the terminator, but its JSON may escape it
    assert raw.call("update", '["note says \\"a \\u0023end\\u0023 b\\""]') == ["ok"]
    raw.send('find\n["note says ?t"]\n#end#')
    message = raw.message()
    assert "\\u0023end\\u0023" in message[1]
    assert ok_value(message) == [{"t": "a #end# b"}]


def test_windows_line_ends_and_indentation_are_accepted(raw: RawClient) -> None:
    raw.send('update\r\n  ["ball isOn table"]\r\n#end#\r\n')
    assert raw.message() == ["ok"]


def test_close_sends_no_reply_and_closes_the_connection(raw: RawClient) -> None:
    raw.send("close\n#end#")
    assert raw.at_eof()


def test_the_subscriptions_of_a_closed_connection_go(live: Live) -> None:
    gone = RawClient(live.oro_port)
    ok_value(gone.call("subscribe", '["?o isIn room"]'))
    gone.send("close\n#end#")
    assert gone.at_eof()
    gone.close()
    still = RawClient(live.oro_port)
    ok_value(still.call("subscribe", '["?o isIn kitchen"]'))
    dropped = RawClient(live.oro_port)
    ok_value(dropped.call("subscribe", '["?o isIn garden"]'))
    dropped.close()  # EOF, no close: the same
    watcher = RawClient(live.oro_port)
    assert ok_value(watcher.call("version")) == "2.10.1"  # the server read the EOF before this
    subscriptions = [s.patterns for s in live.kb._bus.subscriptions()]
    assert len(subscriptions) == 1
    still.close()
    watcher.close()


# -- limits -----------------------------------------------------------------------------------


@pytest.fixture
def tight(server_kb: KnowledgeBase) -> Iterator[Live]:
    settings = ServerSettings(
        memory=True,
        oro_max_line_bytes=100,
        oro_max_request_bytes=300,
        oro_partial_request_timeout_s=0.2,
        oro_max_connections=2,
    )
    yield from serve(settings, server_kb)


def test_an_over_long_line_is_discarded_up_to_its_end_and_answered(tight: Live) -> None:
    client = RawClient(tight.oro_port)
    statement = 'ball hasName \\"' + "x" * 150 + '\\"'
    client.send(f'update\n["{statement[:60]}')
    client.send(f'{statement[60:]}"]\n#end#')
    reply = client.message()
    assert reply[:2] == ["error", "kberror"]
    assert "update: request too large: a line over the 100 byte limit" in reply[2]
    assert ok_value(client.call("version")) == "2.10.1"
    client.close()


def test_an_over_large_request_is_discarded_and_answered(tight: Live) -> None:
    client = RawClient(tight.oro_port)
    lines = "\n".join(['"a b c"'] * 60)
    reply = client.call("find", lines)
    assert reply[:2] == ["error", "kberror"]
    assert "request too large: over the 300 byte limit" in reply[2]
    assert ok_value(client.call("version")) == "2.10.1"
    client.close()


def test_a_request_begun_and_not_ended_is_answered_and_dropped(tight: Live) -> None:
    client = RawClient(tight.oro_port)
    client.send('update\n["ball isOn')  # and nothing more
    reply = client.message()
    assert reply[:2] == ["error", "kberror"]
    assert "update: incomplete request: no terminator within 0.2 s" in reply[2]
    other = RawClient(tight.oro_port)  # nobody else waited
    assert ok_value(other.call("version")) == "2.10.1"
    assert ok_value(client.call("exist", '["ball isOn table"]')) is False
    client.close()
    other.close()


def test_a_connection_past_the_limit_is_told_and_closed(tight: Live) -> None:
    held = [RawClient(tight.oro_port) for _ in range(2)]
    for client in held:
        assert ok_value(client.call("version")) == "2.10.1"
    refused = RawClient(tight.oro_port)
    reply = refused.message()
    assert reply[:2] == ["error", "kberror"] and "too many connections" in reply[2]
    assert refused.at_eof()
    for client in held:
        client.close()


def test_a_storm_of_50_clients_connecting_at_once_is_served(live: Live) -> None:
    start = threading.Barrier(50)
    answers: list[object] = []
    failures: list[BaseException] = []

    def one(i: int) -> None:
        try:
            start.wait(READ_TIMEOUT_S)
            client = RawClient(live.oro_port)
            fact = f'["robot{i} isIn room"]'
            client.send(f"update\n{fact}\n#end#exist\n{fact}\n#end#")
            assert client.message() == ["ok"]
            answers.append(ok_value(client.message()))
            client.close()
        except BaseException as error:  # noqa: BLE001 - reported below, with the others
            failures.append(error)

    threads = [threading.Thread(target=one, args=(i,)) for i in range(50)]
    for thread in threads:
        thread.start()
    for thread in threads:
        thread.join(READ_TIMEOUT_S)
    assert failures == []
    assert answers == [True] * 50


@pytest.fixture
def strict(server_kb: KnowledgeBase) -> Iterator[Live]:
    settings = ServerSettings(memory=True, oro_max_pending_requests=1, oro_max_output_bytes=1)
    yield from serve(settings, server_kb)


def test_past_the_pending_limit_requests_wait_and_none_is_lost(strict: Live) -> None:
    client = RawClient(strict.oro_port)
    client.send("".join(f'update\n["robot{i} isIn room"]\n#end#' for i in range(20)))
    assert [client.message() for _ in range(20)] == [["ok"]] * 20
    assert ok_value(client.call("exist", '["robot19 isIn room"]')) is True
    client.close()


def test_a_client_that_leaves_its_events_unread_is_closed_and_others_go_on(strict: Live) -> None:
    slow = socket.socket()
    slow.setsockopt(socket.SOL_SOCKET, socket.SO_RCVBUF, 4096)
    slow.settimeout(READ_TIMEOUT_S)
    slow.connect(("127.0.0.1", strict.oro_port))
    slow.sendall(b'subscribe\n["?o says ?text"]\n#end#')
    assert slow.recv(65536).startswith(b"ok\n")  # and never reads again
    writer = RawClient(strict.oro_port)
    text = "x" * 9_000
    for i in range(2_000):  # 18 MB of events: more than any socket buffer holds
        assert writer.call("update", f'["o{i} says \\"{text}\\""]') == ["ok"]
        if not strict.kb._bus.subscriptions():
            break  # the slow client's connection was closed, its subscription gone
    assert strict.kb._bus.subscriptions() == []
    assert ok_value(writer.call("version")) == "2.10.1"
    writer.close()
    slow.close()
