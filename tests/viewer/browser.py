"""A real ``oro serve`` on loopback and Debian's Chromium driven by Playwright, for the viewer.

Chromium is the system's (``chromium`` on the ``PATH``, or ``ORO_CHROMIUM``): Playwright
downloads no browser here. WebGL runs in software (SwiftShader). Every page error and every
console error of the page is recorded; a test fails on any (:meth:`Browsing.check_clean`).
Screenshots go to ``ORO_TEST_ARTEFACTS`` (default ``test-artefacts/``) under ``viewer/``.
"""

from __future__ import annotations

import contextlib
import os
import queue
import re
import shutil
import socket
import subprocess
import sys
import threading
from collections.abc import Iterator
from dataclasses import dataclass, field
from pathlib import Path

import pytest
from playwright.sync_api import Page

ROOT = Path(__file__).resolve().parents[2]
START_TIMEOUT_S = 60.0
#: how long a wait on the page may take before the test fails (a deadline, not a measure)
WAIT_MS = 15_000


def chromium_path() -> str | None:
    """The system's Chromium: ``ORO_CHROMIUM``, or ``chromium`` on the ``PATH``."""
    given = os.environ.get("ORO_CHROMIUM")
    if given:
        return given
    return shutil.which("chromium") or shutil.which("chromium-browser")


def artefacts_dir() -> Path:
    base = Path(os.environ.get("ORO_TEST_ARTEFACTS", ROOT / "test-artefacts"))
    path = base / "viewer"
    path.mkdir(parents=True, exist_ok=True)
    return path


def _free_port() -> int:
    with socket.socket(socket.AF_INET, socket.SOCK_STREAM) as sock:
        sock.bind(("127.0.0.1", 0))
        port: int = sock.getsockname()[1]
        return port


@dataclass
class Server:
    """``oro serve --memory`` on a free loopback port (no ORO socket), until :meth:`stop`."""

    url: str
    process: subprocess.Popen[str]
    lines: list[str]

    def stop(self) -> None:
        if self.process.poll() is None:
            self.process.terminate()
            try:
                self.process.wait(timeout=10)
            except subprocess.TimeoutExpired:
                self.process.kill()
                self.process.wait(timeout=10)


@contextlib.contextmanager
def serving(*flags: str, port: int | None = None) -> Iterator[Server]:
    """A server started with ``flags`` (``--scenario paper-fig1``) on ``port`` (default: a
    free one), once it says it listens."""
    port = _free_port() if port is None else port
    command = ["serve", "--memory", "--host", "127.0.0.1", "--port", str(port), "--oro-port", "0"]
    with _running([*command, *flags], "oro: API docs: ") as (process, lines):
        yield Server(f"http://127.0.0.1:{port}", process, lines)


#: what ``oro demo --keep-serving`` says once it has run, before the viewer's link
DEMO_SERVING = "oro demo: still serving: the viewer at "


@contextlib.contextmanager
def demo_serving(script: str) -> Iterator[Server]:
    """``oro demo SCRIPT --keep-serving``, once it has run and says it still serves (its url:
    the demo's server's); stopped as Ctrl-C would (SIGINT) unless the test did."""
    with _running(["demo", script, "--keep-serving"], DEMO_SERVING) as (process, lines):
        link = lines[-1].removeprefix(DEMO_SERVING).split()[0]
        yield Server(link.removesuffix("/viewer/"), process, lines)


@contextlib.contextmanager
def _running(arguments: list[str], ready: str) -> Iterator[tuple[subprocess.Popen[str], list[str]]]:
    """``oro ARGUMENTS`` (without the ``ORO_*`` variables of this environment), once a line of
    its output starts with ``ready``; its lines up to that one."""
    env = {key: value for key, value in os.environ.items() if not key.startswith("ORO_")}
    process = subprocess.Popen(
        [sys.executable, "-m", "oro_server.cli", *arguments],
        cwd=ROOT,
        env=env,
        stdout=subprocess.PIPE,
        stderr=subprocess.STDOUT,
        text=True,
    )
    output: queue.Queue[str | None] = queue.Queue()

    def read() -> None:
        assert process.stdout is not None
        for line in process.stdout:
            output.put(line.rstrip("\n"))
        output.put(None)

    threading.Thread(target=read, daemon=True).start()
    lines: list[str] = []
    try:
        while not (lines and lines[-1].startswith(ready)):
            try:
                line = output.get(timeout=START_TIMEOUT_S)
            except queue.Empty:
                pytest.fail(f"oro {arguments[0]} did not start in time:\n" + "\n".join(lines))
            if line is None:
                pytest.fail(f"oro {arguments[0]} stopped:\n" + "\n".join(lines))
            lines.append(line)
        yield process, lines
    finally:
        Server("", process, lines).stop()


@dataclass
class Browsing:
    """What the page reported while a test drove it, and where its screenshot goes."""

    screenshot: Path
    errors: list[str] = field(default_factory=list)
    #: whether the test saved the screenshot itself (:meth:`snapshot`)
    shot: bool = False

    def snapshot(self, page: Page) -> None:
        """Save the page's screenshot now (while its server still runs), not at the end."""
        page.screenshot(path=str(self.screenshot))
        self.shot = True

    def check_clean(self) -> None:
        assert not self.errors, "the page reported errors:\n" + "\n".join(self.errors)


def screenshot_name(test_name: str) -> Path:
    return artefacts_dir() / (re.sub(r"[^\w.-]+", "_", test_name) + ".png")
