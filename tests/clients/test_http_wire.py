"""HTTP/1.1 over one socket (``clients._http_wire``) and the client's direct way over it, against
a loopback server that answers scripted bytes and keeps what it was sent."""

from __future__ import annotations

import json
import socket
import threading
from collections.abc import Iterator

import httpx
import pytest

from clients import KnowledgeClient
from clients._http_wire import Wire, header_lines, request_head
from clients.errors import ProtocolError, TransportError


class _Scripted:
    """Accepts connections; to each request (its head and ``Content-Length`` body) it answers
    the next of ``answers`` (raw bytes), and closes after one marked ``None``."""

    def __init__(self, answers: list[bytes | None]) -> None:
        self.listener = socket.create_server(("127.0.0.1", 0))
        self.port = self.listener.getsockname()[1]
        self.answers = list(answers)
        self.requests: list[bytes] = []
        self.connections = 0
        self._thread = threading.Thread(target=self._serve, daemon=True)
        self._thread.start()

    def _serve(self) -> None:
        while self.answers:
            try:
                connection, _ = self.listener.accept()
            except OSError:
                return
            self.connections += 1
            with connection:
                self._answer_all(connection)

    def _answer_all(self, connection: socket.socket) -> None:
        buffer = b""
        while self.answers:
            while b"\r\n\r\n" not in buffer:
                chunk = connection.recv(65536)
                if not chunk:
                    return
                buffer += chunk
            head, _, buffer = buffer.partition(b"\r\n\r\n")
            length = 0
            for line in head.split(b"\r\n")[1:]:
                name, _, value = line.partition(b":")
                if name.lower() == b"content-length":
                    length = int(value)
            while len(buffer) < length:
                buffer += connection.recv(65536)
            self.requests.append(head + b"\r\n\r\n" + buffer[:length])
            buffer = buffer[length:]
            answer = self.answers.pop(0)
            if answer is None:
                return  # closed without an answer
            connection.sendall(answer)
            if b"connection: close" in answer.lower() or answer.startswith(b"HTTP/1.0"):
                return

    def close(self) -> None:
        self.listener.close()


@pytest.fixture
def scripted() -> Iterator[list[_Scripted]]:
    made: list[_Scripted] = []
    yield made
    for server in made:
        server.close()


def _serve(made: list[_Scripted], *answers: bytes | None) -> _Scripted:
    server = _Scripted(list(answers))
    made.append(server)
    return server


def _get(wire: Wire, method: str = "GET", target: str = "/x") -> tuple[int, bytes, bool]:
    head = request_head(method, target, header_lines([("Host", "h")]), None)
    answer = wire.exchange(method, head, None, 5, 5)
    return answer.status, answer.content, answer.will_close


def test_bodies_framed_every_way_http_frames_them(scripted: list[_Scripted]) -> None:
    server = _serve(
        scripted,
        b"HTTP/1.1 200 OK\r\nContent-Length: 5\r\n\r\nhello",
        b"HTTP/1.1 100 Continue\r\n\r\nHTTP/1.1 201 Created\r\nContent-Length: 2\r\n\r\nok",
        b"HTTP/1.1 200 OK\r\nTransfer-Encoding: chunked\r\n\r\n"
        b"3;ext=1\r\nabc\r\n4\r\ndefg\r\n0\r\nTrailer: t\r\n\r\n",
        b"HTTP/1.1 200 OK\r\nContent-Length: 9\r\n\r\n",  # a HEAD's: the length, no body
        b"HTTP/1.1 204 No Content\r\n\r\n",
        b"HTTP/1.0 200 OK\r\n\r\nto the close",
    )
    wire = Wire.open("127.0.0.1", server.port, 5)
    assert _get(wire) == (200, b"hello", False)
    assert _get(wire) == (201, b"ok", False)
    assert _get(wire) == (200, b"abcdefg", False)
    assert _get(wire, "HEAD") == (200, b"", False)
    assert _get(wire) == (204, b"", False)
    assert _get(wire) == (200, b"to the close", True)
    wire.close()
    assert server.connections == 1


def test_header_fields_as_sent_a_folded_line_joined() -> None:
    pair = socket.socketpair()
    pair[1].sendall(
        b"HTTP/1.1 200 OK\r\nX-Long: one\r\n  two\r\nContent-Type:application/json\r\n"
        b"Content-Length: 2\r\n\r\n{}"
    )
    wire = Wire(pair[0])
    head = request_head("GET", "/", b"", None)
    answer = wire.exchange("GET", head, None, 5, 5)
    assert answer.headers == [
        (b"X-Long", b"one two"),
        (b"Content-Type", b"application/json"),
        (b"Content-Length", b"2"),
    ]
    assert answer.reason == "OK"
    pair[0].close()
    pair[1].close()


