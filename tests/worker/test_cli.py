"""``oro worker``, run in-process: a scenario replayed into a real server on a loopback socket,
and the bad inputs (a broken scenario, an unreachable server, a refused token)."""

from __future__ import annotations

import os
import socket
import subprocess
import sys
import types
from collections.abc import Iterator
from pathlib import Path

import pytest

from api.settings import ServerSettings
from clients import KnowledgeClient
from contracts.facts import GEOMETRY_PREDICATES, fact_text, is_fact, parse_fact
from geometry.beliefs import Algorithm
from geometry.replay import replay
from geometry.scenario.loader import SCENARIOS_DIR, load_scenario
from geometry.sinks import MemorySink
from geometry.worker import Worker
from oro_server.cli import main
from tests.geometry.conftest import LiveServer
from worker.cli import find_serve_live
from worker.http_sink import ClientSink

FIG1 = str(SCENARIOS_DIR / "paper-fig1.yaml")
FIG2 = str(SCENARIOS_DIR / "paper-fig2.yaml")


@pytest.fixture(autouse=True)
def no_oro_environment(monkeypatch: pytest.MonkeyPatch) -> None:
    """The worker reads ORO_* variables: none from the caller's environment leaks in."""
    for key in list(os.environ):
        if key.startswith("ORO_"):
            monkeypatch.delenv(key)


def step_block(out: str, step: str) -> str:
    """The lines printed for one step (up to the next step's header)."""
    start = out.index(f"] {step}")
    end = out.find("\n[", start)
    return out[start:] if end < 0 else out[start:end]


def free_port() -> int:
    with socket.socket(socket.AF_INET, socket.SOCK_STREAM) as sock:
        sock.bind(("127.0.0.1", 0))
        port: int = sock.getsockname()[1]
        return port


def test_worker_replays_a_scenario_into_the_server_and_prints_each_step(
    live_server: LiveServer, capsys: pytest.CaptureFixture[str]
) -> None:
    assert main(["worker", "--scenario", FIG1, "--kb", live_server.url]) == 0

    out = capsys.readouterr().out
    assert out.startswith("oro worker: paper-fig1: 4 steps")
    for index, step in enumerate(
        ["a_all_present", "b_patrick_away", "c_patrick_back", "d_patrick_looks_behind_grey_box"],
        start=1,
    ):
        assert f"[{index}/4] {step}" in out
    back = step_block(out, "c_patrick_back")
    robot, patrick = back.split("myself", 1)[1].split("PATRICK", 1)
    assert "W_BOX  isOn TABLE; isNextTo PINK_TRASHBIN" in robot
    assert "W_BOX  isOn TABLE; isNextTo GREY_BOX" in patrick  # his false belief
    assert "BOB      same as myself" in back
    assert "(away" in step_block(out, "b_patrick_away")
    assert "isLookedAtBy PATRICK" in step_block(out, "d_patrick_looks_behind_grey_box")
    assert out.rstrip().endswith("done (7 revisions sent)")

    # the server has it
    with KnowledgeClient(live_server.url) as kb:
        assert kb.model("PATRICK").check(["W_BOX isNextTo GREY_BOX"])
        assert kb.check(["W_BOX isNextTo PINK_TRASHBIN"])


def test_worker_without_beliefs_gives_patrick_the_robots_model(
    live_server: LiveServer, capsys: pytest.CaptureFixture[str]
) -> None:
    assert main(["worker", "--scenario", FIG2, "--kb", live_server.url, "--no-beliefs"]) == 0

    out = capsys.readouterr().out
    assert "Algorithm 1" in out.splitlines()[0]
    assert "PATRICK  same as myself" in step_block(out, "c_patrick_back")
    with KnowledgeClient(live_server.url) as kb:
        assert not kb.model("PATRICK").check(["B_BOX hasKnownLocation false"])


