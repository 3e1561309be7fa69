"""The viewer's benchmark: frames a second in headless Chromium, and fact updates reaching it.

Run ``python -m bench.viewer [--quick]`` (Debian's ``chromium`` and Playwright, the test extra).
It starts ``oro serve --memory`` on a free loopback port for each scene, opens the viewer in
headless Chromium (software WebGL: SwiftShader) at 1280×800 on PATRICK's view, and reads the
page's own frame counter (``window.oroViewer.stage.frames``, one per frame drawn) over a
window while the camera turns a little at every animation frame (the page draws only when
something changed, so each frame counted is a new view). "drawn at": the canvas's drawing
buffer then (in software WebGL a moving view is drawn at half resolution). Chromium runs with
``--disable-gpu-compositing`` unless ``--gpu-compositing`` is given. Rows ("idle": no writes):

1. paper-fig1 (5 entities, 3 agents);
2. a generated scene of 200 movable boxes on a table and 10 agents (9 humans and the robot);
3. the same scene while a writer sends fact updates to PATRICK's model over HTTP at a target
   rate (each one revision: one fact added, the one added 20 writes before removed): the rate
   it reached, and the page's frames a second meanwhile. "lag": from the last write's answer
   to the panel drawn at its revision (its rows and its count: the page is behind by that much
   when the writes stop);
   "kept up": the revisions socket stayed open (a reader that falls behind is closed);
   "server": the share of a core the server took meanwhile (pinned with the bench, it takes
   it from the browser: ``--server-core N`` moves the big scene's server to core N).

``--against DIR``: another version of the page's static files (``api/viewer/static`` of another
checkout: ``--against /work/main/api/viewer/static``), served to the browser in place of this
one's for its rows (the same server, the same API; the document, ``index.html``, stays the
server's). Each row is measured for both pages in
turn, ``--rounds`` times (the machine's drift falls on both), the page of ``DIR`` first.

Progress goes to stderr, the table to stdout, with the machine's line and a speed reference.
"""

from __future__ import annotations

import argparse
import contextlib
import http.client
import json
import mimetypes
import os
import shutil
import subprocess
import sys
import tempfile
import threading
import time
from dataclasses import dataclass
from pathlib import Path

from playwright.sync_api import Page, Route, sync_playwright

from bench._table import Table, machine_line, reference
from bench.server import Server, running_server

TARGET_FPS = 30.0
TARGET_UPDATES_S = 300.0
#: the longest wait on the page (a deadline)
WAIT_MS = 60_000
#: the longest a server may take to start (the big scene's replay, on a loaded machine)
SERVER_START_S = 120.0
#: WebGL in software, as the viewer's tests run it (tests/viewer/conftest.py); the page's
#: frames composited in software too: compositing them in SwiftShader's emulated GPU costs
#: more than drawing them (``--gpu-compositing`` measures that)
CHROMIUM_ARGS = [
    "--use-gl=angle",
    "--use-angle=swiftshader",
    "--enable-unsafe-swiftshader",
    "--disable-gpu-compositing",
]


def chromium_path() -> str | None:
    return os.environ.get("ORO_CHROMIUM") or shutil.which("chromium")


