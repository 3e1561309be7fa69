"""The viewer in a real browser (Debian's Chromium under Playwright) over a real ``oro serve``:
what each agent's view draws after the paper's scenarios, the facts panel kept live, and the
messages for an unknown model, a server without the geometry worker, a lost connection and a
token. Every wait is on the page's DOM (Playwright's waiting, with a deadline); a page error or
a console error fails the test; each test leaves a screenshot (``test-artefacts/viewer/``)."""

from __future__ import annotations

import math
import signal
from collections.abc import Iterator
from typing import Any

import httpx
import pytest
from playwright.sync_api import Page

from bench.viewer import ORBIT_JS
from tests.viewer.browser import WAIT_MS, Browsing, Server, demo_serving, serving

SCENARIOS = ["paper-fig1", "paper-fig2", "paper-fig5"]
#: what the server logs in the console for each request refused without the token
REFUSED_401 = "status of 401"
#: what the browser logs in the console for a request answered 404
REFUSED_404 = "status of 404"


@pytest.fixture(scope="module")
def fig1() -> Iterator[Server]:
    with serving("--scenario", "paper-fig1") as server:
        yield server


@pytest.fixture(scope="module")
def fig2() -> Iterator[Server]:
    with serving("--scenario", "paper-fig2") as server:
        yield server


def open_view(page: Page, server: Server, model: str) -> None:
    """The viewer on ``model``, once it has loaded the facts and the world."""
    page.goto(f"{server.url}/viewer/?model={model}")
    page.wait_for_selector("body[data-status=ready]", timeout=WAIT_MS)


def marks(page: Page) -> dict[str, dict[str, Any]]:
    """The belief marks the 3D scene holds, by name (``belief:W_BOX``, ``belief-line:W_BOX``)."""
    found: list[dict[str, Any]] = page.evaluate("window.oroViewer.marks()")
    return {mark["name"]: mark for mark in found}


def world(server: Server) -> dict[str, Any]:
    answer: dict[str, Any] = httpx.get(f"{server.url}/geometry/world", timeout=10).json()
    return answer


def footprint_gap(point: list[float], centre: list[float], size: list[float]) -> float:
    """How far ``point`` is from a box's footprint (x, y), metres (0 inside it)."""
    dx = max(abs(point[0] - centre[0]) - size[0] / 2, 0.0)
    dy = max(abs(point[1] - centre[1]) - size[1] / 2, 0.0)
    return math.hypot(dx, dy)


@pytest.mark.parametrize("scenario", SCENARIOS)
def test_the_selector_lists_the_scenario_s_agents(
    page: Page, browsing: Browsing, scenario: str
) -> None:
    with serving("--scenario", scenario) as server:
        open_view(page, server, "PATRICK")  # his view: the screenshot shows his beliefs
        options = page.eval_on_selector_all("#model option", "els => els.map(e => e.value)")
        models = httpx.get(f"{server.url}/models", timeout=10).json()["models"]
        browsing.snapshot(page)
    assert options == models
    assert {"myself", "BOB", "PATRICK"} <= set(options)
    assert page.input_value("#model") == "PATRICK"
    browsing.check_clean()


def test_after_fig1_patrick_s_view_shows_the_false_belief(
    page: Page, browsing: Browsing, fig1: Server
) -> None:
    open_view(page, fig1, "PATRICK")
    page.wait_for_selector("#beliefs li[data-object=W_BOX][data-kind=distinct]", timeout=WAIT_MS)
    drawn = marks(page)
    now = world(fig1)

    sphere = drawn["belief:W_BOX"]
    assert sphere["type"] == "Mesh"
    assert (sphere["opacity"], sphere["transparent"]) == (1, False)  # opaque
    grey = now["objects"]["GREY_BOX"]["position"]
    # next to the grey box: its centre 0.13 m from the footprint, the box itself 7 cm away
    assert footprint_gap(sphere["position"], grey, [0.5, 0.5]) < 0.2
    line = drawn["belief-line:W_BOX"]["points"]
    real = now["objects"]["W_BOX"]["position"]
    assert line[:3] == pytest.approx(sphere["position"], abs=1e-5)
    assert line[3:] == pytest.approx(real, abs=1e-5)  # to where it really is
    assert footprint_gap(real, grey, [0.5, 0.5]) > 0.5
    assert "belief:B_BOX" not in drawn  # he saw where Bob put it
    browsing.check_clean()


def test_after_fig1_the_robot_s_view_has_no_belief_marks(
    page: Page, browsing: Browsing, fig1: Server
) -> None:
    open_view(page, fig1, "myself")

    assert marks(page) == {}
    assert page.locator("#beliefs li").count() == 0
    browsing.check_clean()