def test_a_broken_scenario_exits_2_naming_the_file_and_line(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    text = Path(FIG1).read_text(encoding="utf-8")
    broken = text.replace("event: PATRICK looks at [-0.4, 0.26, 0.81]", "event: PATRICK flies")
    assert broken != text
    line = next(i for i, row in enumerate(broken.splitlines(), 1) if "PATRICK flies" in row)
    path = tmp_path / "broken.yaml"
    path.write_text(broken, encoding="utf-8")

    # no server is needed to find out: nothing is sent
    assert main(["worker", "--scenario", str(path), "--kb", "http://127.0.0.1:1"]) == 2

    captured = capsys.readouterr()
    assert f"{path}:{line}: steps[3].event: unknown verb 'flies'" in captured.err
    assert "Traceback" not in captured.err
    assert captured.out == ""


@pytest.mark.parametrize(
    ("text", "where"),
    [
        ("steps: [\n", ":2: not valid YAML"),
        ("entities: []\nagents: []\nsteps: []\n", ":2: agents: expected exactly one Robot"),
    ],
)
def test_malformed_yaml_exits_2_with_the_line(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], text: str, where: str
) -> None:
    path = tmp_path / "bad.yaml"
    path.write_text(text, encoding="utf-8")
    assert main(["worker", "--scenario", str(path)]) == 2
    err = capsys.readouterr().err
    assert f"{path}{where}" in err
    assert "Traceback" not in err


HOSTILE_FILES = {
    "not-utf8": (b"description: A t\xffble\n", ":1: not UTF-8 text"),
    "nested": (b"description: " + b"[" * 2_000 + b"]" * 2_000 + b"\n", "nested too deep"),
    "huge-int": (b"time_step: 1" + b"0" * 400 + b"\n", ":1: time_step: not a finite number"),
    "surrogate": (b'name: "x\\ud800"\n', ":1: name: the text 'x\\ud800' holds a lone surrogate"),
}


@pytest.mark.parametrize("live", [False, True], ids=["replay", "live"])
@pytest.mark.parametrize("name", sorted(HOSTILE_FILES))
def test_a_hostile_scenario_file_exits_2_without_a_traceback(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], name: str, live: bool
) -> None:
    content, where = HOSTILE_FILES[name]
    path = tmp_path / f"{name}.yaml"
    story = Path(FIG1).read_bytes().splitlines(keepends=True)
    path.write_bytes(content + b"".join(row for row in story if not row.startswith(b"time_step:")))
    mode = ["--listen", "127.0.0.1:1", "--scene"] if live else ["--scenario"]
    assert main(["worker", *mode, str(path), "--kb", "http://127.0.0.1:1"]) == 2
    err = capsys.readouterr().err
    assert f"oro worker: {path}" in err
    assert where in err
    assert "Traceback" not in err


