"""``oro worker``: the geometry worker, feeding a knowledge server.

Replay mode (what this module does today)::

    oro worker --scenario geometry/scenarios/paper-fig1.yaml --kb http://127.0.0.1:6970

replays the scenario's story frame by frame through a :class:`~geometry.worker.Worker` into
the server (:class:`~geometry.sinks.ClientSink`: one atomic revision per frame that changed
something, acknowledged before the next frame), prints after each step the key facts of each
agent's model (:func:`geometry.replay.summary`), and exits at the story's end. ``--no-beliefs``
runs the paper's Algorithm 1 instead of Algorithm 2 (every present agent is assumed to share the
robot's beliefs: the old behaviour, to compare). The worker only retracts what it pushed
itself: replay into models that do not hold the scenario's facts yet (a fresh
``oro serve --memory``).

Live mode (the hook)::

    oro worker --kb URL --scene FILE --listen [HOST:]PORT

takes perception frames over HTTP / websocket instead of a story. It is served by
``geometry.live.serve_live(worker, host, port)`` (another module, :mod:`geometry.live`): when
that module is installed, ``--listen`` builds the worker on ``--scene``'s scene (a scenario
file, whose steps are ignored) and hands it over; until then ``--scenario`` is required and
``--listen`` says live mode is not available. :func:`find_serve_live` is the one place that looks
the module up.

Exit codes: 0 at the story's end; 2 for bad input (a malformed scenario: the message names the
file, the line and the field; a bad ``--kb`` or ``--listen``; live mode not available); 1 when
the knowledge server cannot be reached, refuses the token, or fails.
"""

from __future__ import annotations

import argparse
import importlib
import sys
import textwrap
from collections.abc import Callable, Collection, Mapping
from pathlib import Path
from typing import cast
from urllib.parse import urlsplit

from clients import DEFAULT_URL, KnowledgeClient, OroClientError, TransportError, Unauthorized
from geometry.beliefs import Algorithm
from geometry.replay import replay, summary
from geometry.scenario import Scenario, Step, load_scenario
from geometry.sinks import ClientSink, FactSink
from geometry.types import FactChanges, Statement
from geometry.worker import Worker

__all__ = ["find_serve_live", "register_worker", "run_worker"]

#: ``serve_live(worker, host, port)``: serves live frames into ``worker`` until stopped
ServeLive = Callable[[Worker, str, int], None]


class _CountingSink:
    """A sink that counts the revisions it passes on."""

    def __init__(self, inner: FactSink) -> None:
        self.inner = inner
        self.revisions = 0

    def push(self, changes: Mapping[str, FactChanges]) -> None:
        self.inner.push(changes)
        if any(changes.values()):
            self.revisions += 1

    def held(self, models: Collection[str]) -> dict[str, frozenset[Statement]]:
        return self.inner.held(models)


def find_serve_live() -> ServeLive | None:
    """``geometry.live.serve_live`` if that module is installed, else ``None`` (the live-mode
    hook: nothing else in this module knows where live frames come from)."""
    try:
        module = importlib.import_module("geometry.live")
    except ModuleNotFoundError as error:
        if error.name == "geometry.live":
            return None
        raise
    serve = getattr(module, "serve_live", None)
    return cast(ServeLive, serve) if callable(serve) else None


def register_worker(sub: argparse._SubParsersAction[argparse.ArgumentParser]) -> None:
    parser = sub.add_parser(
        "worker",
        help="run the geometry worker: replay a scenario's story into a knowledge server",
        description=(
            "Replay a scenario (the paper's figures are in geometry/scenarios/) frame by frame "
            "into a knowledge server, printing each agent's model after each step."
        ),
    )
    parser.add_argument(
        "--scenario", type=Path, metavar="FILE", help="the scenario to replay (YAML)"
    )
    parser.add_argument(
        "--kb",
        metavar="URL",
        default=DEFAULT_URL,
        help=f"the knowledge server (default {DEFAULT_URL})",
    )
    parser.add_argument("--token", help="the server's bearer token, if it requires one")
    parser.add_argument(
        "--no-beliefs",
        action="store_true",
        help="Algorithm 1: every present agent shares the robot's beliefs (no false beliefs)",
    )
    live = parser.add_argument_group(
        "live mode", "frames over HTTP / websocket instead of a story (needs geometry.live)"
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


def run_worker(args: argparse.Namespace) -> int:
    try:
        url = _server_url(args.kb)
        if args.scene is not None and args.listen is None:
            raise _Usage("--scene is for live mode (--listen); a story's scene is its own")
        if args.listen is not None or args.scenario is None:
            return _live(args, url)
        return _replay(args, url)
    except _Usage as error:
        print(f"oro worker: {error}", file=sys.stderr)
        return 2


def _server_url(text: str) -> str:
    parts = urlsplit(text)
    if parts.scheme not in ("http", "https") or not parts.netloc:
        raise _Usage(f"--kb: expected http://HOST:PORT, got {text!r}")
    return text.rstrip("/")


def _algorithm(args: argparse.Namespace) -> Algorithm:
    return Algorithm.SIMPLE if args.no_beliefs else Algorithm.DISTINCT_BELIEFS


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
        hint = "give its token with --token" if error.status == 401 else ""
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


def _replay(args: argparse.Namespace, url: str) -> int:
    scenario = load_scenario(args.scenario)  # InvalidScenario: `oro` prints it, exit 2
    algorithm = _algorithm(args)
    try:
        client = _connect(url, args.token)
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
        f"into {url} ({mode})",
        flush=True,
    )
    sink = _CountingSink(ClientSink(client))

    def on_step(step: Step, worker: Worker) -> None:
        _print_step(scenario, step, worker)

    with client:
        try:
            # from what the models hold: what an earlier run left and no longer holds goes
            replay(scenario, sink, algorithm=algorithm, on_step=on_step, take_over=True)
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
        raise _Usage(f"--listen: expected [HOST:]PORT, got {text!r}") from None
    if not 0 < port < 65536:
        raise _Usage(f"--listen: port {port} is out of range")
    return host or "127.0.0.1", port


def _live(args: argparse.Namespace, url: str) -> int:
    """Live mode: ``--listen`` (and ``--scene``), served by :func:`find_serve_live`'s function."""
    serve = find_serve_live()
    if serve is None:
        live = (
            "live mode (`oro worker --kb URL --scene FILE --listen [HOST:]PORT`) needs "
            "geometry.live, which this installation does not have"
        )
        if args.listen is not None:
            raise _Usage(f"{live}: replay a story with --scenario FILE")
        raise _Usage(f"--scenario FILE is required: {live}")
    if args.scenario is not None:
        raise _Usage("give --scenario (replay a story) or --listen (live frames), not both")
    if args.listen is None:
        raise _Usage("give --scenario FILE (replay a story) or --listen [HOST:]PORT (live frames)")
    if args.scene is None:
        raise _Usage("--listen needs --scene FILE: the scene the live frames are about")
    host, port = _listen_address(args.listen)
    scene = load_scenario(args.scene).scene
    try:
        client = _connect(url, args.token)
    except OroClientError as error:
        return _server_failure(url, error)
    with client:
        worker = Worker(scene, ClientSink(client), algorithm=_algorithm(args))
        print(f"oro worker: live frames on {host}:{port}, into {url}", flush=True)
        try:
            worker.take_over()  # what an earlier worker left goes at the first frame
            serve(worker, host, port)
        except OroClientError as error:
            return _server_failure(url, error)
    return 0
