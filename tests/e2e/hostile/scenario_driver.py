"""Run ``oro serve --scenario FILE`` and ``oro worker --scenario FILE`` over many files, in one
process (``python -m tests.e2e.hostile.scenario_driver MANIFEST OUT``).

Each file goes through the CLI's own entry point, :func:`oro_server.cli.main`, as the ``oro``
command runs it, and its exit code and what it wrote to stderr are recorded: one JSON object a
line in ``OUT`` (``id``, ``command``, ``code``, ``stderr``; ``crash``, a traceback, when ``main``
raised). One process for every file, because starting one per file would take most of the
corpus's time; a subprocess, so that a crash ends this, not pytest.

- ``worker --scenario FILE --kb http://127.0.0.1:1``, and live mode's ``worker --listen ...
  --scene FILE``: a scenario that loads goes on to reach the knowledge server, which is not
  there (exit 1); a refused one exits 2 before.
- ``serve --memory --port 0 --scenario FILE``: the real start-up on a free loopback port (the
  scenario checked, the knowledge base made, the story replayed into it by uvicorn's lifespan);
  only uvicorn's main loop is replaced by one that returns at once, so that a scenario that is
  taken serves for no time, and the server shuts down.

Each run has :data:`CASE_TIMEOUT_S` (an alarm, set after the commands' modules are imported),
so that a file that makes the reader loop is a failed entry, not a stuck suite.
"""

from __future__ import annotations

import contextlib
import io
import json
import signal
import sys
import traceback
from pathlib import Path
from types import FrameType

import uvicorn

# what the commands import on their first run, imported before any run's alarm is set
import api.app
import api.cli
import api.geometry
import worker.cli
from oro_server.cli import main

assert api.app and api.cli and api.geometry and worker.cli

CASE_TIMEOUT_S = 30


class CaseTimeout(Exception):
    pass


def _alarm(signum: int, frame: FrameType | None) -> None:
    raise CaseTimeout(f"no answer in {CASE_TIMEOUT_S} s")


async def _no_main_loop(self: uvicorn.Server) -> None:
    """uvicorn's main loop, over at once: the server starts, then shuts down."""


def commands(path: str) -> dict[str, list[str]]:
    return {
        "worker": ["worker", "--scenario", path, "--kb", "http://127.0.0.1:1"],
        "worker-live": [
            "worker",
            "--listen",
            "127.0.0.1:1",
            "--scene",
            path,
            "--kb",
            "http://127.0.0.1:1",
        ],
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
    }


def run(argv: list[str]) -> dict[str, object]:
    err, out = io.StringIO(), io.StringIO()
    result: dict[str, object] = {}
    signal.alarm(CASE_TIMEOUT_S)
    try:
        with contextlib.redirect_stderr(err), contextlib.redirect_stdout(out):
            try:
                result["code"] = main(argv)
            except SystemExit as stop:  # argparse
                result["code"] = stop.code if isinstance(stop.code, int) else 2
    except BaseException:  # noqa: BLE001 - what the CLI let escape is what the entry reports
        result["crash"] = traceback.format_exc(limit=8)[-3_000:]
    finally:
        signal.alarm(0)
    result["stderr"] = err.getvalue()[-3_000:]
    return result


def drive(manifest: Path, out: Path) -> None:
    signal.signal(signal.SIGALRM, _alarm)
    uvicorn.Server.main_loop = _no_main_loop  # type: ignore[method-assign]
    entries = json.loads(manifest.read_text())
    with out.open("w", encoding="utf-8") as sink:
        for entry in entries:
            for command, argv in commands(entry["path"]).items():
                record = {"id": entry["id"], "command": command, **run(argv)}
                sink.write(json.dumps(record, ensure_ascii=True) + "\n")
                sink.flush()


if __name__ == "__main__":
    drive(Path(sys.argv[1]), Path(sys.argv[2]))
