"""``serving`` imports ``contracts`` and third-party packages, never the core, a server, the
worker or the client."""

from __future__ import annotations

from tests.contracts.test_imports import OURS, imported


def test_serving_imports_contracts_and_no_other_package_of_ours() -> None:
    forbidden = OURS - {"contracts", "serving"}

    assert {path: tops & forbidden for path, tops in imported("serving").items()} == {
        path: set() for path in imported("serving")
    }
