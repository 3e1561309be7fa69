"""The one-way flow of the README: perception → geometry → the models → the wire → the clients.

Each package may import only the packages below it in :data:`MAY_IMPORT`; every ``import`` of
the tree is read (at the top of a module, inside a function, under ``TYPE_CHECKING``), so a
backward arrow fails here with its file and line. Then the same rule as Python sees it: a fresh
interpreter that imports a package loads no module of a package it may not import.
"""

from __future__ import annotations

import ast
import json
import subprocess
import sys
from collections.abc import Iterator
from pathlib import Path
from typing import Final

import pytest

ROOT: Final = Path(__file__).resolve().parent.parent

#: every package of ours, and the packages of ours it may import (besides itself)
MAY_IMPORT: Final[dict[str, frozenset[str]]] = {
    "contracts": frozenset(),
    "serving": frozenset({"contracts"}),
    "oro_server": frozenset({"contracts"}),
    "geometry": frozenset({"contracts"}),
    "clients": frozenset({"contracts"}),
    "worker": frozenset({"contracts", "serving", "geometry", "clients"}),
    "api": frozenset({"contracts", "serving", "oro_server", "geometry", "worker"}),
    "demo": frozenset(
        {"contracts", "serving", "oro_server", "geometry", "worker", "api", "clients"}
    ),
}

OURS: Final = frozenset(MAY_IMPORT) | {"ontologies", "tests", "bench"}


def imports_of(path: Path) -> Iterator[tuple[int, str]]:
    """Each top-level package ``path`` imports, with the line of the import."""
    tree = ast.parse(path.read_text(encoding="utf-8"), filename=str(path))
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            for alias in node.names:
                yield node.lineno, alias.name.split(".")[0]
        elif isinstance(node, ast.ImportFrom) and node.level == 0 and node.module:
            yield node.lineno, node.module.split(".")[0]


def backward_imports(package: str) -> list[str]:
    allowed = MAY_IMPORT[package] | {package}
    found = []
    for path in sorted((ROOT / package).rglob("*.py")):
        for line, imported in imports_of(path):
            if imported in OURS and imported not in allowed:
                found.append(f"{path.relative_to(ROOT)}:{line} imports {imported}")
    return found


@pytest.mark.parametrize("package", sorted(MAY_IMPORT))
def test_no_package_imports_against_the_flow(package: str) -> None:
    assert backward_imports(package) == []


def test_every_package_of_ours_is_in_the_layering() -> None:
    packages = {p.parent.name for p in ROOT.glob("*/__init__.py")}
    assert packages - {"tests", "bench"} == set(MAY_IMPORT) | {"ontologies"}


def test_a_backward_import_is_found_with_its_file_and_line(tmp_path: Path) -> None:
    module = tmp_path / "late.py"
    module.write_text("import numpy\n\n\ndef f() -> None:\n    from api.errors import body\n")
    assert list(imports_of(module)) == [(1, "numpy"), (5, "api")]


def loaded_by(statement: str) -> set[str]:
    """The packages of ours a fresh interpreter has loaded after ``statement``."""
    script = (
        f"import sys, json; {statement}; "
        "print(json.dumps(sorted({m.split('.')[0] for m in sys.modules})))"
    )
    out = subprocess.run(
        [sys.executable, "-c", script], cwd=ROOT, capture_output=True, text=True, check=True
    ).stdout
    return set(json.loads(out)) & OURS


@pytest.mark.parametrize(
    ("statement", "package"),
    [
        ("import geometry.worker", "geometry"),
        ("import geometry.scenario.loader, geometry.replay", "geometry"),
        ("import clients", "clients"),
        ("import oro_server.kb", "oro_server"),
        ("import worker.cli", "worker"),
    ],
)
def test_importing_a_package_loads_nothing_it_may_not_import(statement: str, package: str) -> None:
    assert loaded_by(statement) <= MAY_IMPORT[package] | {package, "ontologies"}
