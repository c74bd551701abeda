"""The Lessons tab in headless Chromium (Playwright, TESTING.md): every lesson shows its narrative and
its comparison table, loading it sets the page's URL and controls to the lesson's settings and opens
its view, the controls stay free, and a lesson's link opens the lesson. The compared values are
checked by computing them through the engine here (not by reading the page's text back); the page's
computed column must show the same numbers. Screenshots to tests/artifacts/.

Every lesson is chosen in one page, one after another (narrative, comparison table, link); the
button that loads a lesson into the page is pressed for one lesson of each view and of each page
model family (:data:`LOADED`): that every lesson's settings reach the URL and the controls is
checked for all lessons, in both orders, without a browser (tests/app/test_lessons_location.py,
tests/app/test_lessons_state.py)."""
import math
import urllib.parse
from pathlib import Path

import pytest

from app.lessons_state import VIEW_TITLES, app_model_key, lesson_link, lesson_query
from app.sysid_state import CASES
from browser_helpers import visible_table_modes, wait_until
from engine.lessons import LESSONS, lesson

pytestmark = pytest.mark.browser

ARTIFACTS = Path(__file__).resolve().parents[1] / "artifacts"

# the page's Tabs model: title of the active tab; set the active tab by title
JS_ACTIVE_TAB = """() => { for (const d of Bokeh.documents) for (const m of d.all_models)
  if (m.tabs && m.tabs.length >= 5 && m.active !== undefined) return m.tabs[m.active].title; return null; }"""


def _loaded() -> frozenset:
    """Lessons loaded into the page by the button: the first lesson of each view, and the first of
    each page model (app.lessons_state.app_model_key: flapwise, edgewise, the turbine structure,
    the aeroelastic NREL 5-MW and IEA 15-MW turbines)."""
    out, views, models = set(), set(), set()
    for x in LESSONS:
        family = app_model_key(x)
        if x.view not in views or family not in models:
            out.add(x.id)
        views.add(x.view)
        models.add(family)
    return frozenset(out)


LOADED = _loaded()


@pytest.fixture(scope="module")
def checks(lesson_checks):
    """Every lesson's compared values, computed through the engine once per run (tests/conftest.py)."""
    return lesson_checks


def _query(page) -> dict:
    return dict(urllib.parse.parse_qsl(urllib.parse.urlparse(page.url).query))


def _same(got: str, want: str) -> bool:
    if got == want:
        return True
    try:
        a, b = float(got), float(want)
    except (TypeError, ValueError):
        return got.lower() == want.lower()
    return math.isclose(a, b, rel_tol=1e-6, abs_tol=1e-9)


def _url_has(page, query: dict):
    """Keys of ``query`` the page URL does not hold (empty when it holds all)."""
    have = _query(page)
    return {k: (have.get(k), v) for k, v in query.items() if k not in have or not _same(have[k], v)}


def _table_rows(page) -> list:
    rows = page.locator("table.dataframe:not(.lesson-view) tbody tr")   # (not the card above a loaded view)
    return [rows.nth(i).inner_text() for i in range(rows.count())]


def _open(chromium, url):
    context = chromium.new_context(viewport={"width": 1600, "height": 1300})
    page = context.new_page()
    errors = []
    page.on("pageerror", lambda exc: errors.append(str(exc)))
    page.goto(url)
    return context, page, errors


def _shown_selects(page) -> list:
    """The option shown by every visible drop-down of the page."""
    out = []
    selects = page.locator("select")
    for i in range(selects.count()):
        s = selects.nth(i)
        if s.is_visible():
            out.append(s.evaluate("s => s.selectedIndex >= 0 ? s.options[s.selectedIndex].text : null"))
    return out


def _choose(page, title: str):
    """Choose lesson ``title`` in the visible lesson drop-down, as a user does (a tab shown again is
    rendered anew; the earlier renderings stay in the document, hidden)."""
    selects = page.locator("select").filter(has=page.locator("option", has_text=title))
    visible = wait_until(page, lambda: [selects.nth(i) for i in range(selects.count()) if selects.nth(i).is_visible()],
                         30)
    visible[0].select_option(label=title)


def _assert_view(page, x):
    """The lesson's view is open and shows the lesson's settings in its controls."""
    wait_until(page, lambda: page.evaluate(JS_ACTIVE_TAB) == VIEW_TITLES[x.view], 30)
    if x.view == "modes":
        wait_until(page, lambda: page.get_by_text("Modes at the operating point").first.is_visible(), 60)
        if x.selected_mode:
            # the mode selector shows the lesson's mode once the point is computed (the Modal
            # analysis tab is built when the lesson opens it, while the new model's results arrive:
            # app.page_order.in_order keeps the page's messages in order, so the new table is shown)
            wait_until(page, lambda: x.selected_mode in _shown_selects(page), 90)
            wait_until(page, lambda: x.selected_mode in visible_table_modes(page), 30)   # and the mode table
    if x.view == "identification":
        case = lesson_query(x)["id_case"]
        wait_until(page, lambda: CASES[case].title in _shown_selects(page), 60)
        assert page.get_by_text("System identification from simulated signals").first.is_visible()
    if x.view == "map":
        wait_until(page, lambda: page.get_by_role("button", name="Compute map").first.is_visible(), 60)
    if x.view == "response":
        wait_until(page, lambda: page.get_by_text("1st FW flap - 2P").first.is_visible(), 90)


