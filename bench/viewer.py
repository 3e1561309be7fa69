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
3. the same scene while a writer (:mod:`bench.fact_writer`: 4 keep-alive connections from
   this process) sends fact updates to PATRICK's model over HTTP at a target rate (each one
   revision: one fact added, the one added 20 writes before removed), twice: "with the
   browser", the server and the writer on the cores the bench runs on (Chromium's), then
   "apart", both on another core (``--server-core N``, by default the first core the bench
   may not run on: run it as ``taskset -c 0 python -m bench.viewer``), as a robot's server
   and a browser on another machine would be. The rate it reached, and the page's frames a
   second meanwhile. "lag": from the last write's answer to the panel drawn at its revision
   (its rows and its count: the page is behind by that much when the writes stop);
   "kept up": the revisions socket stayed open (a reader that falls behind is closed).
   Then once more with the view still ("view still", the last placement): no frame is drawn
   for facts that move nothing, and "page CPU" is the browser's CPU an update.
   Such a row meets its target with the frames a second, 95% of the rate aimed at, a lag
   within 200 ms (the issue's bound for a fact to reach the panel) and the page kept up;
   "met" names what missed.

The CPU columns: the share of one core each part took during the row's window: the server
(its processes), the writer's threads, the page's renderer processes, Chromium's GPU process
(SwiftShader draws the WebGL canvas there, and the frames are composited there), and
"others": every process on the machine that is not this bench's (other programs take that
from the browser: the figures of a row with others near a core are the machine's, not the
page's). "page CPU": the renderer's and the GPU process's CPU time over the frames drawn,
what a frame costs the browser however much of a core it got (1000 ms over it: the most
frames a second the page could draw with a core to itself, the rest of Chromium aside); in
the row with the view still, over the updates. A line before the
table says where each part ran. ``--trace DIR`` records a
Chromium trace of each updates row (saved in ``DIR``) and prints, under the table, what the
page's main thread did (:mod:`bench.chromium_trace`: its tasks' wall and CPU time, its
scripts' CPU by file, style, layout and paint, its waits for the GPU process); the traced
rows' figures include the tracing's cost.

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
import mimetypes
import os
import shutil
import subprocess
import sys
import tempfile
import time
from dataclasses import dataclass
from pathlib import Path

from playwright.sync_api import Browser, Page, Route, sync_playwright

from bench import chromium_trace, process_cpu
from bench._table import Table, machine_line, reference
from bench.cpu_shares import Chromium, CpuWindow, Shares
from bench.fact_writer import CONNECTIONS, FactWriter
from bench.server import Server, running_server

TARGET_FPS = 30.0
TARGET_UPDATES_S = 300.0
#: an updates row meets its target with this share of TARGET_UPDATES_S reached, and a lag
#: within the issue's 200 ms for a fact to reach the panel
RATE_SHARE_MET = 0.95
LAG_MET_S = 0.2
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


def frames_per_second(page: Page, window_s: float, turning: bool = True) -> tuple[float, str]:
    """The page's frames drawn a second over ``window_s`` (its own counter) while the camera
    turns at every animation frame (``turning``; otherwise the view stands still), and the
    pixels each was drawn at (at the end)."""
    if turning:
        page.evaluate(ORBIT_JS)
    before = page.evaluate(COUNTER_JS)
    page.wait_for_timeout(window_s * 1000)
    after = page.evaluate(COUNTER_JS)
    page.evaluate("window.benchOrbit = false")
    return float((after[0] - before[0]) / ((after[1] - before[1]) / 1000)), str(after[2])


@dataclass(frozen=True, slots=True)
class Updated:
    """The updates row's figures: frames a second and pixels, the rate reached, the panel's
    lag (seconds), whether the page kept up, the CPU shares, whether the view turned."""

    fps: float
    drawn: str
    rate: float
    lag: float
    kept_up: bool
    shares: Shares
    turning: bool = True


def under_updates(
    page: Page,
    server: Server,
    window: float,
    tag: str,
    chromium: Chromium,
    cores: set[int] | None,
    turning: bool = True,
) -> Updated:
    """The page's frames a second while :data:`TARGET_UPDATES_S` fact updates a second are
    written (``tag``: :class:`FactWriter`'s) from threads on ``cores`` (``None``: the bench's),
    the view turning or not, and the panel's lag after the last."""
    writer = FactWriter(server.url, TARGET_UPDATES_S, window, tag, cores=cores)
    cpu = CpuWindow(server, chromium)
    writer.start()
    fps, drawn = frames_per_second(page, window, turning)
    writes = writer.join()
    shares = cpu.shares(writes.cpu_seconds)
    page.wait_for_function(PANEL_AT_JS, arg=writes.last_revision, timeout=WAIT_MS)
    lag = time.perf_counter() - writes.last_answered
    kept_up = page.get_attribute("body", "data-status") == "ready"
    return Updated(fps, drawn, writes.rate, lag, kept_up, shares, turning)


def apart_core(wanted: int | None) -> int | None:
    """The core the server and the writer move to for the rows "apart": ``wanted``, or the
    first core this process may not run on (``None``: none, the bench is not pinned)."""
    if wanted is not None:
        return wanted
    mine = os.sched_getaffinity(0)
    return next((c for c in range(os.cpu_count() or 1) if c not in mine), None)


def placements_of(mine: set[int], apart: int | None) -> list[tuple[str, set[int]]]:
    """Where the updates rows put the server and the writer: with the browser on ``mine``,
    then on core ``apart`` (if any), each with the words saying so."""
    placements = [(f"{cores_text(mine)}, with the browser", mine)]
    if apart is not None:
        placements.append((f"core {apart}, apart", {apart}))
    return placements


def cores_text(cores: set[int]) -> str:
    return "core" + ("s " if len(cores) > 1 else " ") + ",".join(str(c) for c in sorted(cores))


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
    parser = argparse.ArgumentParser(
        prog="python -m bench.viewer",
        description=__doc__,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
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
        help="the core of the rows 'apart' (default: the first core the bench may not run on)",
    )
    parser.add_argument(
        "--trace",
        type=Path,
        metavar="DIR",
        help="trace Chromium during the updates rows, save the traces in DIR and summarise"
        " the page's main thread",
    )
    args = parser.parse_args()
    if args.against is not None and not (args.against / "index.html").is_file():
        sys.exit(f"bench.viewer: --against {args.against}: no index.html there")
    cores = os.cpu_count() or 1
    if args.server_core is not None and not 0 <= args.server_core < cores:
        sys.exit(
            f"bench.viewer: --server-core {args.server_core}: this machine has cores 0-{cores - 1}"
        )
    if args.trace is not None:
        args.trace.mkdir(parents=True, exist_ok=True)
    return args


class Rows:
    """The table's rows, measured on one page of one browser."""

    def __init__(self, browser: Browser, page: Page, args: argparse.Namespace) -> None:
        self.browser = browser
        self.page = page
        self.window = 2.0 if args.quick else 5.0
        self.trace_dir: Path | None = args.trace
        self.table = Table(
            ["scene", "load", "page", "server, writer on", "fps", "drawn at", "target", "met",
             "lag", "kept up", "server", "writer", "renderer", "GPU", "others", "page CPU"],
            "llllrrllrlrrrrrr",
        )  # fmt: skip
        self.notes: list[str] = []
        #: processes not Chromium's (the servers')
        self.skip: set[int] = set()

    def add(
        self, scene: str, load: str, name: str, on: str, fps: float, drawn: str,
        shares: Shares, updated: Updated | None = None,
    ) -> None:  # fmt: skip
        turning = updated is None or updated.turning
        targets = [f"≥ {TARGET_FPS:.0f}"] if turning else []
        missed = ["fps"] if turning and fps < TARGET_FPS else []
        lag = kept_up = ""
        cost = shares.per_frame(fps)
        if updated is not None:
            rate = TARGET_UPDATES_S * RATE_SHARE_MET
            targets += [f"≥ {rate:.0f}/s", f"lag ≤ {LAG_MET_S * 1e3:.0f} ms"]
            missed += ["rate"] if updated.rate < rate else []
            missed += ["lag"] if updated.lag > LAG_MET_S else []
            missed += ["kept up"] if not updated.kept_up else []
            lag, kept_up = f"{updated.lag * 1e3:.0f} ms", "yes" if updated.kept_up else "no"
            cost = cost if turning else shares.per_update(updated.rate)
        met = "no: " + ", ".join(missed) if missed else "yes"
        self.table.add_row(
            scene, load, name, on, f"{fps:.1f}", drawn, ", ".join(targets), met, lag, kept_up,
            *shares.cells(), cost,
        )  # fmt: skip

    def chromium(self) -> Chromium:
        return Chromium.under(os.getpid(), self.skip)

    def idle(self, scene: str, server: Server, name: str) -> None:
        cpu = CpuWindow(server, self.chromium())
        fps, drawn = frames_per_second(self.page, self.window)
        self.add(scene, "idle", name, "", fps, drawn, cpu.shares())

    def updates(
        self, scene: str, server: Server, name: str, tag: str, on: str, cores: set[int],
        turning: bool = True,
    ) -> None:  # fmt: skip
        """An updates row, the server and the writer on ``cores`` (``on`` says which), the
        view turning or still."""
        process_cpu.pin(process_cpu.tree(server.pid), cores)
        if self.trace_dir is not None:
            self.browser.start_tracing(page=self.page, categories=chromium_trace.CATEGORIES)
        chromium = self.chromium()
        done = under_updates(self.page, server, self.window, tag, chromium, cores, turning)
        if self.trace_dir is not None:
            trace = self.browser.stop_tracing()
            file = self.trace_dir / f"updates-{tag}.json"
            file.write_bytes(trace)
            summary = chromium_trace.main_thread(chromium_trace.events(trace))
            self.notes.append(f"{name}, server and writer on {on} ({file}): {summary.describe()}")
        load = f"{done.rate:.0f} updates/s" + ("" if turning else ", view still")
        self.add(scene, load, name, on, done.fps, done.drawn, done.shares, done)


def main() -> None:
    args = parse_args()
    flags = [f for f in CHROMIUM_ARGS if not (args.gpu_compositing and "compositing" in f)]
    path = chromium_path()
    if path is None:
        sys.exit("bench.viewer: no chromium (apt-get install chromium, or set ORO_CHROMIUM)")
    mine = os.sched_getaffinity(0)
    apart = apart_core(args.server_core)
    placements = placements_of(mine, apart)
    load_before = os.getloadavg()
    pages: list[tuple[str, Path | None]] = [("this", None)]
    if args.against is not None:
        pages.insert(0, ("against", args.against))
    turns = [(r, name, where) for r in range(args.rounds) for name, where in pages]
    with (
        tempfile.TemporaryDirectory() as tmp,
        sync_playwright() as playwright,
        contextlib.ExitStack() as stack,
    ):
        browser = playwright.chromium.launch(executable_path=path, args=flags)
        page = browser.new_page(viewport={"width": 1280, "height": 800})
        errors: list[str] = []
        page.on("pageerror", lambda error: errors.append(str(error)))
        rows = Rows(browser, page, args)
        logs = Path(tmp)
        scene = Path(tmp) / "bench-viewer.yaml"
        scene.write_text(big_scene(200, 9))
        # the big scene's server starts first, while no page draws (its start takes a while)
        big = start_big_server(stack, logs, scene)
        rows.skip = set(process_cpu.tree(big.pid))

        progress("paper-fig1")
        fig1 = running_server(logs, {"ORO_SCENARIO": "paper-fig1"}, "fig1", SERVER_START_S)
        with fig1 as server:
            rows.skip |= set(process_cpu.tree(server.pid))
            for _, name, where in turns:
                serve_static(page, where)
                open_view(page, server.url)
                rows.idle("paper-fig1 (5 entities, 3 agents)", server, name)

        big_name = "200 objects, 10 agents"
        for turn, name, where in turns:
            progress(f"{big_name}: {name}")
            serve_static(page, where)
            open_view(page, big.url)
            process_cpu.pin(process_cpu.tree(big.pid), mine)
            rows.idle(big_name, big, name)
            for k, (on, cores) in enumerate(placements):
                progress(f"the same, {TARGET_UPDATES_S:.0f} fact updates a second, {on}: {name}")
                rows.updates(big_name, big, name, f"{turn}{name}{k}", on, cores)
            on, cores = placements[-1]
            progress(f"the same, the view still, {on}: {name}")
            rows.updates(big_name, big, name, f"{turn}{name}s", on, cores, turning=False)
        browser.close()
    print(machine_line(["playwright"]) + f", {browser_version(path)}")
    print(reference())
    print(conditions(mine, apart, load_before, args.trace is not None))
    print(rows.table.render())
    for note in rows.notes:
        print(note)
    if errors:
        print("page errors: " + "; ".join(errors))


def conditions(
    mine: set[int], apart: int | None, load: tuple[float, float, float], traced: bool
) -> str:
    """The line saying where each part ran."""
    text = (
        f"conditions: Chromium and this bench on {cores_text(mine)}; the updates rows' writer:"
        f" {CONNECTIONS} keep-alive connections from this process, aiming at"
        f" {TARGET_UPDATES_S:.0f} revisions a second; 'with the browser': the server and the"
        " writer share the browser's cores"
    )
    if apart is None:
        text += " (not pinned to a core: run it under `taskset -c 0` for the rows apart)"
    else:
        text += (
            f"; 'apart': they run on core {apart}, as a robot's server and a browser elsewhere"
            " would"
        )
    text += f"; load average before: {load[0]:.2f}. CPU columns: share of one core meanwhile."
    if traced:
        text += " Traced: the updates rows' figures include the tracing's cost."
    return text


def browser_version(path: str) -> str:
    out = subprocess.run([path, "--version"], capture_output=True, text=True, check=False)
    return out.stdout.strip() or "chromium"


if __name__ == "__main__":
    main()
