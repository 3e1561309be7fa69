"""A pytest plugin (``-p tests.geometry.sight.hide_kernels``) that hides the compiled sight-ray
kernels from the run, as an install without a C compiler lacks them: importing
``geometry.sight._kernels`` fails, so :mod:`geometry.sight.kernels` takes the numpy twins."""

from __future__ import annotations

import sys
from collections.abc import Sequence
from importlib.abc import MetaPathFinder
from importlib.machinery import ModuleSpec
from types import ModuleType

HIDDEN = "geometry.sight._kernels"


class HideKernels(MetaPathFinder):
    """Refuses the compiled kernels' module, before any other finder sees it."""

    def find_spec(
        self, fullname: str, path: Sequence[str] | None, target: ModuleType | None = None
    ) -> ModuleSpec | None:
        if fullname == HIDDEN:
            raise ModuleNotFoundError(f"{HIDDEN} is hidden from this run", name=fullname)
        return None


def hide() -> None:
    """Hide the kernels from this process (before anything imports them)."""
    if any(name == HIDDEN or name.startswith("geometry.sight") for name in sys.modules):
        raise RuntimeError("the sight modules were imported before the kernels were hidden")
    sys.meta_path.insert(0, HideKernels())


hide()
