"""The facts panel under a stream of revisions while the view turns, traced by Chromium: it
follows each revision without making the browser compute the page's style or layout inside
its own script (a read of the layout there, after the scene's labels moved in the same frame,
would)."""

from __future__ import annotations

from collections.abc import Iterator

import httpx
import pytest
from playwright.sync_api import Browser, Page

from bench import chromium_trace
from bench.viewer import ORBIT_JS, PANEL_AT_JS, open_view
from tests.viewer.browser import WAIT_MS, Browsing, Server, serving


@pytest.fixture(scope="module")
def fig1() -> Iterator[Server]:
    """A server after Fig. 1; each test writes facts of its own names to PATRICK."""
    with serving("--scenario", "paper-fig1") as server:
        yield server


def test_the_panel_follows_revisions_without_forcing_style_or_layout(
    browser: Browser, page: Page, browsing: Browsing, fig1: Server
) -> None:
    with httpx.Client(base_url=fig1.url, timeout=10) as http:
        open_view(page, fig1.url)
        page.evaluate(ORBIT_JS)
        browser.start_tracing(page=page, categories=chromium_trace.CATEGORIES)
        for i in range(30):
            body = {"add": [f"NOTE_{i} isOn TABLE"], "remove": [f"NOTE_{i - 5} isOn TABLE"]}
            write = http.post("/models/PATRICK/statements", json=body)
            assert write.status_code == 200, write.text
            page.wait_for_function(PANEL_AT_JS, arg=write.json()["revision"], timeout=WAIT_MS)
        trace = chromium_trace.events(browser.stop_tracing())
        page.evaluate("window.benchOrbit = false")
        page.fill("#filter", "NOTE_")  # (the panel holds only the rows that fit)
        page.wait_for_selector('#fact-list li:text-is("NOTE_29 isOn TABLE")', timeout=WAIT_MS)
        shown = page.eval_on_selector_all("#fact-list li", "els => els.map(e => e.textContent)")
        browsing.snapshot(page)

    summary = chromium_trace.main_thread(trace)
    assert "facts.js" in {s.source for s in summary.scripts}  # the panel rendered meanwhile
    assert "turn" in {s.source for s in summary.scripts}  # and the view turned
    assert summary.forced == 0, summary.describe()
    # the facts of the last five writes, each with what it infers, and no others
    named = {word for fact in shown for word in fact.split() if word.startswith("NOTE_")}
    assert named == {f"NOTE_{i}" for i in range(25, 30)}
    browsing.check_clean()


def test_revisions_that_change_nothing_in_sight_change_nothing_on_the_page(
    browser: Browser, page: Page, browsing: Browsing, fig1: Server
) -> None:
    # each write adds a fact and removes one, both sorted after the rows shown (ZZ_...): the
    # panel follows each revision, and the browser has nothing to lay out or paint again
    with httpx.Client(base_url=fig1.url, timeout=10) as http:
        open_view(page, fig1.url)

        def write(i: int, kept: int = 5) -> None:
            body = {"add": [f"ZZ_{i} isOn TABLE"], "remove": [f"ZZ_{i - kept} isOn TABLE"]}
            answer = http.post("/models/PATRICK/statements", json=body)
            assert answer.status_code == 200, answer.text
            page.wait_for_function(PANEL_AT_JS, arg=answer.json()["revision"], timeout=WAIT_MS)

        for i in range(5):
            write(i)  # (the count grows: the page lays it out)
        count = page.text_content("#fact-count")
        browser.start_tracing(page=page, categories=chromium_trace.CATEGORIES)
        for i in range(5, 25):
            write(i)
        trace = chromium_trace.events(browser.stop_tracing())
        shown = page.eval_on_selector_all("#fact-list li", "els => els.map(e => e.textContent)")
        browsing.snapshot(page)

    summary = chromium_trace.main_thread(trace)
    assert not [s for s in shown if s.startswith("ZZ_")]  # beyond the rows shown
    assert page.text_content("#fact-count") == count
    assert "facts.js" in {s.source for s in summary.scripts}  # the panel rendered meanwhile
    assert (summary.layouts, summary.paints) == (0, 0), summary.describe()
    browsing.check_clean()