def test_after_fig2_patrick_s_view_shows_the_lack_of_belief(
    page: Page, browsing: Browsing, fig2: Server
) -> None:
    open_view(page, fig2, "PATRICK")
    page.wait_for_selector("#beliefs li[data-object=B_BOX][data-kind=unknown]", timeout=WAIT_MS)
    drawn = marks(page)

    sphere = drawn["belief:B_BOX"]
    assert sphere["transparent"] and sphere["opacity"] < 1  # translucent
    last = world(fig2)["beliefs"]["PATRICK"]["B_BOX"]["last_position"]
    assert sphere["position"] == pytest.approx(last, abs=1e-5)
    assert "belief-line:B_BOX" not in drawn  # no believed place to draw a line from
    browsing.check_clean()


def test_a_chain_s_view_shows_what_it_believes(
    page: Page, browsing: Browsing, fig1: Server
) -> None:
    open_view(page, fig1, "PATRICK~BOB")
    page.wait_for_selector("#beliefs li[data-object=W_BOX][data-kind=distinct]", timeout=WAIT_MS)
    drawn = marks(page)
    now = world(fig1)

    # the robot believes Patrick believes Bob believes the white box where Patrick does
    believed = now["beliefs"]["PATRICK~BOB"]["W_BOX"]["position"]
    assert drawn["belief:W_BOX"]["position"] == pytest.approx(believed, abs=1e-5)
    assert believed == pytest.approx(now["beliefs"]["PATRICK"]["W_BOX"]["position"], abs=1e-5)
    line = drawn["belief-line:W_BOX"]["points"]
    assert line[3:] == pytest.approx(now["objects"]["W_BOX"]["position"], abs=1e-5)
    option = page.text_content("#model option[value='PATRICK~BOB']") or ""
    assert "what PATRICK believes BOB believes" in option
    browsing.check_clean()


def test_switching_the_selector_switches_the_view(
    page: Page, browsing: Browsing, fig1: Server
) -> None:
    open_view(page, fig1, "myself")
    page.select_option("#model", "PATRICK")
    page.wait_for_selector("#beliefs li[data-object=W_BOX]", timeout=WAIT_MS)

    assert "model=PATRICK" in page.url
    browsing.check_clean()


#: what the agents' fields of view draw: the agents shown, the translucent cone's vertices (the
#: selected model's agent's), and the vertices of the lines (each other agent's cone outline,
#: and every gaze)
FIELDS_JS = """() => {
  const { drawn, agents } = window.oroViewer.state.scene;
  const count = (object) => object.geometry.getAttribute("position")?.count ?? 0;
  return {
    shown: [...agents.values()].filter((group) => group.visible).length,
    cone: count(drawn.selectedCones.object),
    translucent: drawn.selectedCones.object.material.transparent,
    lines: count(drawn.lines.object),
  };
}"""
#: a cone's outline: 16 segments around its rim and 8 from its apex, two ends each
OUTLINE_VERTICES = (16 + 8) * 2


def test_the_selected_agent_s_field_of_view_is_a_cone_the_others_outlines(
    page: Page, browsing: Browsing, fig1: Server
) -> None:
    for model in ["PATRICK", "myself"]:
        open_view(page, fig1, model)
        fields = page.evaluate(FIELDS_JS)
        shown = fields["shown"]
        assert shown >= 2, fields
        assert fields["cone"] > 0 and fields["translucent"], (model, fields)
        gazes = shown * 2
        assert fields["lines"] == (shown - 1) * OUTLINE_VERTICES + gazes, (model, fields)
    browsing.check_clean()


#: the canvas's drawing buffer as wide as it is on the page
SHARP_JS = (
    "() => { const c = oroViewer.stage.renderer.domElement; return c.width === c.clientWidth; }"
)


def test_a_turning_view_is_drawn_coarser_then_sharp_once_still(
    page: Page, browsing: Browsing, fig1: Server
) -> None:
    open_view(page, fig1, "PATRICK")
    assert page.evaluate("window.oroViewer.stage.software")  # (SwiftShader: the tests' WebGL)
    page.wait_for_function(SHARP_JS, timeout=WAIT_MS)

    page.evaluate(ORBIT_JS)
    page.wait_for_function(f"() => !({SHARP_JS})()", timeout=WAIT_MS)  # half the pixels
    coarse = page.evaluate("() => window.oroViewer.stage.renderer.domElement.width")
    page.evaluate("window.benchOrbit = false")
    page.wait_for_function(SHARP_JS, timeout=WAIT_MS)

    width = page.evaluate("() => window.oroViewer.stage.renderer.domElement.clientWidth")
    assert coarse == width // 2
    browsing.check_clean()


