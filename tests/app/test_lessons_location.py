"""Loading a lesson through the page's URL synchronisation without a browser: a Panel Location
synchronised as the served page does (app/url_sync.py, and the lesson and view keys), then every
lesson loaded after another, in both orders: the page ends with exactly the lesson's engine model,
method, view settings and URL, whatever was loaded before (the models share setting names, so a
model switch must not carry the previous lesson's values into the new model)."""
import urllib.parse

import pytest
from panel.io.location import Location
from panel.util import parse_query

from app.lessons_state import LessonsState, lesson_query, settings_match, view_settings
from app.map_state import MapState
from app.response_state import ResponseState
from app.state import AppState
from app.sysid_state import SysIdState
from app.url_sync import sync_settings, sync_url
from engine.lessons import LESSONS, lesson
from recording_runner import RecordingRunner


def _page(search=""):
    loc = Location(search=search)
    app = AppState(runner=RecordingRunner(), autorun=False)
    sync_url(loc, app)
    page = LessonsState(app, runner=RecordingRunner(), location=loc)
    loc.sync(page, {n: n for n in LessonsState.SETTINGS})
    return loc, app, page


def _url_misses(loc, x) -> dict:
    """Keys of the lesson's query the address does not hold, compared as the page reads them
    (Panel's parse_query: numbers, JSON or Python-literal lists, booleans)."""
    have = parse_query(loc.search)
    out = {}
    for k, v in parse_query("?" + urllib.parse.urlencode(lesson_query(x))).items():
        got = have.get(k, "<missing>")
        same = got == v or (isinstance(got, str) and isinstance(v, str) and got.lower() == v.lower())
        if not same and isinstance(got, (int, float)) and isinstance(v, (int, float)):
            same = abs(got - v) <= 1e-9 * max(1.0, abs(v))
        if not same:
            out[k] = (got, v)
    return out


@pytest.mark.parametrize("order", ["forward", "backward"])
def test_every_lesson_after_another_sets_exactly_its_settings(order):
    loc, app, page = _page()
    sysid, smap, response = SysIdState(runner=RecordingRunner()), MapState(app), ResponseState(app)
    states = {"identification": sysid, "map": smap, "response": response}
    for name, state in states.items():
        sync_settings(loc, state)
        page.register_view(name, state)
    lessons = list(LESSONS) if order == "forward" else list(reversed(LESSONS))
    for x in lessons:
        # the user moves every setting of the lesson's view first: the lesson sets them all back
        if x.view == "response":
            response.param.update(f_min=0.5, f_max=1.0, n_points=99, n_harmonics=3, output_coordinates=["yaw"])
        if x.view == "identification":
            sysid.param.update(noise_percent=5.0, seed=3, rank=6, record_revolutions=10.0)
        if x.view == "map":
            smap.param.update(x_points=3, y_min=0.95, colour="frequency")
        page.load(x.id)
        if x.view in states:
            state = states[x.view]
            assert {n: getattr(state, n) for n in state.SETTINGS} == view_settings(x, full=True), x.id
        assert settings_match(app, x) == {}, x.id
        assert app.engine_model().parameter_values() == x.engine_model().parameter_values(), x.id
        assert _url_misses(loc, x) == {}, x.id
        assert (page.view, page.lesson) == (x.view, x.id)
        if x.view == "identification":
            assert sysid.case == lesson_query(x)["id_case"] and sysid.window_revolutions == 1.0
        if x.view == "map":
            assert (smap.x_axis, smap.y_axis, smap.x_points, smap.y_points) == (
                "rotor_speed", "blade_stiffness_factors_1", 6, 5)
            assert (smap.x_min, smap.x_max) == pytest.approx((1.0, 30.0))


def test_a_lessons_link_opened_fresh_gives_the_same_page_as_loading_it():
    for lid in ("edgewise-identification", "nrel5mw-standstill", "iced-blade", "anisotropic-mode-shapes"):
        x = lesson(lid)
        query = lesson_query(x)
        loc, app, page = _page("?" + urllib.parse.urlencode(query))
        assert settings_match(app, x) == {}, lid
        assert app.method == x.method and app.method_chosen
        assert app.engine_model().parameter_values() == x.engine_model().parameter_values(), lid
        assert (page.view, page.lesson) == (x.view, x.id)


def test_a_link_with_an_unknown_lesson_or_view_opens_the_page_anyway():
    loc, app, page = _page("?view=%3Cscript%3E&lesson=nope&model=flapwise")
    assert page.lesson is None and page.view is None
    assert app.model == "flapwise"
    page.lesson = "iced-blade"          # the page keeps working
    assert "lesson=iced-blade" in loc.search
