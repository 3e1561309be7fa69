"""The enums both sides of the wire use: defined once, as StrEnums of the wire's strings."""

from __future__ import annotations

import ast
import enum
import json
from pathlib import Path

import pytest

import clients
import oro_server.types
from contracts.enums import ChangeKind, LookupKind, Memory, Trigger

ROOT = Path(__file__).resolve().parents[2]
SHARED = (Trigger, Memory, ChangeKind, LookupKind)


def test_their_values_are_the_wires_strings() -> None:
    assert [t.value for t in Trigger] == ["new_matches", "becomes_true", "becomes_false"]
    assert [m.value for m in Memory] == ["longterm", "episodic", "shortterm"]
    assert [c.value for c in ChangeKind] == ["added", "removed"]
    assert [k.value for k in LookupKind] == [
        "instance",
        "class",
        "object_property",
        "datatype_property",
        "property",
        "literal",
    ]


@pytest.mark.parametrize("shared", SHARED, ids=lambda shared: shared.__name__)
def test_a_member_is_its_string_in_text_comparisons_and_json(shared: type[enum.StrEnum]) -> None:
    for member in shared:
        assert member == member.value
        assert str(member) == f"{member}" == member.value
        assert json.dumps({"k": member}) == json.dumps({"k": member.value})
        assert shared(member.value) is member


def test_the_core_and_the_client_hold_the_same_classes() -> None:
    assert (clients.Trigger, clients.Memory, clients.ChangeKind, clients.LookupKind) == SHARED
    for shared in SHARED:
        assert shared.__name__ not in vars(oro_server.types).get("__all__", ())


def test_no_module_of_the_project_defines_them_again() -> None:
    names = {shared.__name__ for shared in SHARED}
    defined = [
        f"{path.relative_to(ROOT)}: {node.name}"
        for package in ("contracts", "serving", "oro_server", "api", "geometry", "clients", "demo")
        for path in sorted((ROOT / package).rglob("*.py"))
        for node in ast.walk(ast.parse(path.read_text(encoding="utf-8")))
        if isinstance(node, ast.ClassDef) and node.name in names
    ]

    assert sorted(defined) == sorted(f"contracts/enums.py: {name}" for name in names)
