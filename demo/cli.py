"""``oro demo [SCRIPT] [--no-beliefs] [--keep-serving]``: a paper scenario end to end (see
:mod:`demo.run`). Its output starts with the link to the viewer on the demo's own server, which
stops with the demo unless ``--keep-serving`` (then it serves until Ctrl-C).

``SCRIPT`` is a shipped demo script's name (``paper-fig1``, ``paper-fig2``, ``paper-fig5``,
``moved-box``, or just ``fig1``...; default ``paper-fig1``) or a script file
(:mod:`demo.script`). Exit codes: 0 when the table is clean at the end (the executive may have
made new plans on the way), 3 when it is not (no plan, or the executive gave up), 2 for a bad
script, 1 when a part of the system failed. What ``--no-beliefs`` shows per scenario is in the
README's tour.
"""

from __future__ import annotations

import argparse
import contextlib
import sys
import threading

from clients import OroClientError
from demo.script import DemoScriptError, demo_script, shipped_scripts

__all__ = ["register_demo", "run"]


def register_demo(sub: argparse._SubParsersAction[argparse.ArgumentParser]) -> None:
    parser = sub.add_parser(
        "demo",
        help="run a paper scenario end to end: server, worker, dialogue, planner, executive",
        description=(
            "Run a paper scenario end to end on the embedded default (nothing to start by hand) "
            "and print, step by step, each agent's key facts, the dialogue, the shared plan and "
            f"what was executed or skipped. Shipped scripts: {', '.join(shipped_scripts())}."
        ),
    )
    parser.add_argument(
        "script", nargs="?", default="paper-fig1", help="a shipped script's name, or a file"
    )
    parser.add_argument(
        "--no-beliefs",
        action="store_true",
        help="Algorithm 1: every present human is assumed to know everything",
    )
    parser.add_argument(
        "--keep-serving",
        action="store_true",
        help="keep the demo's server up at the end, for its viewer (the link it prints), until"
        " Ctrl-C",
    )
    parser.set_defaults(handler=run)


def run(args: argparse.Namespace) -> int:
    from demo.run import run_demo  # noqa: PLC0415 - the whole system, only when asked

    try:
        script = demo_script(args.script)
    except DemoScriptError as error:
        print(f"oro demo: {error.message}", file=sys.stderr)
        return 2
    try:
        result = run_demo(
            script,
            beliefs=not args.no_beliefs,
            on_served=_serve_until_interrupted if args.keep_serving else None,
        )
    except DemoScriptError as error:
        print(f"oro demo: {error.message}", file=sys.stderr)
        return 2
    except OroClientError as error:
        print(f"oro demo: {error.message}", file=sys.stderr)
        return 1
    done = result.report is not None and result.report.succeeded
    return 0 if done else 3


def _serve_until_interrupted(url: str) -> None:
    print(f"\noro demo: still serving: the viewer at {url}/viewer/ (Ctrl-C to stop)", flush=True)
    with contextlib.suppress(KeyboardInterrupt):
        threading.Event().wait()
