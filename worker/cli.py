"""``oro worker``: the geometry worker, feeding a knowledge server.

Replay mode (what this module does today)::

    oro worker --scenario geometry/scenario/shipped/paper-fig1.yaml --kb http://127.0.0.1:6970

replays the scenario's story frame by frame through a :class:`~geometry.worker.Worker` into
the server (:class:`~worker.http_sink.ClientSink`: one atomic revision per frame that changed
something, acknowledged before the next frame), prints after each step the key facts of each
agent's model (:func:`geometry.replay.summary`), and exits at the story's end. ``--no-beliefs``
runs the paper's Algorithm 1 instead of Algorithm 2 (every present agent is assumed to share the
robot's beliefs: the old behaviour, to compare). The worker only retracts what it pushed
itself: replay into models that do not hold the scenario's facts yet (a fresh
``oro serve --memory``).

Live mode (the hook)::

    oro worker --kb URL --scene FILE --listen [HOST:]PORT

takes perception frames over HTTP / websocket instead of a story. It is served by
``worker.live.serve_live(worker, host, port)`` (another module, :mod:`worker.live`): when
that module is installed, ``--listen`` builds the worker on ``--scene``'s scene (a scenario
file, whose steps are ignored) and hands it over; until then ``--scenario`` is required and
``--listen`` says live mode is not available. :func:`find_serve_live` is the one place that looks
the module up.

Every flag also reads an ``ORO_*`` environment variable (:class:`WorkerSettings`): ``ORO_KB``,
``ORO_TOKEN``, ``ORO_SCENARIO``, ``ORO_SCENE``, ``ORO_LISTEN``, ``ORO_BELIEF_DEPTH`` (the chains
of beliefs' depth, ``--belief-depth``, default 2: at most the server's), and
``ORO_GEOMETRY_BELIEFS=false`` for ``--no-beliefs`` (the names ``oro serve`` gives the same
settings). A flag given on the command line wins over its variable. The token is for the
server and, in live mode, for the worker's own endpoints; from the environment it never shows
on a command line (``ps``).

Exit codes: 0 at the story's end; 2 for bad input (a malformed scenario: the message names the
file, the line and the field; a bad ``--kb`` or ``--listen``, or a bad ``ORO_*`` value: the
message names the variable; live mode not available); 1 when the knowledge server cannot be
reached, refuses the token, or fails.
"""

from __future__ import annotations

import argparse
import importlib
import sys
import textwrap
from collections.abc import Collection, Mapping
from pathlib import Path
from typing import Any, Protocol, cast
from urllib.parse import urlsplit

from pydantic import Field, ValidationError
from pydantic_settings import BaseSettings, SettingsConfigDict

from clients import DEFAULT_URL, KnowledgeClient, OroClientError, TransportError, Unauthorized
from contracts.chains import DEFAULT_DEPTH
from contracts.facts import Fact
from geometry.beliefs import Algorithm
from geometry.replay import replay, summary
from geometry.scenario.loader import Scenario, Step, load_scenario, shipped_scenario
from geometry.settings import GeometrySettings
from geometry.sight.kernels import KERNELS
from geometry.sinks import FactSink
from geometry.types import FactChanges
from geometry.worker import Worker
from worker.http_sink import ClientSink

__all__ = [
    "ServeLive",
    "WorkerSettings",
    "find_serve_live",
    "register_worker",
    "run_worker",
    "settings_from",
]


class ServeLive(Protocol):
    """``serve_live(worker, host, port, token=...)``: serves live frames into ``worker`` until
    stopped, requiring ``token`` (a bearer token) on every endpoint when it is not ``None``."""

    def __call__(self, worker: Worker, host: str, port: int, *, token: str | None) -> None: ...


class WorkerSettings(BaseSettings):
    """``oro worker``'s settings: flags given on the command line, over ``ORO_*`` environment
    variables (the field's name, upper case: ``ORO_KB``), over these defaults."""

    model_config = SettingsConfigDict(env_prefix="ORO_", frozen=True, extra="forbid")

    #: the knowledge server's URL
    kb: str = DEFAULT_URL
    #: the server's bearer token; in live mode the worker's own endpoints require it too
    token: str | None = None
    #: replay mode: the scenario whose story is replayed (a file, or a shipped one's name:
    #: ``paper-fig1``)
    scenario: Path | None = None
    #: live mode: the scene the frames are about (a scenario file, or a shipped one's name)
    scene: Path | None = None
    #: live mode: ``[HOST:]PORT`` to take frames on
    listen: str | None = None
    #: Algorithm 2 (each human's own beliefs) when true, Algorithm 1 (``--no-beliefs``) when
    #: false: ``ORO_GEOMETRY_BELIEFS``, as for the worker embedded in ``oro serve``
    geometry_beliefs: bool = True
    #: how many agents deep the chains of beliefs go (``PATRICK~BOB``: 2), at most the
    #: server's ``--belief-depth``: ``ORO_BELIEF_DEPTH``
    belief_depth: int = Field(default=DEFAULT_DEPTH, ge=1)

    @property
    def geometry(self) -> GeometrySettings:
        """The worker's settings: the defaults, with this depth."""
        return GeometrySettings(belief_depth=self.belief_depth)

    @property
    def algorithm(self) -> Algorithm:
        return Algorithm.DISTINCT_BELIEFS if self.geometry_beliefs else Algorithm.SIMPLE


