"""The sync client's keep-alive transport, against a real HTTP/1.1 server on loopback: requests
go over kept connections, a connection the server dropped is not reused, threads each get one,
and failures are httpx's (so the client's own errors)."""

from __future__ import annotations

import json
import threading
from collections.abc import Iterator
from concurrent.futures import ThreadPoolExecutor
from http.server import BaseHTTPRequestHandler, ThreadingHTTPServer

import httpx
import pytest

from clients import KnowledgeClient
from clients._http11 import KeepAliveTransport
from clients.errors import Timeout, TransportError


class _Handler(BaseHTTPRequestHandler):
    protocol_version = "HTTP/1.1"
    server: _Server

    def do_POST(self) -> None:
        body = self.rfile.read(int(self.headers["content-length"]))
        self.server.seen.append((self.path, self.headers.get("x-probe"), body))
        if b"hold" in body:
            self.server.release.wait(10)  # answered once the test lets it (after its timeout)
        answer = json.dumps({"path": self.path, "echo": json.loads(body or b"null")}).encode()
        self.send_response(201 if self.path == "/created" else 200)
        self.send_header("content-type", "application/json")
        self.send_header("content-length", str(len(answer)))
        if self.path == "/close":
            self.send_header("connection", "close")
        self.end_headers()
        self.wfile.write(answer)
        if self.path == "/drop":  # closed after answering, without saying so
            self.close_connection = True

    do_PUT = do_POST

    def log_message(self, format: str, *args: object) -> None:
        pass


class _Server(ThreadingHTTPServer):
    daemon_threads = True

    def __init__(self) -> None:
        super().__init__(("127.0.0.1", 0), _Handler)
        self.seen: list[tuple[str, str | None, bytes]] = []
        self.connections = 0
        #: released once for each connection the server has closed
        self.closed = threading.Semaphore(0)
        self.release = threading.Event()

    def process_request(self, request: object, client_address: object) -> None:
        self.connections += 1
        super().process_request(request, client_address)  # type: ignore[arg-type]

    def shutdown_request(self, request: object) -> None:
        super().shutdown_request(request)  # type: ignore[arg-type]
        self.closed.release()

    def handle_error(self, request: object, client_address: object) -> None:
        pass  # a client that gave up (the timeout's) is gone when its answer is written

    @property
    def url(self) -> str:
        return f"http://127.0.0.1:{self.server_address[1]}"


@pytest.fixture
def server() -> Iterator[_Server]:
    running = _Server()
    thread = threading.Thread(target=running.serve_forever, daemon=True)
    thread.start()
    try:
        yield running
    finally:
        running.release.set()
        running.shutdown()
        running.server_close()


@pytest.fixture
def http(server: _Server) -> Iterator[httpx.Client]:
    with httpx.Client(transport=KeepAliveTransport(), base_url=server.url, timeout=5) as client:
        yield client


def test_requests_go_over_one_kept_connection_as_httpx_built_them(
    server: _Server, http: httpx.Client
) -> None:
    first = http.post("/a?x=1", json={"n": 1}, headers={"x-probe": "p"})
    second = http.put("/created", content=b"")
    assert (first.status_code, first.json()) == (200, {"path": "/a?x=1", "echo": {"n": 1}})
    assert first.headers["content-type"] == "application/json"
    assert second.status_code == 201
    assert second.json() == {"path": "/created", "echo": None}
    assert server.seen == [("/a?x=1", "p", b'{"n":1}'), ("/created", None, b"")]
    assert server.connections == 1


def test_a_connection_the_server_dropped_is_not_reused(server: _Server, http: httpx.Client) -> None:
    assert http.post("/drop", json=1).json()["echo"] == 1
    assert server.closed.acquire(timeout=10)  # dropped now (a bound only against a hang)
    assert http.post("/after", json=2).json()["echo"] == 2  # not a dead connection's error
    assert http.post("/close", json=3).json()["echo"] == 3  # it said so
    assert http.post("/last", json=4).json()["echo"] == 4
    assert server.connections == 3


