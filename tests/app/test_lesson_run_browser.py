"""Loading a lesson in headless Chromium (TESTING.md): a frequency-response setting the user changed
is restored by the response lesson, and the identification lesson computes its tab without Run
being pressed and shows the comparison of that result with the lesson's values. Each computed
value the page shows is checked against the value computed here through the engine (not read
back from the page). One page, one server (the session's ``app_url``)."""
import urllib.parse

import pytest
from panel.util import parse_query

from app.lessons_state import VIEW_TITLES, view_settings
from browser_helpers import wait_until
from engine.lessons import lesson

pytestmark = pytest.mark.browser

JS_ACTIVE_TAB = """() => { for (const d of Bokeh.documents) for (const m of d.all_models)
  if (m.tabs && m.tabs.length >= 5 && m.active !== undefined) return m.tabs[m.active].title; return null; }"""


def _query(page) -> dict:
    return parse_query("?" + urllib.parse.urlparse(page.url).query)


def _visible(locator) -> list:
    return [locator.nth(i) for i in range(locator.count()) if locator.nth(i).is_visible()]


def _number_input(page, label: str):
    """The visible number box labelled ``label``."""
    groups = page.locator(".bk-input-group", has=page.locator("label", has_text=label))
    return _visible(groups.locator("input"))[0]


def _load(page, title: str):
    """Open the Lessons tab, choose lesson ``title`` and load it, as a user does."""
    page.locator(".bk-tab", has_text="Lessons").first.click()
    selects = page.locator("select").filter(has=page.locator("option", has_text=title))
    wait_until(page, lambda: _visible(selects), 30)[0].select_option(label=title)
    wait_until(page, lambda: page.get_by_role("heading", name=title).first.is_visible(), 30)
    page.get_by_role("button", name="Load this lesson into the page").first.click()


def _card_rows(page) -> list:
    """Cells of the visible comparison table above the loaded view."""
    rows = _visible(page.locator("table.lesson-view tbody tr"))
    return [r.inner_text().split("\t") for r in rows]


def _assert_card_is_the_engines(page, x, check):
    """The card above the view shows one row per value of the lesson, each within its tolerance,
    with the value the engine computes for the lesson's settings (``check``)."""
    assert check.passed
    rows = wait_until(page, lambda: (lambda r: r if len(r) == len(x.expected) and all(c[5] == "yes" for c in r)
                                     else None)(_card_rows(page)), 240)
    for cells, v in zip(rows, check.values):
        assert cells[0] == v.expected.name
        shown = float(cells[2].split(" ")[0])
        assert shown == pytest.approx(v.computed, rel=1e-5, abs=1e-12), (x.id, cells, v.computed)


def test_loading_lessons_restores_the_response_settings_and_runs_the_identification(browser_page, app_url,
                                                                                   lesson_checks):
    response = lesson("anisotropic-frequency-response")
    ident = lesson("edgewise-identification")
    with browser_page(app_url + "?model=flapwise&view=response", "lesson_run",
                      ready=lambda p: p.get_by_text("Frequency response (harmonic").first.is_visible()) as (page, _):
        # the user moves the upper frequency of the response tab
        box = wait_until(page, lambda: _number_input(page, "To (Hz)"), 30)
        box.fill("1.5")
        box.press("Enter")
        wait_until(page, lambda: _query(page).get("fr_f_max") == 1.5, 30)

        # the response lesson sets it back, with every other setting of that tab
        _load(page, response.title)
        wait_until(page, lambda: page.evaluate(JS_ACTIVE_TAB) == VIEW_TITLES["response"], 30)
        want = view_settings(response, full=True)
        wait_until(page, lambda: _query(page).get("fr_f_max") == want["f_max"], 30)
        query = _query(page)
        assert (query["fr_input"], query["fr_f_min"], query["fr_n_points"], query["fr_n_harmonics"]) == (
            want["input"], want["f_min"], want["n_points"], "null")
        assert query["fr_output_coordinates"] == want["output_coordinates"]
        wait_until(page, lambda: float(_number_input(page, "To (Hz)").input_value()) == want["f_max"], 30)
        _assert_card_is_the_engines(page, response, lesson_checks[response.id])

        # the identification lesson runs its tab at once and compares the result
        _load(page, ident.title)
        wait_until(page, lambda: page.evaluate(JS_ACTIVE_TAB) == VIEW_TITLES["identification"], 30)
        assert _query(page)["run"] is True and _query(page)["id_case"] == "linear"
        _assert_card_is_the_engines(page, ident, lesson_checks[ident.id])
        # it was the tab's own run: its result table is there, and Run was never pressed
        assert page.get_by_text("Identified modes", exact=False).first.is_visible()
