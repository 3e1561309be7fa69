"""The one error tree: every error of the project is an OroError with its own kind and an HTTP
error status, taken from its branch unless it declares its own."""

from __future__ import annotations

import importlib
import pkgutil
import re
from collections.abc import Iterator

import pytest

import contracts.errors
from contracts.errors import BadRequest, OroError, Unauthorized, Unavailable

#: the packages whose errors answer on the wire (every one that may define an OroError)
PACKAGES = ("contracts", "serving", "oro_server", "api", "geometry", "clients", "demo")


def _import_every_module() -> None:
    for name in PACKAGES:
        package = importlib.import_module(name)
        for module in pkgutil.walk_packages(package.__path__, f"{name}."):
            if not module.name.endswith("__main__"):
                importlib.import_module(module.name)


def _subclasses(root: type[OroError]) -> Iterator[type[OroError]]:
    for sub in root.__subclasses__():
        yield sub
        yield from _subclasses(sub)


def _project_errors() -> list[type[OroError]]:
    _import_every_module()
    return [OroError, *dict.fromkeys(_subclasses(OroError))]


ERRORS = _project_errors()


def test_the_tree_reaches_the_core_the_servers_and_the_worker() -> None:
    modules = {error.__module__.partition(".")[0] for error in ERRORS}

    assert {"contracts", "serving", "oro_server", "api", "geometry"} <= modules


def test_every_error_has_its_own_kind() -> None:
    by_kind: dict[str, list[str]] = {}
    for error in ERRORS:
        by_kind.setdefault(error.kind, []).append(error.__qualname__)

    assert {kind: names for kind, names in by_kind.items() if len(names) > 1} == {}


@pytest.mark.parametrize("error", ERRORS, ids=lambda error: error.__qualname__)
def test_every_error_has_an_error_status_and_a_wire_kind(error: type[OroError]) -> None:
    assert 400 <= error.status <= 599
    assert re.fullmatch(r"[a-z]+(_[a-z]+)*", error.kind), error.kind


@pytest.mark.parametrize("error", ERRORS, ids=lambda error: error.__qualname__)
def test_an_error_that_declares_no_status_has_its_parents(error: type[OroError]) -> None:
    if "status" not in vars(error) and error is not OroError:
        parent = error.__mro__[1]
        assert issubclass(parent, OroError)
        assert error.status == parent.status


def test_the_status_is_the_branchs_not_the_leafs() -> None:
    class Refused(BadRequest):
        kind = "refused_here"

    assert (Refused("no").status, Refused("no").kind) == (400, "refused_here")
    assert Unavailable("later").status == 503
    assert Unauthorized("who").status == 401


def test_an_error_carries_its_message_and_its_detail() -> None:
    error = BadRequest("the column 3 is wrong", statement="x y", column=3)

    assert str(error) == "the column 3 is wrong"
    assert (error.message, dict(error.detail)) == (
        "the column 3 is wrong",
        {"statement": "x y", "column": 3},
    )


def test_the_docstring_draws_every_class_of_the_module() -> None:
    defined = {
        name
        for name, value in vars(contracts.errors).items()
        if isinstance(value, type) and issubclass(value, OroError)
    }
    drawn = set(re.findall(r"[├└]── (\w+)", contracts.errors.__doc__ or "")) | {"OroError"}

    assert drawn == defined
    for name in defined:
        error = getattr(contracts.errors, name)
        assert re.search(
            rf"\b{name}\s+{error.status}\s+{error.kind}\b", contracts.errors.__doc__ or ""
        )
