"""``oro serve``: the knowledge server on uvicorn (uvloop, httptools).

Flags override ``ORO_*`` environment variables, which override the defaults of
:class:`api.settings.ServerSettings`. Once it listens (and a ``--scenario``'s story has been
replayed), it prints where: the address, the replay, the models, the live frames under
``/geometry`` and the API's pages at ``/docs`` (:func:`startup_lines`).
"""

from __future__ import annotations

import argparse
import gc
import math
import socket
import sys
from collections.abc import Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Any

import uvicorn
from fastapi import FastAPI
from pydantic import ValidationError

from api.app import create_app
from api.oro_socket.server import OroSocketServer, refusal
from api.settings import LOOPBACK, ServerSettings
from contracts.errors import OroError
from oro_server.exceptions import InvalidArgument
from oro_server.kb import KnowledgeBase
from serving.http_protocol import HttpProtocol

if TYPE_CHECKING:
    from api.geometry import EmbeddedGeometry


def register_serve(sub: argparse._SubParsersAction[argparse.ArgumentParser]) -> None:
    parser = sub.add_parser("serve", help="serve every agent's model over HTTP and websocket")
    parser.add_argument("--host", help="address to bind (default 127.0.0.1)")
    parser.add_argument("--port", type=int, help="port to bind (default 6970)")
    where = parser.add_mutually_exclusive_group()
    where.add_argument("--data-dir", type=Path, help="where the durable store lives")
    where.add_argument("--memory", action="store_true", default=None, help="keep nothing on disk")
    parser.add_argument(
        "--ontology", type=Path, action="append", help="a further ontology file (repeatable)"
    )
    parser.add_argument("--robot-id", help="the robot's id, an alias of `myself` (default ROBOT)")
    parser.add_argument(
        "--belief-depth",
        type=int,
        help="how many agents deep a chain of beliefs goes (default 2: PATRICK~BOB)",
    )
    parser.add_argument("--token", help="require 'Authorization: Bearer TOKEN' everywhere")
    parser.add_argument(
        "--oro-port",
        type=int,
        help="port of the ORO / KnowledgeCore socket protocol, for pykb, pyoro and liboro"
        " (default 6969; 0 turns it off)",
    )
    parser.add_argument(
        "--oro-host", help="address the ORO socket binds (default 127.0.0.1; see --oro-insecure)"
    )
    parser.add_argument(
        "--oro-insecure",
        action="store_true",
        default=None,
        help="serve the ORO socket, which has no authentication, even where that is unsafe: on"
        " a --oro-host other than loopback, or beside a --token it cannot check",
    )
    parser.add_argument("--query-timeout", type=float, dest="query_timeout_s", help="seconds")
    parser.add_argument(
        "--history-retention",
        type=_positive_seconds,
        dest="history_retention_s",
        metavar="SECONDS",
        help="keep each model's changes of the last SECONDS only (default: every change)",
    )
    parser.add_argument(
        "--scenario",
        type=Path,
        metavar="FILE",
        help="replay a scenario into the models at start-up and take live frames under"
        " /geometry (a file, or a shipped one: paper-fig1, paper-fig2, paper-fig5)",
    )
    parser.add_argument(
        "--no-beliefs",
        dest="geometry_beliefs",
        action="store_false",
        default=None,
        help="with --scenario: the paper's Algorithm 1 (every present agent is assumed to share"
        " the robot's beliefs), to compare",
    )
    parser.set_defaults(handler=serve)


def _positive_seconds(text: str) -> float:
    try:
        seconds = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"not a number of seconds: {text!r}") from None
    if not math.isfinite(seconds) or seconds <= 0:
        raise argparse.ArgumentTypeError(f"must be a finite number of seconds above 0: {text!r}")
    return seconds


def settings_from(args: argparse.Namespace) -> ServerSettings:
    """Flags given on the command line, over the environment, over the defaults."""
    given: dict[str, Any] = {
        name: getattr(args, name)
        for name in (
            "host",
            "port",
            "data_dir",
            "memory",
            "robot_id",
            "belief_depth",
            "token",
            "oro_port",
            "oro_host",
            "oro_insecure",
            "query_timeout_s",
            "history_retention_s",
            "scenario",
            "geometry_beliefs",
        )
        if getattr(args, name, None) is not None
    }
    if args.ontology:
        given["ontology"] = tuple(args.ontology)
    try:
        return ServerSettings(**given)
    except ValidationError as e:
        raise InvalidArgument(_refused(e, given), field=_first_field(e)) from None


def _refused(error: ValidationError, given: dict[str, Any]) -> str:
    """Each refused setting, named as it was given (its flag or its variable), and why."""
    parts = []
    for item in error.errors():
        name = str(item["loc"][0]) if item["loc"] else "settings"
        source = "on the command line" if name in given else f"ORO_{name.upper()}"
        parts.append(f"{name} ({source}): {item['msg']}, not {item['input']!r}")
    return "; ".join(parts)


def _first_field(error: ValidationError) -> str:
    loc = error.errors()[0]["loc"]
    return str(loc[0]) if loc else "settings"