#: each setting's flag, for messages
_FLAGS = {
    "kb": "--kb",
    "token": "--token",
    "scenario": "--scenario",
    "scene": "--scene",
    "listen": "--listen",
    "geometry_beliefs": "--no-beliefs",
    "belief_depth": "--belief-depth",
}


class _CountingSink:
    """A sink that counts the revisions it passes on."""

    def __init__(self, inner: FactSink) -> None:
        self.inner = inner
        self.revisions = 0

    def push(self, changes: Mapping[str, FactChanges]) -> None:
        self.inner.push(changes)
        if any(changes.values()):
            self.revisions += 1

    def held(self, models: Collection[str]) -> dict[str, frozenset[Fact]]:
        return self.inner.held(models)


def find_serve_live() -> ServeLive | None:
    """``worker.live.serve_live`` if that module is installed, else ``None`` (the live-mode
    hook: nothing else in this module knows where live frames come from)."""
    try:
        module = importlib.import_module("worker.live")
    except ModuleNotFoundError as error:
        if error.name == "worker.live":
            return None
        raise
    serve = getattr(module, "serve_live", None)
    return cast(ServeLive, serve) if callable(serve) else None


def register_worker(sub: argparse._SubParsersAction[argparse.ArgumentParser]) -> None:
    parser = sub.add_parser(
        "worker",
        help="run the geometry worker: replay a scenario's story into a knowledge server",
        description=(
            "Replay a scenario (the paper's figures are in geometry/scenario/shipped/) frame by "
            "frame into a knowledge server, printing each agent's model after each step."
        ),
    )
    parser.add_argument(
        "--scenario", type=Path, metavar="FILE", help="the scenario to replay (YAML)"
    )
    parser.add_argument(
        "--kb",
        metavar="URL",
        help=f"the knowledge server (default {DEFAULT_URL}; ORO_KB)",
    )
    parser.add_argument(
        "--token",
        help="the server's bearer token, if it requires one (better: ORO_TOKEN, which no"
        " process listing shows); in live mode the worker's endpoints require it too",
    )
    parser.add_argument(
        "--no-beliefs",
        dest="geometry_beliefs",
        action="store_false",
        default=None,
        help="Algorithm 1: every present agent shares the robot's beliefs (no false beliefs;"
        " ORO_GEOMETRY_BELIEFS=false)",
    )
    parser.add_argument(
        "--belief-depth",
        type=int,
        metavar="N",
        help="how many agents deep the chains of beliefs go (default 2: PATRICK~BOB; at most"
        " the server's; ORO_BELIEF_DEPTH)",
    )
    live = parser.add_argument_group(
        "live mode", "frames over HTTP / websocket instead of a story (needs worker.live)"
    )
    live.add_argument(
        "--listen", metavar="[HOST:]PORT", help="serve live frames (default host 127.0.0.1)"
    )
    live.add_argument(
        "--scene", type=Path, metavar="FILE", help="live mode: the scene (a scenario file)"
    )
    parser.set_defaults(handler=run_worker)


class _Usage(Exception):
    """Bad command-line input: exit 2."""


def settings_from(args: argparse.Namespace) -> WorkerSettings:
    """Flags given on the command line, over the environment, over the defaults; a bad value
    (``ORO_GEOMETRY_BELIEFS=maybe``) is a :class:`_Usage` naming the flag and the variable."""
    given: dict[str, Any] = {
        name: getattr(args, name) for name in _FLAGS if getattr(args, name, None) is not None
    }
    try:
        return WorkerSettings(**given)
    except ValidationError as error:
        problems = []
        for problem in error.errors():
            name = str(problem["loc"][0]) if problem["loc"] else ""
            where = f"{_FLAGS.get(name, name)} or ORO_{name.upper()}"
            problems.append(f"{where}: {problem['msg']} (got {problem['input']!r})")
        raise _Usage("; ".join(problems)) from None


def run_worker(args: argparse.Namespace) -> int:
    try:
        settings = settings_from(args)
        url = _server_url(settings.kb)
        if settings.scene is not None and settings.listen is None:
            raise _Usage("--scene is for live mode (--listen); a story's scene is its own")
        if settings.listen is not None or settings.scenario is None:
            return _live(settings, url)
        return _replay(settings, url)
    except _Usage as error:
        print(f"oro worker: {error}", file=sys.stderr)
        return 2


def _server_url(text: str) -> str:
    parts = urlsplit(text)
    if parts.scheme not in ("http", "https") or not parts.netloc:
        raise _Usage(f"--kb or ORO_KB: expected http://HOST:PORT, got {text!r}")
    return text.rstrip("/")


def _scenario_file(value: Path) -> Path:
    """The scenario file ``value`` names: a path, or a shipped scenario's name."""
    shipped = shipped_scenario(str(value))
    return shipped if shipped is not None and not value.exists() else value


