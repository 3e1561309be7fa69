"""A hostile client's corpus against a real ``oro serve`` on loopback: nothing it sends crashes,
corrupts or silences the server.

Every HTTP entry (:mod:`tests.e2e.hostile.http_corpus`) must get a 4xx JSON error
(``{"error", "message", "detail"}``) that names what is wrong and where; the connection must be
answered; afterwards the server must answer ``/health`` with the revision, the models, every
model's facts and the geometry worker's state as they were before the entry. Every websocket
entry (:mod:`tests.e2e.hostile.ws_corpus`) must get an error reply after which the socket still
answers, or a close frame with a code. Every scenario file
(:mod:`tests.e2e.hostile.scenario_corpus`) must make ``oro serve`` and ``oro worker`` exit 2
with a message naming the file and the field.

One server for the module (:mod:`tests.e2e.hostile.server`), in a subprocess: an entry that
kills it fails (with its exit status and the end of its stderr), and the next entry gets a new
server, so that one crash does not hide what the rest of the corpus would find.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
from collections.abc import Iterator
from pathlib import Path
from typing import Any
from urllib.parse import quote

import httpx
import pytest
from websockets.exceptions import ConnectionClosed, InvalidStatus
from websockets.sync.client import ClientConnection, connect

from geometry.scenario.loader import load_scenario
from tests.e2e.hostile.cases import HttpCase, error_problems, refusal_problems
from tests.e2e.hostile.conftest import ScenarioRuns
from tests.e2e.hostile.http_corpus import http_cases
from tests.e2e.hostile.scenario_corpus import BASE, ScenarioCase, scenario_cases
from tests.e2e.hostile.server import AUTH, ROOT, TOKEN, HostileServer
from tests.e2e.hostile.ws_corpus import (
    EVENTS,
    FRAMES,
    PROBES,
    REASONED_CLOSE_CODES,
    WsCase,
    ws_cases,
)

#: how long a websocket may take to answer one message (a reply or a close), seconds
WS_REPLY_TIMEOUT_S = 5.0
WS_OPEN_TIMEOUT_S = 5.0
CHUNK_BYTES = 64 * 1024
CLI_TIMEOUT_S = 30.0

HTTP_CASES = http_cases()
WS_CASES = ws_cases()
SCENARIO_CASES = scenario_cases()


# --- checking that nothing changed ----------------------------------------------------------------


def aftermath(server: HostileServer) -> list[str]:
    """What the last entry did to the server: killed it, hung it, or changed its state (each
    found problem also leaves a usable server and a new baseline for the next entry)."""
    ended = server.ensure_running()
    if ended is not None:
        return [f"the server died: {ended}"]
    before = server.baseline
    try:
        after = server.fingerprint()
    except httpx.HTTPError as error:
        server.restart()
        return [f"the server stopped answering /health and reads: {error!r}"]
    assert before is not None
    changes = after.changes_since(before)
    gained = set(after.models) - set(before.models)
    if gained:  # a model made by a name the server should have refused: gone, for the next
        for model in gained:
            server.client().delete(f"/models/{quote(model, safe='')}")
        after = server.fingerprint()
    server.baseline = after
    return [f"state changed: {change}" for change in changes]


# --- websockets ----------------------------------------------------------------------------------


def open_socket(server: HostileServer, path: str) -> ClientConnection:
    return connect(
        server.ws_url + path,
        additional_headers=AUTH,
        open_timeout=WS_OPEN_TIMEOUT_S,
        close_timeout=WS_OPEN_TIMEOUT_S,
        max_size=None,
    )


def closed_problems(closed: ConnectionClosed) -> list[str]:
    """An acceptable end: a close frame from the server, with a code that says why."""
    if closed.rcvd is None:
        return ["the connection dropped without a close frame"]
    if closed.rcvd.code not in REASONED_CLOSE_CODES:
        return [f"closed with {closed.rcvd.code} ({closed.rcvd.reason!r}): not a reason"]
    return []


def exchange(server: HostileServer, case: WsCase) -> list[str]:
    with open_socket(server, case.path) as socket:
        try:
            if isinstance(case.message, bytes) and case.as_text:
                socket.send(case.message, text=True)
            else:
                socket.send(case.message)
            reply = socket.recv(timeout=WS_REPLY_TIMEOUT_S)
        except TimeoutError:
            return [f"silence: neither a reply nor a close in {WS_REPLY_TIMEOUT_S} s"]
        except ConnectionClosed as closed:
            return closed_problems(closed)
        if not isinstance(reply, str):
            return [f"a binary reply: {reply[:200]!r}"]
        try:
            payload = json.loads(reply)
        except ValueError:
            return [f"a reply that is not JSON: {reply[:200]!r}"]
        problems = error_problems(payload, case.expect)
        if problems:
            problems.append(f"the reply: {reply[:300]!r}")
        probe, key = PROBES[case.path]
        try:
            socket.send(probe)
            answer = json.loads(socket.recv(timeout=WS_REPLY_TIMEOUT_S))
        except TimeoutError:
            problems.append("after the error reply, the socket no longer answers")
        except ConnectionClosed as closed:
            problems.append(f"after the error reply, the socket closed: {closed!r}")
        else:
            if key not in answer:
                problems.append(f"after the error reply, the probe got {answer!r:.200}")
        return problems


@pytest.mark.parametrize("case", [pytest.param(c, id=c.id) for c in WS_CASES])
def test_a_bad_websocket_message_is_answered_and_changes_nothing(
    hostile_server: HostileServer, case: WsCase
) -> None:
    hostile_server.ensure_running()
    try:
        problems = exchange(hostile_server, case)
    except (OSError, InvalidStatus) as error:
        problems = [f"the socket could not be opened: {error!r}"]
    problems += aftermath(hostile_server)
    assert not problems, "\n".join(problems)


@pytest.mark.parametrize("path", [EVENTS, FRAMES])
@pytest.mark.parametrize(
    "authorization", [None, "Bearer not-the-token", TOKEN], ids=["none", "wrong", "no-scheme"]
)
def test_a_websocket_without_the_token_is_refused(
    hostile_server: HostileServer, path: str, authorization: str | None
) -> None:
    hostile_server.ensure_running()
    headers = {} if authorization is None else {"Authorization": authorization}
    with pytest.raises(InvalidStatus) as refused:
        connect(hostile_server.ws_url + path, additional_headers=headers, open_timeout=5).close()
    assert refused.value.response.status_code == 401
    assert not aftermath(hostile_server)


@pytest.mark.parametrize("path", [EVENTS, FRAMES])
def test_a_websocket_takes_the_lower_case_scheme(hostile_server: HostileServer, path: str) -> None:
    hostile_server.ensure_running()
    headers = {"Authorization": f"bearer {TOKEN}"}
    try:
        socket = connect(hostile_server.ws_url + path, additional_headers=headers, open_timeout=5)
    except InvalidStatus as refused:
        pytest.fail(f"'bearer' refused: {refused.response.status_code}")
    with socket as ws:
        probe, key = PROBES[path]
        ws.send(probe)
        assert key in json.loads(ws.recv(timeout=WS_REPLY_TIMEOUT_S))


# --- the token, the other way round: what must work -------------------------------------------


@pytest.mark.parametrize("scheme", ["bearer", "BEARER", "Bearer", "bEaReR"])
def test_the_token_scheme_is_case_insensitive(hostile_server: HostileServer, scheme: str) -> None:
    hostile_server.ensure_running()
    client = hostile_server.client(token=False)
    headers = {"Authorization": f"{scheme} {TOKEN}"}
    assert client.get("/health", headers=headers).status_code == 200
    found = client.post(
        "/models/myself/find", json={"patterns": ["?x isOn TABLE"]}, headers=headers
    )
    assert found.status_code == 200, found.text


@pytest.mark.parametrize("path", ["/health", "/models", "/models/myself/facts", "/geometry/state"])
def test_head_answers_where_get_does(hostile_server: HostileServer, path: str) -> None:
    hostile_server.ensure_running()
    client = hostile_server.client()
    head = client.head(path)
    assert head.status_code == client.get(path).status_code == 200
    assert head.content == b""


# --- HTTP --------------------------------------------------------------------------------------


def _chunks(body: bytes) -> Iterator[bytes]:
    for start in range(0, len(body), CHUNK_BYTES):
        yield body[start : start + CHUNK_BYTES]


def send(server: HostileServer, case: HttpCase) -> httpx.Response:
    headers: dict[bytes, bytes] = {
        name.encode(): value if isinstance(value, bytes) else value.encode()
        for name, value in case.headers.items()
    }
    if case.content_type is not None and case.body is not None:
        headers[b"Content-Type"] = case.content_type.encode()
    content: bytes | Iterator[bytes] | None = case.body
    if case.chunked and case.body is not None:
        content = _chunks(case.body)
    client = server.client(token=case.token)
    request = client.build_request(case.method, case.path, content=content, headers=headers)
    return client.send(request)


@pytest.mark.parametrize("case", [pytest.param(c, id=c.id) for c in HTTP_CASES])
def test_a_bad_request_is_refused_clearly_and_changes_nothing(
    hostile_server: HostileServer, case: HttpCase
) -> None:
    hostile_server.ensure_running()
    problems: list[str] = []
    try:
        response = send(hostile_server, case)
    except httpx.TransportError as error:
        hostile_server.reset_client()
        problems.append(f"no answer: {error!r}")
    else:
        if response.status_code >= 500 or response.headers.get("connection") == "close":
            hostile_server.reset_client()
        if case.method == "HEAD":  # no body to a HEAD
            if response.status_code not in case.expect.statuses:
                problems.append(f"status {response.status_code}, expected {case.expect.statuses}")
        else:
            problems += refusal_problems(
                response.status_code,
                response.headers.get("content-type", ""),
                response.content,
                case.expect,
            )
        if problems:
            problems.append(f"the answer: {response.status_code} {response.content[:300]!r}")
    problems += aftermath(hostile_server)
    assert not problems, "\n".join(problems)


def test_the_server_lived_through_the_whole_corpus(hostile_server: HostileServer) -> None:
    """One process from the first entry to the last: no entry killed it."""
    assert hostile_server.starts == 1, f"the server was started {hostile_server.starts} times"
    assert hostile_server.exit_code() is None


# --- scenario files ------------------------------------------------------------------------------


def test_the_corpus_base_scenario_is_valid(tmp_path: Path) -> None:
    """Each scenario entry is this file with one thing made wrong, so this one must load."""
    path = tmp_path / "base.yaml"
    path.write_text(BASE)
    scenario = load_scenario(path)
    assert [step.name for step in scenario.steps] == ["start", "away"]


def scenario_problems(record: dict[str, Any] | None, case: ScenarioCase, file: Path) -> list[str]:
    if record is None:
        return ["no run recorded (the driver died before it)"]
    if "crash" in record:
        return [f"the command crashed:\n{record['crash']}"]
    code, stderr = record["code"], str(record["stderr"])
    problems: list[str] = []
    if code != 2:
        problems.append(f"exit code {code}, expected 2 (bad input)")
    if "Traceback" in stderr:
        problems.append("a traceback on stderr")
    text = stderr.lower()
    if file.name.lower() not in text:
        problems.append(f"stderr does not name the file {file.name}")
    if not any(w.lower() in text for w in case.where):
        problems.append(f"stderr names none of {case.where!r}")
    if case.what and not any(w.lower() in text for w in case.what):
        problems.append(f"stderr names none of {case.what!r} (what is wrong)")
    if problems:
        problems.append(f"stderr: {stderr[-1_500:]}")
    return problems


@pytest.mark.parametrize("command", ["serve", "worker", "worker-live"])
@pytest.mark.parametrize("case", [pytest.param(c, id=c.id) for c in SCENARIO_CASES])
def test_a_bad_scenario_file_is_refused_by_the_cli(
    scenario_runs: ScenarioRuns,
    scenario_files: dict[str, Path],
    case: ScenarioCase,
    command: str,
) -> None:
    problems = scenario_problems(
        scenario_runs.get((case.id, command)), case, scenario_files[case.id]
    )
    driver = scenario_runs.get(("", "driver"))
    if driver is not None and problems:
        problems.append(f"the driver ended with {driver['code']}: {driver['stderr']}")
    assert not problems, "\n".join(problems)


@pytest.mark.parametrize(
    ("command", "case_id"),
    [("serve", "numbers/position-nan"), ("worker", "yaml/unclosed-bracket")],
)
def test_the_oro_command_exits_2_on_a_bad_scenario(
    scenario_files: dict[str, Path], command: str, case_id: str
) -> None:
    """The real command line, in a process of its own, end to end (the driver above runs the
    same entry point many times in one process)."""
    path = str(scenario_files[case_id])
    argv = {
        "serve": [
            "serve",
            "--memory",
            "--host",
            "127.0.0.1",
            "--port",
            "0",
            "--oro-port",
            "0",
            "--scenario",
            path,
        ],
        "worker": ["worker", "--scenario", path, "--kb", "http://127.0.0.1:1"],
    }[command]
    env = {key: value for key, value in os.environ.items() if not key.startswith("ORO_")}
    try:
        done = subprocess.run(
            [sys.executable, "-m", "oro_server.cli", *argv],
            cwd=ROOT,
            env=env,
            capture_output=True,
            timeout=CLI_TIMEOUT_S,
            check=False,
        )
    except subprocess.TimeoutExpired:
        pytest.fail(f"oro {command} took the bad scenario and kept running")
    stderr = done.stderr.decode(errors="replace")
    assert done.returncode == 2, stderr
    assert Path(path).name in stderr
    assert "Traceback" not in stderr