def test_a_missing_scenario_file_exits_2(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    missing = tmp_path / "nowhere.yaml"
    assert main(["worker", "--scenario", str(missing)]) == 2
    assert f"{missing}: cannot read the file" in capsys.readouterr().err


def test_an_unreachable_server_is_reported_clearly(capsys: pytest.CaptureFixture[str]) -> None:
    url = f"http://127.0.0.1:{free_port()}"
    assert main(["worker", "--scenario", FIG1, "--kb", url]) == 1
    captured = capsys.readouterr()
    assert f"cannot reach the knowledge server at {url}" in captured.err
    assert "is `oro serve` running there?" in captured.err
    assert "Traceback" not in captured.err


@pytest.mark.parametrize("server_settings", [ServerSettings(memory=True, token="s3cret")])
def test_a_server_with_a_token_needs_it(
    live_server: LiveServer, capsys: pytest.CaptureFixture[str]
) -> None:
    assert main(["worker", "--scenario", FIG1, "--kb", live_server.url]) == 1
    assert "--token" in capsys.readouterr().err
    assert main(["worker", "--scenario", FIG1, "--kb", live_server.url, "--token", "s3cret"]) == 0


LIVE = find_serve_live() is not None


@pytest.mark.parametrize(
    ("argv", "message"),
    [
        (
            ["--kb", "127.0.0.1:6970", "--scenario", FIG1],
            "--kb or ORO_KB: expected http://HOST:PORT",
        ),
        ([], "give --scenario FILE" if LIVE else "--scenario FILE is required: live mode"),
        (["--listen", "6999"], "--listen needs --scene FILE" if LIVE else "needs worker.live"),
        (
            ["--listen", "x:y", "--scene", FIG1],
            "--listen or ORO_LISTEN: expected" if LIVE else "worker.live",
        ),
        (["--scenario", FIG1, "--scene", FIG1], "--scene is for live mode"),
    ],
)
def test_bad_arguments_exit_2(
    argv: list[str], message: str, capsys: pytest.CaptureFixture[str]
) -> None:
    assert main(["worker", *argv]) == 2
    assert message in capsys.readouterr().err


def test_live_mode_hands_a_worker_on_the_scene_to_serve_live(
    live_server: LiveServer, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    calls: list[tuple[Worker, str, int]] = []
    fake = types.ModuleType("worker.live")
    fake.serve_live = lambda worker, host, port, *, token: calls.append((worker, host, port))  # type: ignore[attr-defined]
    monkeypatch.setitem(sys.modules, "worker.live", fake)

    argv = ["worker", "--kb", live_server.url, "--scene", FIG2, "--listen", "0.0.0.0:7123"]
    assert main([*argv, "--no-beliefs"]) == 0

    [(worker, host, port)] = calls
    assert (host, port) == ("0.0.0.0", 7123)
    assert set(worker.scene.entities) >= {"W_BOX", "B_BOX", "GREY_BOX", "PINK_TRASHBIN"}
    assert worker.algorithm is Algorithm.SIMPLE
    assert isinstance(worker.sink, ClientSink)
    assert "live frames on 0.0.0.0:7123" in capsys.readouterr().out


def _geometric_facts(kb: KnowledgeClient, model: str, subjects: set[str]) -> set[str]:
    """The model's asserted statements the worker computes (its predicates, the scene's
    things)."""
    return {
        text
        for text in kb.model(model).facts(inferred=False)
        if (fact := parse_fact(text)) is not None and fact[0] in subjects
    }


def test_a_second_replay_leaves_the_models_as_a_first_would(
    live_server: LiveServer, capsys: pytest.CaptureFixture[str]
) -> None:
    """Replaying Fig. 2 after Fig. 1 into the same server: what Fig. 1 left and Fig. 2 does
    not give (W_BOX next to the trashbin, Patrick's false belief) is gone."""
    assert main(["worker", "--scenario", FIG1, "--kb", live_server.url]) == 0
    assert main(["worker", "--scenario", FIG2, "--kb", live_server.url]) == 0
    capsys.readouterr()
    fresh = MemorySink()
    scenario = load_scenario(FIG2)
    replay(scenario, fresh)
    subjects = set(scenario.scene.entities) | set(scenario.scene.agents)
    with KnowledgeClient(live_server.url) as kb:
        for model in fresh.models:
            expected = {
                fact_text(fact)
                for fact in fresh.models[model]
                if is_fact(fact) and fact[1] in GEOMETRY_PREDICATES
            }
            assert _geometric_facts(kb, model, subjects) == expected, model


# -- the ORO_* environment ------------------------------------------------------------------


def test_every_flag_reads_its_oro_variable(
    live_server: LiveServer, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    monkeypatch.setenv("ORO_KB", live_server.url)
    monkeypatch.setenv("ORO_SCENARIO", "paper-fig2")  # a shipped scenario's name
    monkeypatch.setenv("ORO_GEOMETRY_BELIEFS", "false")
    assert main(["worker"]) == 0
    out = capsys.readouterr().out
    assert out.startswith("oro worker: paper-fig2: ")
    assert f"into {live_server.url} (Algorithm 1" in out.splitlines()[0]
    assert "PATRICK  same as myself" in step_block(out, "c_patrick_back")
    with KnowledgeClient(live_server.url) as kb:
        assert "PATRICK" in kb.models()  # the replay went to ORO_KB
        assert not kb.model("PATRICK").check(["B_BOX hasKnownLocation false"])


@pytest.mark.parametrize("server_settings", [ServerSettings(memory=True, token="s3cret")])
def test_the_token_comes_from_oro_token(
    live_server: LiveServer, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    monkeypatch.setenv("ORO_TOKEN", "wrong")
    assert main(["worker", "--scenario", FIG1, "--kb", live_server.url]) == 1
    assert "refused the request" in capsys.readouterr().err
    monkeypatch.setenv("ORO_TOKEN", "s3cret")
    assert main(["worker", "--scenario", FIG1, "--kb", live_server.url]) == 0


def test_a_flag_wins_over_its_variable(
    live_server: LiveServer, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    monkeypatch.setenv("ORO_KB", f"http://127.0.0.1:{free_port()}")
    monkeypatch.setenv("ORO_GEOMETRY_BELIEFS", "false")
    monkeypatch.setenv("ORO_SCENARIO", FIG2)
    assert main(["worker", "--scenario", FIG1, "--kb", live_server.url]) == 0
    first = capsys.readouterr().out.splitlines()[0]
    assert first.startswith("oro worker: paper-fig1: ")
    assert "Algorithm 1" in first  # not given as a flag: the variable holds


@pytest.mark.parametrize(
    ("name", "value", "message"),
    [
        ("ORO_GEOMETRY_BELIEFS", "maybe", "--no-beliefs or ORO_GEOMETRY_BELIEFS: "),
        (
            "ORO_KB",
            "127.0.0.1:6970",
            "--kb or ORO_KB: expected http://HOST:PORT, got '127.0.0.1:6970'",
        ),
        ("ORO_LISTEN", "x:y", "--listen or ORO_LISTEN: expected" if LIVE else "worker.live"),
    ],
)
def test_a_bad_variable_exits_2_naming_it(
    name: str,
    value: str,
    message: str,
    monkeypatch: pytest.MonkeyPatch,
    capsys: pytest.CaptureFixture[str],
) -> None:
    monkeypatch.setenv(name, value)
    if name == "ORO_LISTEN":
        monkeypatch.setenv("ORO_SCENE", FIG1)
    assert main(["worker"]) == 2
    err = capsys.readouterr().err
    assert message in err
    assert "Traceback" not in err


@pytest.fixture
def fake_serve_live(monkeypatch: pytest.MonkeyPatch) -> Iterator[list[tuple[str, int, str | None]]]:
    """``worker.live`` replaced by a module whose ``serve_live`` records its calls."""
    calls: list[tuple[str, int, str | None]] = []

    def serve_live(worker: Worker, host: str, port: int, *, token: str | None) -> None:
        calls.append((host, port, token))

    fake = types.ModuleType("worker.live")
    fake.serve_live = serve_live  # type: ignore[attr-defined]
    monkeypatch.setitem(sys.modules, "worker.live", fake)
    yield calls


@pytest.mark.parametrize("server_settings", [ServerSettings(memory=True, token="s3cret")])
def test_live_mode_from_the_environment_guards_its_endpoints_with_the_token(
    live_server: LiveServer,
    monkeypatch: pytest.MonkeyPatch,
    fake_serve_live: list[tuple[str, int, str | None]],
) -> None:
    monkeypatch.setenv("ORO_KB", live_server.url)
    monkeypatch.setenv("ORO_TOKEN", "s3cret")
    monkeypatch.setenv("ORO_SCENE", "paper-fig1")
    monkeypatch.setenv("ORO_LISTEN", "0.0.0.0:7124")
    assert main(["worker"]) == 0
    assert fake_serve_live == [("0.0.0.0", 7124, "s3cret")]


@pytest.mark.parametrize("server_settings", [ServerSettings(memory=True, token="s3cret")])
def test_live_mode_passes_a_token_flag_to_its_endpoints(
    live_server: LiveServer, fake_serve_live: list[tuple[str, int, str | None]]
) -> None:
    argv = ["--kb", live_server.url, "--token", "s3cret", "--scene", FIG1, "--listen", "7125"]
    assert main(["worker", *argv]) == 0
    assert fake_serve_live == [("127.0.0.1", 7125, "s3cret")]


def test_the_worker_s_command_imports_no_server() -> None:
    """``oro worker`` runs beside a server, not in one: importing it loads nothing of ``api``."""
    code = (
        "import sys, worker.cli; print(sorted(m for m in sys.modules if m.split('.')[0] == 'api'))"
    )
    found = subprocess.run(
        [sys.executable, "-c", code], capture_output=True, text=True, check=True, timeout=120
    )
    assert found.stdout.strip() == "[]"
