"""``oro serve``'s ORO socket: its flags, what it refuses, what it prints, and a real
``oro serve`` answering pykb's first call on the port it was given."""

from __future__ import annotations

import os
import queue
import socket
import subprocess
import sys
import threading

import pytest
from fastapi.testclient import TestClient

from api.app import create_app
from api.cli import serve, settings_from, startup_lines
from api.oro_socket.server import refusal
from api.settings import ServerSettings
from oro_server.cli import build_parser
from tests.api.oro_socket.conftest import READ_TIMEOUT_S, RawClient


def test_the_socket_flags_win_over_the_environment(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setenv("ORO_ORO_PORT", "7100")
    assert settings_from(build_parser().parse_args(["serve"])).oro_port == 7100
    args = ["serve", "--oro-port", "7200", "--oro-host", "::1", "--oro-insecure"]
    settings = settings_from(build_parser().parse_args(args))
    assert (settings.oro_port, settings.oro_host, settings.oro_insecure) == (7200, "::1", True)


def test_the_socket_is_on_port_6969_unless_told_otherwise() -> None:
    assert ServerSettings.model_fields["oro_port"].default == 6969
    assert ServerSettings.model_fields["oro_host"].default == "127.0.0.1"


def test_binding_the_socket_beyond_loopback_is_refused_without_the_insecure_flag(
    capsys: pytest.CaptureFixture[str],
) -> None:
    args = ["serve", "--memory", "--oro-port", "7300", "--oro-host", "0.0.0.0"]
    assert serve(build_parser().parse_args(args)) == 2
    err = capsys.readouterr().err
    assert "no authentication" in err and "--oro-insecure" in err
    insecure = ServerSettings(oro_port=7300, oro_host="0.0.0.0", oro_insecure=True)
    assert refusal(insecure) is None


def test_beside_a_token_the_socket_is_off_unless_the_insecure_flag_says_so() -> None:
    assert "cannot check --token" in (refusal(ServerSettings(token="s3cret", oro_port=1)) or "")
    assert refusal(ServerSettings(token="s3cret", oro_port=1, oro_insecure=True)) is None
    with socket.socket() as probe:
        probe.bind(("127.0.0.1", 0))
        port = probe.getsockname()[1]
    app = create_app(ServerSettings(memory=True, token="s3cret", oro_port=port))
    with TestClient(app):
        assert app.state.oro_socket is None


def test_the_start_up_lines_end_with_the_socket_s_address() -> None:
    lines = startup_lines(ServerSettings(memory=True), 6970, ["myself"], oro_port=6969)
    assert lines[-1] == (
        "oro: ORO socket (pykb, KnowledgeCore's protocol): 127.0.0.1:6969, no authentication"
    )


def test_oro_serve_answers_on_the_oro_port_it_was_given() -> None:
    with socket.socket() as probe:
        probe.bind(("127.0.0.1", 0))
        port = probe.getsockname()[1]
    env = {key: value for key, value in os.environ.items() if not key.startswith("ORO_")}
    command = [sys.executable, "-m", "oro_server.cli", "serve", "--memory", "--port", "0"]
    process = subprocess.Popen(
        [*command, "--oro-port", str(port)],
        stdout=subprocess.PIPE,
        stderr=subprocess.STDOUT,
        text=True,
        env=env,
    )
    lines: queue.Queue[str | None] = queue.Queue()

    def read() -> None:
        assert process.stdout is not None
        for line in process.stdout:
            lines.put(line.rstrip("\n"))
        lines.put(None)

    threading.Thread(target=read, daemon=True).start()
    try:
        seen: list[str] = []
        while not (seen and seen[-1].startswith("oro: ORO socket")):
            line = lines.get(timeout=READ_TIMEOUT_S)
            assert line is not None, "oro serve stopped:\n" + "\n".join(seen)
            seen.append(line)
        assert seen[-1].endswith(f"127.0.0.1:{port}, no authentication")
        client = RawClient(port)
        assert client.call("methods")[0] == "ok"
        assert client.call("hello")[0] == "ok"
        client.close()
    finally:
        process.terminate()
        process.wait(timeout=30)