def test_every_lesson_shows_narrative_and_table_and_loads_its_settings(chromium, app_url, checks):
    ARTIFACTS.mkdir(exist_ok=True)
    context, page, errors = _open(chromium, app_url + "?view=lessons")
    try:
        wait_until(page, lambda: page.get_by_text("Each lesson loads a scenario", exact=False).count() > 0, 60)
        for x in LESSONS:
            check = checks[x.id]
            # the engine's values lie within the lesson's stated tolerance of the published value
            for v in check.values:
                assert v.passed, (x.id, v.expected.key, v.computed, v.reference)
            _choose(page, x.title)
            if x is not LESSONS[0]:   # (the first is shown when the page opens)
                wait_until(page, lambda: _query(page).get("lesson") == x.id, 30)
            wait_until(page, lambda: page.get_by_role("heading", name=x.title).first.is_visible(), 30)
            wait_until(page, lambda: page.get_by_text(x.question[:60], exact=False).first.is_visible(), 30)
            wait_until(page, lambda: page.get_by_text(x.notice[:60], exact=False).first.is_visible(), 30)
            # the comparison table: one row per value, computed by the engine in a worker
            try:
                wait_until(page, lambda: len(_table_rows(page)) == len(x.expected)
                           and all(r.rstrip().split("\t")[5:6] == ["yes"] for r in _table_rows(page)), 120)
            except AssertionError:
                page.screenshot(path=str(ARTIFACTS / f"lesson_table_{x.id}.png"), full_page=True)
                raise AssertionError(f"lesson {x.id}: the table shows {_table_rows(page)}, page errors {errors}")
            rows = _table_rows(page)
            for row, v in zip(rows, check.values):
                cells = row.split("\t")
                assert cells[0] == v.expected.name
                shown = cells[2].split(" ")[0]
                # (round-off values, e.g. a share of 1e-31, differ between processes below 1e-20)
                assert (shown == f"{v.computed:.6g}"
                        or math.isclose(float(shown), v.computed, rel_tol=0, abs_tol=1e-20)), (x.id, cells, v.computed)
            link = lesson_link(x)
            assert page.locator(f"a[href='{link}']").count() > 0
            if x.id not in LOADED:
                continue
            page.get_by_role("button", name="Load this lesson into the page").click()
            # the page's URL holds every setting of the lesson, and its view is open
            wait_until(page, lambda: _url_has(page, lesson_query(x)) == {}, 30)
            try:
                _assert_view(page, x)
            except AssertionError:
                page.screenshot(path=str(ARTIFACTS / f"lesson_{x.id}.png"), full_page=True)
                raise
            if x.id in ("anisotropic-frequency-response", "edgewise-damping-trend"):
                page.screenshot(path=str(ARTIFACTS / f"lesson_{x.id}.png"))
            page.locator(".bk-tab", has_text="Lessons").first.click()
            wait_until(page, lambda: page.get_by_role("button", name="Load this lesson into the page")
                       .first.is_visible(), 30)
    finally:
        context.close()
    assert errors == [], errors


def test_lesson_links_open_the_lesson_and_controls_stay_free(chromium, app_url):
    x = lesson("isotropic-flapwise")
    context, page, errors = _open(chromium, app_url + lesson_link(x))
    try:
        _assert_view(page, x)
        assert _url_has(page, lesson_query(x)) == {}
        # a control moves after the lesson: the rotor speed slider, one arrow key step
        before = float(_query(page)["rotor_speed_rpm"])
        handle = page.locator(".noUi-handle").first
        handle.focus()
        handle.press("ArrowRight")
        wait_until(page, lambda: float(_query(page)["rotor_speed_rpm"]) > before, 20)
        assert _query(page)["lesson"] == x.id      # the lesson stays shown on the Lessons page
        # the identification lesson's link opens its tab with its nonlinear case
        y = lesson("edgewise-damping-trend")
        page.goto(app_url + lesson_link(y))
        _assert_view(page, y)
        assert _url_has(page, lesson_query(y)) == {}
        page.screenshot(path=str(ARTIFACTS / "lesson_link.png"), full_page=True)
    finally:
        context.close()
    assert errors == [], errors
