"""The sight path without its compiled kernels (an install without a C compiler): the sight
tests pass with the extension hidden, the numpy twins casting in its place."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import pytest

from geometry.sight.kernels import KERNELS, Kernels

ROOT = Path(__file__).resolve().parents[3]
HERE = Path(__file__).resolve().parent


def test_the_process_says_which_kernels_it_casts_with() -> None:
    try:
        import geometry.sight._kernels  # noqa: F401, PLC0415
    except ImportError:
        assert KERNELS is Kernels.NUMPY
    else:
        assert KERNELS is Kernels.COMPILED


@pytest.mark.skipif(KERNELS is Kernels.NUMPY, reason="already run without the kernels")
def test_the_sight_tests_pass_with_the_compiled_kernels_hidden() -> None:
    plugin = "tests.geometry.sight.hide_kernels"
    arguments = ["-q", "-x", "-p", "no:cacheprovider", "-p", plugin, str(HERE)]
    run = subprocess.run(
        [sys.executable, "-m", "pytest", *arguments],
        cwd=ROOT,
        capture_output=True,
        text=True,
        check=False,
        env={**os.environ, "PYTHONDONTWRITEBYTECODE": "1"},
    )
    assert run.returncode == 0, run.stdout[-4000:] + run.stderr[-4000:]
    assert "Warning" not in run.stdout, run.stdout[-4000:]
