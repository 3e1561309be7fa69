"""The viewer: a page served at ``/viewer`` that shows the scene in 3D and each model's beliefs.

Its files are package data (``api/viewer/static``: ES modules, and three.js vendored under
``vendor/three`` with its licence and version), so an installed server serves them with no
network. The page speaks only the public API: ``GET /geometry/scene`` and ``/geometry/world``
(with a scenario), ``GET /models/{model}/state``, ``WS /revisions``. With a token, the files
themselves are open (``GET`` and ``HEAD`` only: they are the same for every server and hold no
data), and the page asks for the token once.
"""

from __future__ import annotations

from pathlib import Path
from typing import Final

from fastapi import FastAPI
from fastapi.staticfiles import StaticFiles

#: where the page is served
PATH: Final = "/viewer"
#: the page's files
STATIC_DIR: Final = Path(__file__).parent / "static"


def install(app: FastAPI) -> None:
    """Serve the page's files at :data:`PATH` (``/viewer/`` is ``index.html``)."""
    app.mount(PATH, StaticFiles(directory=STATIC_DIR, html=True), name="viewer")