def serve(args: argparse.Namespace) -> int:
    settings = settings_from(args)
    if settings.exposed_without_token:
        print(
            f"warning: serving on {settings.host} without a token: anyone who can reach this"
            " address can read and change every model (use --token)",
            file=sys.stderr,
        )
    if settings.oro_port and (why := refusal(settings)) is not None:
        print(f"oro serve: {why}", file=sys.stderr)
        if settings.oro_host not in LOOPBACK:
            return 2  # beside a token it is only off
    if settings.scenario is not None:
        from api.geometry import check_scenario  # noqa: PLC0415 - geometry only when asked

        problem = check_scenario(settings.scenario, settings.core().max_statement_chars)
        if problem is not None:
            print(f"oro serve: --scenario: {problem}", file=sys.stderr)
            return 2
    try:
        kb = KnowledgeBase(settings.core())
    except OroError as error:
        print(f"oro serve: {error}", file=sys.stderr)
        return 1
    with kb:
        # what start-up allocated (ontology, compiled T-box, the stored models, code) is never
        # garbage: keep the collector off it, and collect less often
        gc.collect()
        gc.freeze()
        gc.set_threshold(*settings.gc_thresholds)
        app = create_app(settings, kb=kb)
        _AnnouncingServer(uvicorn_config(app, settings), app, settings, kb).run()
    return 0


class _AnnouncingServer(uvicorn.Server):
    """uvicorn's server, printing :func:`startup_lines` once it listens: after the app's
    lifespan has started (a scenario's story replayed) and its sockets are bound."""

    def __init__(
        self, config: uvicorn.Config, app: FastAPI, settings: ServerSettings, kb: KnowledgeBase
    ) -> None:
        super().__init__(config)
        self.app = app
        self.settings = settings
        self.kb = kb

    async def startup(self, sockets: list[socket.socket] | None = None) -> None:
        await super().startup(sockets)
        if not self.started:
            return
        port = self.servers[0].sockets[0].getsockname()[1] if self.servers else self.config.port
        geometry: EmbeddedGeometry | None = getattr(self.app.state, "geometry", None)
        oro_socket: OroSocketServer | None = getattr(self.app.state, "oro_socket", None)
        oro_port = oro_socket.port if oro_socket is not None else None
        lines = startup_lines(self.settings, int(port), self.kb.models(), geometry, oro_port)
        print("\n".join(lines), flush=True)


def startup_lines(
    settings: ServerSettings,
    port: int,
    models: Sequence[str],
    geometry: EmbeddedGeometry | None = None,
    oro_port: int | None = None,
) -> list[str]:
    """What ``oro serve`` prints once it listens on ``port``: where, the data, the replay and
    the live frames (with a scenario), the models, the viewer and the API's pages, and the ORO
    socket's address when it listens on ``oro_port``."""
    host = f"[{settings.host}]" if ":" in settings.host else settings.host
    url = f"http://{host}:{port}"
    where = "memory" if settings.memory else str(settings.core().data_dir)
    lines = [f"oro: serving on {url} (data: {where})"]
    if geometry is not None:
        scenario = geometry.scenario
        frames = sum(len(step.frames) for step in scenario.steps)
        beliefs = (
            "Algorithm 2, each human's own beliefs"
            if settings.geometry_beliefs
            else "Algorithm 1, every present agent shares the robot's"
        )
        lines.append(
            f"oro: replayed {scenario.name} into the models"
            f" ({len(scenario.steps)} steps, {frames} frames; {beliefs})"
        )
    lines.append(f"oro: models: {', '.join(models)}")
    if geometry is not None:
        lines.append(
            f"oro: live frames: {url}/geometry/frames (POST, or a websocket),"
            f" the worker's state: {url}/geometry/state (sight kernels: {geometry.sight_kernels})"
        )
    token = " (with the token)" if settings.token else ""
    asks = " (it asks for the token)" if settings.token else ""
    lines.append(f"oro: viewer: {url}/viewer/{asks}")
    lines.append(f"oro: API docs: {url}/docs{token}")
    if oro_port is not None:
        oro_host = f"[{settings.oro_host}]" if ":" in settings.oro_host else settings.oro_host
        lines.append(
            f"oro: ORO socket (pykb, KnowledgeCore's protocol): {oro_host}:{oro_port},"
            " no authentication"
        )
    return lines


def uvicorn_config(app: FastAPI, settings: ServerSettings) -> uvicorn.Config:
    """How ``oro serve`` runs the app: uvloop, httptools (:mod:`serving.http_protocol`), websockets.

    The protocol layer lets websocket messages up to twice the app's limit through, so that a
    message a little over it gets a ``too_large`` answer on an open socket; one over twice the
    limit closes the socket (1009, message too big) before it is read whole."""
    return uvicorn.Config(
        app,
        host=settings.host,
        port=settings.port,
        loop="uvloop",
        http=HttpProtocol,  # httptools, its own refusals in JSON
        ws="websockets-sansio",
        ws_max_size=2 * settings.max_ws_message_bytes,
        ws_per_message_deflate=settings.ws_compression,
        log_level="warning",
        access_log=False,
    )
