"""``contracts`` imports nothing of ours but itself, and nothing but the standard library."""

from __future__ import annotations

import ast
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
OURS = {"contracts", "serving", "oro_server", "api", "geometry", "clients", "demo", "bench"}


def imported(package: str) -> dict[str, set[str]]:
    """Each module of ``package`` (its path) and the top-level packages it imports."""
    found: dict[str, set[str]] = {}
    for path in sorted((ROOT / package).rglob("*.py")):
        tops: set[str] = set()
        for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
            if isinstance(node, ast.Import):
                tops |= {alias.name.partition(".")[0] for alias in node.names}
            elif isinstance(node, ast.ImportFrom) and node.level == 0 and node.module:
                tops.add(node.module.partition(".")[0])
        found[str(path.relative_to(ROOT))] = tops
    return found


def test_contracts_imports_only_the_standard_library_and_itself() -> None:
    allowed = set(sys.stdlib_module_names) | {"contracts"}

    assert {path: tops - allowed for path, tops in imported("contracts").items()} == {
        path: set() for path in imported("contracts")
    }