@pytest.mark.parametrize(
    ("answer", "problem"),
    [
        (None, "closed the connection before its response"),
        (b"SMTP ready\r\n\r\n", "not an HTTP/1.x status line"),
        (b"HTTP/1.1 200 OK\r\nContent-Length: ten\r\n\r\n", "no length"),
        (b"HTTP/1.1 200 OK\r\nno colon here\r\n\r\n", "not a header field"),
        (b"HTTP/1.1 200 OK\r\nContent-Length: 9\r\nConnection: close\r\n\r\nshort", "body"),
        (b"HTTP/1.1 200 OK\r\nTransfer-Encoding: chunked\r\n\r\nzz\r\n", "chunk size"),
        # what Python's int(text, 16) takes, and HTTP's chunk-size (hex digits only) does not
        (
            b"HTTP/1.1 200 OK\r\nTransfer-Encoding: chunked\r\n\r\n0x2\r\nab\r\n0\r\n\r\n",
            "chunk size",
        ),
        (
            b"HTTP/1.1 200 OK\r\nTransfer-Encoding: chunked\r\n\r\n-2\r\nab\r\n0\r\n\r\n",
            "chunk size",
        ),
        (
            b"HTTP/1.1 200 OK\r\nTransfer-Encoding: chunked\r\n\r\n1_0\r\n"
            + b"a" * 16
            + b"\r\n0\r\n\r\n",
            "chunk size",
        ),
    ],
)
def test_a_wrong_or_cut_answer_is_a_remote_protocol_error(
    scripted: list[_Scripted], answer: bytes | None, problem: str
) -> None:
    server = _serve(scripted, answer)
    wire = Wire.open("127.0.0.1", server.port, 5)
    with pytest.raises(httpx.RemoteProtocolError, match=problem):
        _get(wire)
    wire.close()


@pytest.mark.parametrize(
    ("name", "value"),
    [("X-Probe", "a\r\nb"), ("X-Probe", "a\nb"), ("X-Probe", "nul\x00"), ("Bad Name", "v")],
)
def test_a_header_http_cannot_carry_is_refused_before_sending(name: str, value: str) -> None:
    with pytest.raises(httpx.LocalProtocolError, match="header"):
        header_lines([(name, value)])


def test_the_direct_way_sends_what_httpx_would_for_the_server(scripted: list[_Scripted]) -> None:
    ok = b"HTTP/1.1 200 OK\r\nContent-Type: application/json\r\nContent-Length: %d\r\n\r\n"
    found = json.dumps({"results": [{"x": "W_BOX"}]}).encode()
    graph = b"<a> <b> <c> ."
    server = _serve(
        scripted,
        ok % len(found) + found,
        b"HTTP/1.1 200 OK\r\nContent-Type: text/turtle\r\nContent-Length: %d\r\n\r\n" % len(graph)
        + graph,
    )
    with KnowledgeClient(f"http://127.0.0.1:{server.port}/kb/", token="t0k") as kb:
        assert kb._conn.direct is not None
        assert kb.model("my model").find("?x isOn TABLE") == [{"x": "W_BOX"}]
        assert kb.graph(media_type="text/turtle", inferred=True) == graph.decode()
    find, export = (request.split(b"\r\n\r\n", 1) for request in server.requests)
    lines = find[0].split(b"\r\n")
    assert lines[0] == b"POST /kb/models/my%20model/find HTTP/1.1"
    fields = {n.lower(): v for n, _, v in (line.partition(b": ") for line in lines[1:])}
    assert fields[b"host"] == f"127.0.0.1:{server.port}".encode()
    assert fields[b"authorization"] == b"Bearer t0k"
    assert fields[b"content-type"] == b"application/json"
    assert fields[b"accept"] == b"*/*"
    assert b"accept-encoding" not in fields  # answers come uncompressed
    assert find[1] == b'{"patterns":["?x isOn TABLE"]}'
    assert int(fields[b"content-length"]) == len(find[1])
    export_lines = export[0].split(b"\r\n")
    assert export_lines[0] == b"GET /kb/models/myself/graph?inferred=true&tbox=false HTTP/1.1"
    assert b"Accept: text/turtle" in export_lines
    assert sum(line.lower().startswith(b"accept:") for line in export_lines) == 1
    assert server.connections == 1


def test_the_direct_way_reports_what_went_wrong_as_the_client_does(
    scripted: list[_Scripted],
) -> None:
    server = _serve(scripted, b"HTTP/1.1 200 OK\r\nContent-Length: 5\r\n\r\nnope!")
    with (
        KnowledgeClient(f"http://127.0.0.1:{server.port}") as kb,
        pytest.raises(ProtocolError, match=r"unexpected answer \(GET /models\): not JSON"),
    ):
        kb.models()
    server = _serve(scripted, None)
    with (
        KnowledgeClient(f"http://127.0.0.1:{server.port}") as kb,
        pytest.raises(TransportError, match="closed the connection"),
    ):
        kb.models()