def _connect(url: str, token: str | None) -> KnowledgeClient:
    """A client, after one request that proves the server answers and takes the token."""
    client = KnowledgeClient(url, token=token)
    try:
        client.models()
    except BaseException:
        client.close()
        raise
    return client


def _server_failure(url: str, error: OroClientError) -> int:
    if isinstance(error, Unauthorized):
        hint = "give its token: ORO_TOKEN or --token" if error.status == 401 else ""
        print(
            f"oro worker: the knowledge server at {url} refused the request: {error.message}"
            + (f" ({hint})" if hint else ""),
            file=sys.stderr,
        )
    elif isinstance(error, TransportError):
        reason = str(error.__cause__ or error.message)
        print(
            f"oro worker: cannot reach the knowledge server at {url} ({reason}): is `oro serve` "
            "running there?",
            file=sys.stderr,
        )
    else:
        print(f"oro worker: the knowledge server at {url} failed: {error.message}", file=sys.stderr)
    return 1


def _replay(settings: WorkerSettings, url: str) -> int:
    assert settings.scenario is not None
    # InvalidScenario: `oro` prints it, exit 2
    scenario = load_scenario(_scenario_file(settings.scenario))
    algorithm = settings.algorithm
    try:
        client = _connect(url, settings.token or None)
    except OroClientError as error:
        return _server_failure(url, error)
    frames = sum(len(step.frames) for step in scenario.steps)
    mode = (
        "Algorithm 1, every present agent shares the robot's beliefs"
        if algorithm is Algorithm.SIMPLE
        else "Algorithm 2, distinct beliefs"
    )
    print(
        f"oro worker: {scenario.name}: {len(scenario.steps)} steps, {frames} frames, "
        f"into {url} ({mode}; sight kernels: {KERNELS})",
        flush=True,
    )
    sink = _CountingSink(ClientSink(client))

    def on_step(step: Step, worker: Worker) -> None:
        _print_step(scenario, step, worker)

    with client:
        try:
            # from what the models hold: what an earlier run left and no longer holds goes
            replay(
                scenario,
                sink,
                settings=settings.geometry,
                algorithm=algorithm,
                on_step=on_step,
                take_over=True,
            )
        except OroClientError as error:
            return _server_failure(url, error)
    print(f"oro worker: {scenario.name}: done ({sink.revisions} revisions sent)", flush=True)
    return 0


def _print_step(scenario: Scenario, step: Step, worker: Worker) -> None:
    index = scenario.steps.index(step) + 1
    time = "" if worker.world is None else f"  t={worker.world.time:g}"
    print(f"[{index}/{len(scenario.steps)}] {step.name}{time}")
    if step.description:
        print(
            textwrap.fill(
                " ".join(step.description.split()),
                100,
                initial_indent="    ",
                subsequent_indent="    ",
            )
        )
    for line in summary(worker):
        print(f"    {line}")
    sys.stdout.flush()


def _listen_address(text: str) -> tuple[str, int]:
    host, _, port_text = text.rpartition(":")
    try:
        port = int(port_text)
    except ValueError:
        raise _Usage(f"--listen or ORO_LISTEN: expected [HOST:]PORT, got {text!r}") from None
    if not 0 < port < 65536:
        raise _Usage(f"--listen or ORO_LISTEN: port {port} is out of range")
    return host or "127.0.0.1", port


def _live(settings: WorkerSettings, url: str) -> int:
    """Live mode: ``--listen`` (and ``--scene``), served by :func:`find_serve_live`'s function."""
    serve = find_serve_live()
    if serve is None:
        live = (
            "live mode (`oro worker --kb URL --scene FILE --listen [HOST:]PORT`) needs "
            "worker.live, which this installation does not have"
        )
        if settings.listen is not None:
            raise _Usage(f"{live}: replay a story with --scenario FILE")
        raise _Usage(f"--scenario FILE is required: {live}")
    if settings.scenario is not None:
        raise _Usage(
            "give --scenario (replay a story) or --listen (live frames), not both"
            " (or ORO_SCENARIO, ORO_LISTEN)"
        )
    if settings.listen is None:
        raise _Usage("give --scenario FILE (replay a story) or --listen [HOST:]PORT (live frames)")
    if settings.scene is None:
        raise _Usage("--listen needs --scene FILE: the scene the live frames are about")
    host, port = _listen_address(settings.listen)
    scene = load_scenario(_scenario_file(settings.scene)).scene
    token = settings.token or None
    try:
        client = _connect(url, token)
    except OroClientError as error:
        return _server_failure(url, error)
    with client:
        worker = Worker(
            scene, ClientSink(client), settings=settings.geometry, algorithm=settings.algorithm
        )
        print(
            f"oro worker: live frames on {host}:{port}, into {url} (sight kernels: {KERNELS})",
            flush=True,
        )
        try:
            worker.take_over()  # what an earlier worker left goes at the first frame
            serve(worker, host, port, token=token)
        except OroClientError as error:
            return _server_failure(url, error)
    return 0
