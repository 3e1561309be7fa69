"""A live server on loopback: REST on a free port and the ORO socket on another, one knowledge
base; and a raw ORO client that reads whole messages."""

from __future__ import annotations

import socket
from collections.abc import Iterator
from dataclasses import dataclass

import pytest

from api.app import create_app
from api.background import BackgroundServer
from api.settings import ServerSettings
from oro_server.kb import KnowledgeBase

#: how long a test waits for one message before it fails, seconds (a bound, not a timing)
READ_TIMEOUT_S = 30.0


@dataclass(frozen=True)
class Live:
    url: str
    oro_port: int
    kb: KnowledgeBase


def serve(settings: ServerSettings, kb: KnowledgeBase) -> Iterator[Live]:
    app = create_app(settings, kb=kb, free_oro_port=True)
    with BackgroundServer(app) as server:
        yield Live(server.url, app.state.oro_socket.port, kb)


@pytest.fixture
def oro_settings() -> ServerSettings:
    return ServerSettings(memory=True)


@pytest.fixture
def live(oro_settings: ServerSettings, server_kb: KnowledgeBase) -> Iterator[Live]:
    yield from serve(oro_settings, server_kb)


class RawClient:
    """The protocol by hand: bytes out, whole messages (up to ``#end#\\n``) in."""

    def __init__(self, port: int) -> None:
        self.sock = socket.create_connection(("127.0.0.1", port), timeout=READ_TIMEOUT_S)
        self.buffer = b""

    def send(self, data: bytes | str) -> None:
        self.sock.sendall(data.encode() if isinstance(data, str) else data)

    def message(self) -> list[str]:
        """The next message, as its lines (the terminator left out)."""
        while b"#end#\n" not in self.buffer:
            chunk = self.sock.recv(65536)
            if not chunk:
                raise EOFError(f"connection closed; unread: {self.buffer!r}")
            self.buffer += chunk
        raw, self.buffer = self.buffer.split(b"#end#\n", 1)
        return raw.decode("utf-8").rstrip("\n").split("\n")

    def call(self, method: str, *lines: str) -> list[str]:
        self.send("\n".join([method, *lines, "#end#"]))
        return self.message()

    def at_eof(self) -> bool:
        """Whether the server closed the connection (after what is buffered)."""
        return self.buffer == b"" and self.sock.recv(1) == b""

    def close(self) -> None:
        self.sock.close()


@pytest.fixture
def raw(live: Live) -> Iterator[RawClient]:
    client = RawClient(live.oro_port)
    yield client
    client.close()
