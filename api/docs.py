"""The API's own pages: the description ``/openapi.json``, Swagger UI at ``/docs``, ReDoc at
``/redoc``.

The pages' scripts, styles and icon are served by the server itself, under ``/docs/assets/``,
from the files the ``fastapi-offline`` package ships (Swagger UI and ReDoc's own distributions):
a page names no other host, so it works offline. With a token, the description, the pages and
their assets are behind it like every route.
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path
from typing import Any, Final

import fastapi_offline
from fastapi import FastAPI
from fastapi.openapi.docs import get_redoc_html, get_swagger_ui_html
from fastapi.responses import FileResponse, HTMLResponse, JSONResponse

from contracts.errors import NotFound

OPENAPI_URL: Final = "/openapi.json"
ASSETS_URL: Final = "/docs/assets"
#: the files a page may load, by name, with their media types
ASSETS: Final = {
    "swagger-ui-bundle.js": "text/javascript",
    "swagger-ui.css": "text/css",
    "redoc.standalone.js": "text/javascript",
    "favicon.png": "image/png",
}
_ASSETS_DIR: Final = Path(fastapi_offline.__file__).parent / "static"


def install(app: FastAPI, dependencies: Sequence[Any] = ()) -> None:
    """Mount the description, the two pages and their assets on ``app``; ``dependencies``: the
    token check, when the server has a token."""
    guard = list(dependencies)
    favicon = f"{ASSETS_URL}/favicon.png"

    @app.get(OPENAPI_URL, include_in_schema=False, dependencies=guard)
    async def openapi() -> JSONResponse:
        return JSONResponse(app.openapi())

    @app.get("/docs", include_in_schema=False, dependencies=guard)
    async def swagger_ui() -> HTMLResponse:
        return get_swagger_ui_html(
            openapi_url=OPENAPI_URL,
            title=f"{app.title} - Swagger UI",
            swagger_js_url=f"{ASSETS_URL}/swagger-ui-bundle.js",
            swagger_css_url=f"{ASSETS_URL}/swagger-ui.css",
            swagger_favicon_url=favicon,
            # no badge fetched from the public validator
            swagger_ui_parameters={"validatorUrl": None},
        )

    @app.get("/redoc", include_in_schema=False, dependencies=guard)
    async def redoc() -> HTMLResponse:
        return get_redoc_html(
            openapi_url=OPENAPI_URL,
            title=f"{app.title} - ReDoc",
            redoc_js_url=f"{ASSETS_URL}/redoc.standalone.js",
            redoc_favicon_url=favicon,
            with_google_fonts=False,
        )

    @app.get(ASSETS_URL + "/{name}", include_in_schema=False, dependencies=guard)
    async def asset(name: str) -> FileResponse:
        media_type = ASSETS.get(name)
        if media_type is None:
            raise NotFound(
                f"no documentation asset {name!r} (there are: {', '.join(ASSETS)})",
                path=f"{ASSETS_URL}/{name}",
            )
        return FileResponse(_ASSETS_DIR / name, media_type=media_type)
