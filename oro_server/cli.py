"""The ``oro`` command line.

Subcommands come from the ``oro.commands`` entry-point group (see ``pyproject.toml``): each
entry point names a function that adds one subparser and sets its ``handler``. The knowledge
core brings ``check-ontology`` and ``tour``; the server and the geometry worker bring their own
commands the same way, so nothing here imports them.
"""

from __future__ import annotations

import argparse
import sys
from collections.abc import Callable, Sequence
from importlib.metadata import entry_points
from pathlib import Path

from contracts.errors import OroError
from oro_server.ontology import describe, load_ontology
from oro_server.settings import default_data_dir
from oro_server.tour import run_tour

Handler = Callable[[argparse.Namespace], int]
Register = Callable[["argparse._SubParsersAction[argparse.ArgumentParser]"], None]


def register_check_ontology(sub: argparse._SubParsersAction[argparse.ArgumentParser]) -> None:
    parser = sub.add_parser(
        "check-ontology",
        help="load the common-sense ontology (and any others) and report what it holds",
    )
    parser.add_argument("files", nargs="*", type=Path, help="further ontology files")
    parser.add_argument(
        "--no-commonsense", action="store_true", help="do not load the bundled ontology"
    )
    parser.set_defaults(handler=_check_ontology)


def _check_ontology(args: argparse.Namespace) -> int:
    ontology = load_ontology(args.files, commonsense=not args.no_commonsense)
    summary = describe(ontology)
    for source in summary.sources:
        print(f"loaded {source}")
    print(
        f"{summary.triples} triples: {summary.classes} classes, "
        f"{summary.object_properties} object properties, "
        f"{summary.datatype_properties} datatype properties, "
        f"{summary.individuals} individuals, {summary.axioms} axioms"
    )
    for problem in summary.problems:
        print(f"problem: {problem}")
    return 1 if summary.problems else 0


def register_tour(sub: argparse._SubParsersAction[argparse.ArgumentParser]) -> None:
    parser = sub.add_parser(
        "tour",
        help="play the paper's false-belief story in the knowledge core and show each model",
    )
    where = parser.add_mutually_exclusive_group()
    where.add_argument("--data-dir", type=Path, default=None, help=f"default: {default_data_dir()}")
    where.add_argument("--memory", action="store_true", help="keep nothing on disk")
    parser.set_defaults(handler=_tour)


def _tour(args: argparse.Namespace) -> int:
    data_dir = None if args.memory else (args.data_dir or default_data_dir())
    run_tour(data_dir, print)
    return 0


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="oro", description="A knowledge server that lets a robot put itself in your shoes."
    )
    sub = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")
    for entry in sorted(entry_points(group="oro.commands"), key=lambda e: e.name):
        register: Register = entry.load()
        register(sub)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    args = build_parser().parse_args(argv)
    handler: Handler = args.handler
    try:
        return handler(args)
    except OroError as error:
        print(f"oro {args.command}: {error.message}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    sys.exit(main())
