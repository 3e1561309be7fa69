"""An app served by uvicorn on a free loopback port, in a background thread, for the time of a
``with`` block: the demo's own knowledge server (``oro demo``), and the tests' real server."""

from __future__ import annotations

import threading

import uvicorn
from fastapi import FastAPI

__all__ = ["BackgroundServer", "ServerDidNotStart"]

#: how long the server may take to start, seconds
START_TIMEOUT_S = 20.0


class ServerDidNotStart(RuntimeError):
    """uvicorn did not report itself started in time (or failed while starting)."""


class BackgroundServer:
    """``with BackgroundServer(app) as server: ... server.url ...``"""

    def __init__(self, app: FastAPI, host: str = "127.0.0.1") -> None:
        config = uvicorn.Config(app, host=host, port=0, log_level="warning", lifespan="on")
        self.server = uvicorn.Server(config)
        self._thread = threading.Thread(
            target=self.server.run, name="oro-background-server", daemon=True
        )

    def __enter__(self) -> BackgroundServer:
        self._thread.start()
        deadline = START_TIMEOUT_S
        step = 0.01
        while not self.server.started:
            if not self._thread.is_alive():
                raise ServerDidNotStart("the server stopped while starting")
            if deadline <= 0:
                self.__exit__()
                raise ServerDidNotStart(
                    f"the knowledge server did not start in {START_TIMEOUT_S} s"
                )
            self._thread.join(step)
            deadline -= step
        return self

    @property
    def port(self) -> int:
        sockets = self.server.servers[0].sockets
        port: int = sockets[0].getsockname()[1]
        return port

    @property
    def url(self) -> str:
        return f"http://127.0.0.1:{self.port}"

    def __exit__(self, *exc: object) -> None:
        self.server.should_exit = True
        self._thread.join(10)