def test_the_timeline_shows_an_earlier_step_and_live_returns(
    page: Page, browsing: Browsing, fig1: Server
) -> None:
    open_view(page, fig1, "PATRICK")
    page.wait_for_selector("#beliefs li[data-object=W_BOX]", timeout=WAIT_MS)

    page.fill("#filter", "W_BOX isNextTo")  # (the panel holds only the rows that fit)
    page.focus("#time")
    page.keyboard.press("Home")  # the first frame: everyone sees the white box where it starts
    page.wait_for_selector("body[data-time-mode=past][data-status=ready]", timeout=WAIT_MS)
    page.wait_for_selector("#beliefs li", state="detached", timeout=WAIT_MS)
    assert "frame 1 of 8" in (page.text_content("#time-label") or "")
    assert page.locator('#fact-list li:text-is("W_BOX isNextTo B_BOX")').count() == 1
    browsing.snapshot(page)

    page.click("#live")
    page.wait_for_selector("#beliefs li[data-object=W_BOX][data-kind=distinct]", timeout=WAIT_MS)
    assert page.locator('#fact-list li:text-is("W_BOX isNextTo B_BOX")').count() == 0
    browsing.check_clean()


def test_a_fact_written_over_rest_appears_in_the_panel_and_goes(
    page: Page, browsing: Browsing, fig1: Server
) -> None:
    open_view(page, fig1, "PATRICK")
    page.fill("#filter", "MUG")  # (the panel holds only the rows that fit)
    write = httpx.post(
        f"{fig1.url}/models/PATRICK/statements", json={"add": ["MUG isOn TABLE"]}, timeout=10
    )
    assert write.status_code == 200, write.text

    told = page.wait_for_selector('#fact-list li:text-is("MUG isOn TABLE")', timeout=WAIT_MS)
    inferred = page.wait_for_selector('#fact-list li:text-is("MUG isAt TABLE")', timeout=WAIT_MS)
    assert told is not None and inferred is not None
    assert told.get_attribute("class") == "fact differs"  # not in the robot's model
    assert inferred.get_attribute("class") == "fact inferred differs"

    httpx.post(
        f"{fig1.url}/models/PATRICK/statements", json={"remove": ["MUG isOn TABLE"]}, timeout=10
    )
    page.wait_for_selector('#fact-list li:text-is("MUG isAt TABLE")', state="detached")
    browsing.check_clean()


def test_the_filter_keeps_the_matching_facts(page: Page, browsing: Browsing, fig1: Server) -> None:
    open_view(page, fig1, "PATRICK")
    page.fill("#filter", "w_box isnextto")
    page.wait_for_selector('#fact-count:has-text("1 of ")', timeout=WAIT_MS)

    shown = page.eval_on_selector_all("#fact-list li", "els => els.map(e => e.textContent)")
    assert shown == ["W_BOX isNextTo GREY_BOX"]  # his false belief; the robot's differs
    assert "differs" in (page.get_attribute("#fact-list li", "class") or "").split()
    browsing.check_clean()


def test_thousands_of_facts_are_listed_by_the_rows_that_fit(page: Page, browsing: Browsing) -> None:
    with serving() as server:
        added = [f"THING_{i:04d} isOn TABLE" for i in range(3000)]
        write = httpx.post(
            f"{server.url}/models/myself/statements", json={"add": added}, timeout=30
        )
        assert write.status_code == 200, write.text
        state = httpx.get(f"{server.url}/models/myself/state", timeout=30).json()
        facts = sorted(state["asserted"] + state["inferred"])
        open_view(page, server, "myself")
        count = page.text_content("#fact-count") or ""
        rows = page.locator("#fact-list li").count()
        page.eval_on_selector("#fact-scroll", "el => { el.scrollTop = el.scrollHeight; }")
        last = page.wait_for_selector(f'#fact-list li:text-is("{facts[-1]}")', timeout=WAIT_MS)
        shown = page.eval_on_selector_all("#fact-list li", "els => els.map(e => e.textContent)")
        browsing.snapshot(page)

    assert len(facts) > 6000  # each THING is on the table and, inferred, at it
    assert count == f"{len(facts)} of {len(facts)} facts"
    assert 0 < rows < 100  # the rows that fit, not thousands
    assert last is not None and last.is_visible()
    assert shown == facts[-len(shown) :]  # the end of the list, in order
    browsing.check_clean()