def test_threads_at_once_each_get_a_connection(server: _Server, http: httpx.Client) -> None:
    def send(i: int) -> object:
        return http.post(f"/t{i}", json=i).json()["echo"]

    with ThreadPoolExecutor(8) as pool:
        assert list(pool.map(send, range(80))) == list(range(80))
    assert len(server.seen) == 80
    assert server.connections <= 8


def test_the_client_speaks_through_it_and_reports_its_failures(server: _Server) -> None:
    with KnowledgeClient(server.url, timeout=0.2) as kb:
        assert isinstance(kb._conn.http._transport, KeepAliveTransport)
        with pytest.raises(Timeout, match=r"no answer .* within 0\.2 s"):
            kb.find("?x hold ?y")  # the server holds its answer past the client's timeout
    server.release.set()
    with KnowledgeClient("http://127.0.0.1:1", timeout=2) as kb, pytest.raises(TransportError):
        kb.models()


def test_a_header_http_cannot_carry_is_the_clients_error_as_over_httpxs_own(
    server: _Server,
) -> None:
    own = httpx.HTTPTransport()
    with (
        KnowledgeClient(server.url, token="a\nb", transport=own) as kb,
        pytest.raises(TransportError, match="header"),
    ):
        kb.models()
    with KnowledgeClient(server.url, token="a\nb") as kb:
        assert isinstance(kb._conn.http._transport, KeepAliveTransport)
        with pytest.raises(TransportError, match="header"):
            kb.models()
    with httpx.Client(transport=KeepAliveTransport(), base_url=server.url) as http:
        with pytest.raises(httpx.LocalProtocolError):
            http.post("/a", json=1, headers={"x-probe": "a\r\nb"})
        assert http.post("/after", json=2).json()["echo"] == 2  # on a fresh connection
    assert [path for path, _, _ in server.seen] == ["/after"]


def test_https_is_left_to_httpx() -> None:
    with KnowledgeClient("https://127.0.0.1:1") as kb:
        assert not isinstance(kb._conn.http._transport, KeepAliveTransport)
    with pytest.raises(httpx.UnsupportedProtocol):
        KeepAliveTransport().handle_request(httpx.Request("GET", "https://127.0.0.1:1/"))


def test_a_closed_transport_keeps_no_connection(server: _Server) -> None:
    transport = KeepAliveTransport()
    with httpx.Client(transport=transport, base_url=server.url) as client:
        client.post("/a", json=1)
    client = httpx.Client(transport=transport, base_url=server.url)
    client.post("/b", json=2)  # still answered, on a new connection, not kept after
    assert server.connections == 2
    assert not any(transport._idle.values())


def test_a_proxy_in_the_environment_is_honoured_through_httpx(
    server: _Server, monkeypatch: pytest.MonkeyPatch
) -> None:
    # the loopback server stands for the proxy: it sees the request with the target's full URL
    monkeypatch.setenv("HTTP_PROXY", server.url)
    monkeypatch.delenv("NO_PROXY", raising=False)
    monkeypatch.delenv("no_proxy", raising=False)
    with KnowledgeClient("http://192.0.2.7:6970", timeout=5) as kb:
        assert not isinstance(kb._conn.http._transport, KeepAliveTransport)
        assert kb._conn.http.post("http://192.0.2.7:6970/probe", json=1).status_code == 200
    assert [path for path, _, _ in server.seen] == ["http://192.0.2.7:6970/probe"]


def test_a_host_no_proxy_names_is_reached_directly(
    server: _Server, monkeypatch: pytest.MonkeyPatch
) -> None:
    monkeypatch.setenv("HTTP_PROXY", "http://192.0.2.7:3128")
    monkeypatch.setenv("NO_PROXY", "127.0.0.1")
    with KnowledgeClient(server.url, timeout=5) as kb:
        assert isinstance(kb._conn.http._transport, KeepAliveTransport)
        assert kb._conn.http.post(f"{server.url}/direct", json=1).status_code == 200
    assert [path for path, _, _ in server.seen] == ["/direct"]
