"""Fixtures of the viewer's browser tests: the system's Chromium under Playwright, a page that
records its errors, and a screenshot of it after each test (see :mod:`tests.viewer.browser`)."""

from __future__ import annotations

from collections.abc import Iterator

import pytest
from playwright.sync_api import Browser, ConsoleMessage, Page, sync_playwright

from tests.viewer.browser import Browsing, chromium_path, screenshot_name

#: WebGL in software: headless Chromium has no GPU here; the page composited in software too
#: (compositing in SwiftShader's emulated GPU costs more than drawing: see bench/viewer.py)
CHROMIUM_ARGS = [
    "--use-gl=angle",
    "--use-angle=swiftshader",
    "--enable-unsafe-swiftshader",
    "--disable-gpu-compositing",
]


#: The browser lives for this package only: while Playwright's sync API is open it keeps an event
#: loop running on the main thread, and tests elsewhere call ``asyncio.run``.
@pytest.fixture(scope="package")
def browser() -> Iterator[Browser]:
    path = chromium_path()
    if path is None:
        pytest.skip(
            "no Chromium on this machine: scripts/test.sh installs Debian's"
            " (apt-get install chromium), or set ORO_CHROMIUM to one"
        )
    with sync_playwright() as playwright:
        launched = playwright.chromium.launch(executable_path=path, args=CHROMIUM_ARGS)
        try:
            yield launched
        finally:
            launched.close()


@pytest.fixture
def browsing(request: pytest.FixtureRequest) -> Browsing:
    return Browsing(screenshot_name(request.node.name))


@pytest.fixture
def page(browser: Browser, browsing: Browsing) -> Iterator[Page]:
    """A fresh page (1280×800) whose page errors and console errors go to ``browsing``; its
    screenshot is saved when the test ends, passed or failed, unless the test saved it."""
    context = browser.new_context(viewport={"width": 1280, "height": 800})
    page = context.new_page()
    page.on("pageerror", lambda error: browsing.errors.append(f"page error: {error}"))

    def console(message: ConsoleMessage) -> None:
        if message.type == "error":
            browsing.errors.append(f"console error: {message.text}")

    page.on("console", console)
    try:
        yield page
    finally:
        if not browsing.shot:
            page.screenshot(path=str(browsing.screenshot))
        context.close()