def big_scene(objects: int, humans: int) -> str:
    """A scenario: ``objects`` small boxes in a grid on a 4 m table, ``humans`` people around
    it and the robot, one step (everyone waits)."""
    lines = [
        "name: bench-viewer",
        "description: the viewer's benchmark scene",
        "time_step: 1.0",
        "entities:",
        "  - id: TABLE",
        "    class: Table",
        "    shape: {box: [4.0, 2.0, 0.75]}",
        "    pose: {position: [0.0, 0.0, 0.375]}",
    ]
    per_row = 20
    for i in range(objects):
        x = -1.9 + (i % per_row) * 0.2
        y = -0.9 + (i // per_row) * 0.2
        lines += [
            f"  - id: OBJ_{i}",
            "    class: Box",
            "    shape: {box: [0.08, 0.08, 0.08]}",
            f"    pose: {{on: TABLE, at: [{x:.2f}, {y:.2f}]}}",
            "    movable: true",
        ]
    lines += [
        "agents:",
        "  - id: ROBOT",
        "    class: Robot",
        "    shape: {box: [0.6, 0.6, 1.3]}",
        "    body: {position: [0.0, 1.6, 0.65], yaw_deg: -90}",
        "    head: {position: [0.0, 1.5, 1.2], look_at: [0.0, 0.0, 0.8]}",
    ]
    for h in range(humans):
        x = -1.8 + h * (3.6 / max(humans - 1, 1))
        lines += [
            f"  - id: {'PATRICK' if h == 0 else f'HUMAN_{h}'}",
            "    class: Human",
            f"    body: {{position: [{x:.2f}, -1.5, 0.875], yaw_deg: 90}}",
            f"    head: {{position: [{x:.2f}, -1.4, 1.6], look_at: [{x:.2f}, 0.0, 0.8]}}",
        ]
    lines += ["steps:", "  - name: all_there", "    event: PATRICK waits"]
    return "\n".join(lines) + "\n"


def progress(text: str) -> None:
    print(f"bench.viewer: {text}", file=sys.stderr, flush=True)


def serve_static(page: Page, directory: Path | None) -> None:
    """Serve the page's files (``/viewer/...``: its scripts, styles and vendored modules; the
    document stays the server's) from ``directory`` instead of the server's (``None``: the
    server's)."""
    page.unroute("**/viewer/**")
    if directory is None:
        return

    def fulfil(route: Route) -> None:
        if route.request.resource_type == "document":  # (a page served by a route is no
            route.continue_()  # longer the server's: the browser blocks its websockets)
            return
        path = route.request.url.split("/viewer/", 1)[1].split("?", 1)[0] or "index.html"
        file = directory / path
        if not file.is_file():
            route.fulfill(status=404, body=f"not in {directory}: {path}")
            return
        kind = mimetypes.guess_type(file.name)[0] or "application/octet-stream"
        route.fulfill(status=200, body=file.read_bytes(), content_type=kind)

    page.route("**/viewer/**", fulfil)


def open_view(page: Page, url: str) -> None:
    page.goto(f"{url}/viewer/?model=PATRICK")
    page.wait_for_selector("body[data-status=ready]", timeout=WAIT_MS)


#: turns the camera about its target a little at every animation frame, as a user dragging the
#: view would (the page draws only on a change: each frame counted shows a new view)
ORBIT_JS = """() => {
  const { camera, controls } = window.oroViewer.stage;
  const offset = camera.position.clone().sub(controls.target);
  const turn = () => {
    if (!window.benchOrbit) return;
    offset.applyAxisAngle(camera.up, 0.01);
    camera.position.copy(controls.target).add(offset);
    controls.update();
    window.requestAnimationFrame(turn);
  };
  window.benchOrbit = true;
  window.requestAnimationFrame(turn);
}"""


#: whether the facts panel is drawn at revision ``arg`` or later
PANEL_AT_JS = "(at) => Number(document.getElementById('fact-list').dataset.revision) >= at"


#: the page's frame counter, the time, and the size of the canvas's drawing buffer
COUNTER_JS = """() => {
  const { frames, renderer } = window.oroViewer.stage;
  const canvas = renderer.domElement;
  return [frames, performance.now(), `${canvas.width}×${canvas.height}`];
}"""


def frames_per_second(page: Page, window_s: float) -> tuple[float, str]:
    """The page's frames drawn a second over ``window_s`` (its own counter) while the camera
    turns at every animation frame, and the pixels each was drawn at (at the end)."""
    page.evaluate(ORBIT_JS)
    before = page.evaluate(COUNTER_JS)
    page.wait_for_timeout(window_s * 1000)
    after = page.evaluate(COUNTER_JS)
    page.evaluate("window.benchOrbit = false")
    return float((after[0] - before[0]) / ((after[1] - before[1]) / 1000)), str(after[2])


@dataclass
class Writes:
    sent: int = 0
    seconds: float = 0.0
    last_revision: int = 0
    last_answered: float = 0.0


def write_facts(url: str, rate: float, seconds: float, writes: Writes, tag: str = "") -> None:
    """``rate`` revisions a second to PATRICK for ``seconds`` (paced by the clock); ``tag``
    names this run's facts apart from another's."""
    host, port = url.removeprefix("http://").split(":")
    connection = http.client.HTTPConnection(host, int(port), timeout=10)
    start = time.perf_counter()
    i = 0
    while (now := time.perf_counter()) - start < seconds:
        due = start + i / rate
        if now < due:
            time.sleep(due - now)
        fact = f"NOTE{tag}_{i} isOn TABLE"
        body = {"add": [fact], "remove": [f"NOTE{tag}_{i - 20} isOn TABLE"] if i >= 20 else []}
        connection.request(
            "POST",
            "/models/PATRICK/statements",
            json.dumps(body),
            {"Content-Type": "application/json"},
        )
        answer = connection.getresponse()
        revision = json.loads(answer.read())["revision"]
        assert answer.status == 200, answer.status
        writes.last_revision, writes.last_answered = revision, time.perf_counter()
        i += 1
    writes.sent, writes.seconds = i, time.perf_counter() - start
    connection.close()


def under_updates(
    page: Page, server: Server, window: float, tag: str
) -> tuple[float, str, float, float, bool, str]:
    """The page's frames a second and pixels while :data:`TARGET_UPDATES_S` fact updates a
    second are written (``tag``: :func:`write_facts`'), the rate reached, the panel's lag
    (seconds), whether the page kept up, and the share of a core the server took meanwhile."""
    writes = Writes()
    writer = threading.Thread(
        target=write_facts, args=(server.url, TARGET_UPDATES_S, window, writes, tag)
    )
    cpu_before = server.cpu_seconds()
    start = time.perf_counter()
    writer.start()
    fps, drawn = frames_per_second(page, window)
    writer.join()
    cpu_after = server.cpu_seconds()
    took = time.perf_counter() - start
    share = ""
    if cpu_before is not None and cpu_after is not None:
        share = f"{(cpu_after - cpu_before) / took:.0%}"
    page.wait_for_function(PANEL_AT_JS, arg=writes.last_revision, timeout=WAIT_MS)
    lag = time.perf_counter() - writes.last_answered
    kept_up = page.get_attribute("body", "data-status") == "ready"
    return fps, drawn, writes.sent / writes.seconds, lag, kept_up, share


def move_server(server: Server, core: int) -> None:
    """Run every thread of ``server``'s process on ``core`` (Linux)."""
    for task in Path(f"/proc/{server.pid}/task").iterdir():
        os.sched_setaffinity(int(task.name), {core})


def start_big_server(stack: contextlib.ExitStack, logs: Path, scene: Path) -> Server:
    """The big scene's server, kept by ``stack``; tried three times (on a loaded machine its
    start can outlast :data:`SERVER_START_S`)."""
    for attempt in range(3):
        settings = {"ORO_SCENARIO": str(scene)}
        try:
            server = running_server(logs, settings, f"big-{attempt}", SERVER_START_S)
            return stack.enter_context(server)
        except RuntimeError as error:
            progress(f"the big scene's server did not start ({error}): trying again")
    sys.exit("bench.viewer: the big scene's server did not start in three tries")


def parse_args() -> argparse.Namespace:
    parser = argparse.ArgumentParser(prog="python -m bench.viewer", description=__doc__)
    parser.add_argument("--quick", action="store_true", help="shorter windows")
    parser.add_argument(
        "--gpu-compositing",
        action="store_true",
        help="composite the page's frames in SwiftShader (Chromium's default) instead",
    )
    parser.add_argument(
        "--against",
        type=Path,
        metavar="DIR",
        help="another version of api/viewer/static, measured in turn with this one",
    )
    parser.add_argument("--rounds", type=int, default=1, help="turns of each page per row")
    parser.add_argument(
        "--server-core",
        type=int,
        metavar="N",
        help="run the big scene's server on core N (default: where the bench runs)",
    )
    args = parser.parse_args()
    if args.against is not None and not (args.against / "index.html").is_file():
        sys.exit(f"bench.viewer: --against {args.against}: no index.html there")
    return args


def main() -> None:
    args = parse_args()
    flags = [f for f in CHROMIUM_ARGS if not (args.gpu_compositing and "compositing" in f)]
    window = 2.0 if args.quick else 5.0
    path = chromium_path()
    if path is None:
        sys.exit("bench.viewer: no chromium (apt-get install chromium, or set ORO_CHROMIUM)")
    table = Table(
        ["scene", "load", "page", "fps", "drawn at", "target", "met", "lag", "kept up", "server"],
        "lllrrrlrlr",
    )
    with (
        tempfile.TemporaryDirectory() as tmp,
        sync_playwright() as playwright,
        contextlib.ExitStack() as stack,
    ):
        browser = playwright.chromium.launch(executable_path=path, args=flags)
        page = browser.new_page(viewport={"width": 1280, "height": 800})
        errors: list[str] = []
        page.on("pageerror", lambda error: errors.append(str(error)))

        logs = Path(tmp)
        scene = Path(tmp) / "bench-viewer.yaml"
        scene.write_text(big_scene(200, 9))
        # the big scene's server starts first, while no page draws (its start takes a while)
        big = start_big_server(stack, logs, scene)
        if args.server_core is not None:
            move_server(big, args.server_core)

        pages: list[tuple[str, Path | None]] = [("this", None)]
        if args.against is not None:
            pages.insert(0, ("against", args.against))
        turns = [(r, name, where) for r in range(args.rounds) for name, where in pages]

        def row(scene_name: str, load: str, name: str, fps: float, drawn: str, *rest: str) -> None:
            met = "yes" if fps >= TARGET_FPS else "no"
            table.add_row(
                scene_name, load, name, f"{fps:.1f}", drawn, f"≥ {TARGET_FPS:.0f}", met, *rest
            )

        progress("paper-fig1")
        fig1 = running_server(logs, {"ORO_SCENARIO": "paper-fig1"}, "fig1", SERVER_START_S)
        with fig1 as server:
            for _, name, where in turns:
                serve_static(page, where)
                open_view(page, server.url)
                fps, drawn = frames_per_second(page, window)
                row("paper-fig1 (5 entities, 3 agents)", "idle", name, fps, drawn, "", "", "")

        for turn, name, where in turns:
            progress(f"200 objects, 10 agents: {name}")
            serve_static(page, where)
            open_view(page, big.url)
            fps, drawn = frames_per_second(page, window)
            row("200 objects, 10 agents", "idle", name, fps, drawn, "", "", "")
            progress(f"the same, {TARGET_UPDATES_S:.0f} fact updates a second: {name}")
            fps, drawn, rate, lag, kept_up, share = under_updates(
                page, big, window, f"{turn}{name}"
            )
            row(
                "200 objects, 10 agents", f"{rate:.0f} updates/s", name, fps, drawn,
                f"{lag * 1000:.0f} ms", "yes" if kept_up else "no", share,
            )  # fmt: skip
        browser.close()
    print(machine_line(["playwright"]) + f", {browser_version(path)}")
    print(reference())
    print(table.render())
    if errors:
        print("page errors: " + "; ".join(errors))


def browser_version(path: str) -> str:
    out = subprocess.run([path, "--version"], capture_output=True, text=True, check=False)
    return out.stdout.strip() or "chromium"


if __name__ == "__main__":
    main()