def test_the_demo_s_dialogue_plan_and_steps_are_shown_beside_its_scene(
    page: Page, browsing: Browsing
) -> None:
    with demo_serving("paper-fig1") as demo:
        link = f"viewer: {demo.url}/viewer/ (while the demo runs)"
        open_view(page, demo, "PATRICK")
        page.wait_for_selector("#activity-list li[data-kind=step]", timeout=WAIT_MS)
        logged = httpx.get(f"{demo.url}/activity", timeout=10).json()["entries"]
        shown = page.eval_on_selector_all(
            "#activity-list li",
            "els => els.map(e => [e.dataset.kind, e.querySelector('.text').textContent])",
        )
        said = page.eval_on_selector_all(
            "#activity-list li[data-kind=said]", "els => els.map(e => e.textContent)"
        )
        browsing.snapshot(page)
        demo.process.send_signal(signal.SIGINT)  # Ctrl-C
        code = demo.process.wait(timeout=30)

    assert link in demo.lines  # its output links to the viewer
    assert shown == [[entry["kind"], entry["text"]] for entry in logged]
    assert {"said", "plan", "step", "story"} <= {kind for kind, _ in shown}
    assert "PATRICK → ROBOT: Where is the white box?" in said
    assert code == 0  # Ctrl-C ends the serving, and the run succeeded
    browsing.check_clean()


def test_an_unknown_model_is_named_with_the_models_there_are(
    page: Page, browsing: Browsing, fig1: Server
) -> None:
    open_view(page, fig1, "NOBODY")

    message = page.text_content("#messages [data-topic=model]") or ""
    assert 'There is no model "NOBODY"' in message
    assert "myself, BOB, PATRICK" in message  # (then any chains of agents)
    browsing.check_clean()


def test_without_the_geometry_worker_the_page_shows_facts_only(
    page: Page, browsing: Browsing
) -> None:
    with serving() as server:
        open_view(page, server, "myself")
        message = page.text_content("#messages [data-topic=geometry]") or ""
        browsing.snapshot(page)

    assert "no geometry worker" in message
    assert not page.is_visible("#view")
    assert page.locator("#fact-list li").count() > 0  # the robot's model's seed facts
    browsing.check_clean()


def test_a_lost_connection_is_said_and_the_page_reconnects(page: Page, browsing: Browsing) -> None:
    with serving() as first:
        open_view(page, first, "myself")
        port = int(first.url.rsplit(":", 1)[1])
    page.wait_for_selector("#messages [data-topic=connection]", timeout=WAIT_MS)
    assert "Lost the connection" in (page.text_content("#messages [data-topic=connection]") or "")

    with serving(port=port) as again:
        page.wait_for_selector("body[data-status=ready]", timeout=WAIT_MS)
        page.wait_for_selector("#messages [data-topic=connection]", state="detached")
        page.fill("#filter", "CUP")
        httpx.post(f"{again.url}/models/myself/statements", json={"add": ["CUP isOn TABLE"]})
        page.wait_for_selector('#fact-list li:text-is("CUP isOn TABLE")', timeout=WAIT_MS)
        browsing.snapshot(page)
    # the browser logs each refused reconnection as an error: those only
    browsing.errors = [e for e in browsing.errors if "WebSocket connection" not in e]
    browsing.check_clean()


def test_with_a_token_the_page_asks_once(page: Page, browsing: Browsing) -> None:
    with serving("--token", "s3cret") as server:
        page.goto(f"{server.url}/viewer/")
        page.wait_for_selector("#token-form:not([hidden])", timeout=WAIT_MS)
        page.fill("#token", "s3cret")
        page.click("#token-form button")
        page.wait_for_selector("body[data-status=ready]", timeout=WAIT_MS)
        page.reload()
        page.wait_for_selector("body[data-status=ready]", timeout=WAIT_MS)
        assert not page.is_visible("#token-form")  # not asked again
        browsing.snapshot(page)
    browsing.errors = [e for e in browsing.errors if REFUSED_401 not in e]
    browsing.check_clean()


def test_a_model_deleted_while_it_is_viewed_leaves_the_scene_drawn_without_an_error(
    page: Page, browsing: Browsing
) -> None:
    with serving("--scenario", "paper-fig1") as server:
        open_view(page, server, "PATRICK")
        assert httpx.delete(f"{server.url}/models/PATRICK", timeout=10).status_code == 200
        # a fact about a scene's object: the page fetches the world again
        added = httpx.post(
            f"{server.url}/models/myself/statements",
            json={"add": ['W_BOX rdfs:label "the white box"']},
            timeout=10,
        )
        assert added.status_code == 200, added.text
        # the world fetched after the deletion has no beliefs of PATRICK's
        page.wait_for_function(
            "() => { const w = window.oroViewer.state.world;"
            " return w && w.beliefs.myself && !('PATRICK' in w.beliefs)"
            " && w.objects.W_BOX !== undefined; }",
            timeout=WAIT_MS,
        )
        message = page.text_content("#messages [data-topic=model]") or ""
        browsing.snapshot(page)
    assert 'There is no model "PATRICK"' in message
    # the one fetch that met the deletion: Chromium logs its 404 itself
    assert sum(REFUSED_404 in e for e in browsing.errors) == 1
    browsing.errors = [e for e in browsing.errors if REFUSED_404 not in e]
    browsing.check_clean()
