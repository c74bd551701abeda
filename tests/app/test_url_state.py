"""The views' settings in the page URL (app/url_sync.py) without a browser: a Panel Location
synchronised as the served page does. The frequency-response (``fr_``), identification (``id_``)
and stability-map (``map_``) keys come from the state classes' own declarations; a link's values
go into the states and back into the same address; a value a setting refuses leaves it as it was
and gives a message naming the key, the value and why; loading a lesson restores every setting of
its view and starts the view's own computation, whose result is then compared with the lesson's
values through the engine."""
import urllib.parse

import pytest
from panel.io.location import Location
from panel.util import parse_query

from app.lessons_state import VIEW_STATES, VIEW_URL_KEYS, LessonsState, lesson_query, view_settings
from app.map_state import MapState
from app.response_state import ResponseState
from app.runners import SyncRunner
from app.state import AppState
from app.sysid_state import SysIdState
from app.url_sync import sync_settings, sync_url, url_keys, url_notes
from engine.lessons import lesson
from recording_runner import RecordingRunner


def _page(search="", runner=None):
    """The served page's synchronisation: page and model settings, the lessons' keys, then the
    three views' states (as their tabs are opened)."""
    runner = runner or RecordingRunner()
    loc = Location(search=search)
    app = AppState(runner=runner, autorun=False)
    sync_url(loc, app)
    lessons = LessonsState(app, runner=runner, location=loc)
    sync_settings(loc, lessons)
    views = {"response": ResponseState(app), "identification": SysIdState(runner=runner), "map": MapState(app)}
    for name, state in views.items():
        sync_settings(loc, state, VIEW_URL_KEYS[name])
        lessons.register_view(name, state)
    return loc, app, lessons, views


def _keys(loc, prefix) -> dict:
    return {k: v for k, v in parse_query(loc.search).items() if k.startswith(prefix)}


def test_view_keys_come_from_the_state_classes_declarations():
    assert VIEW_URL_KEYS == {"response": {n: "fr_" + n for n in ResponseState.SETTINGS},
                             "identification": {n: "id_" + n for n in SysIdState.SETTINGS},
                             "map": {n: "map_" + n for n in MapState.SETTINGS}}
    assert set(ResponseState.SETTINGS) == {"input", "output_coordinates", "f_min", "f_max", "n_points", "n_harmonics"}
    assert {"x_axis", "x_points", "y_min", "colour"} <= set(MapState.SETTINGS)
    for cls in VIEW_STATES.values():
        # every setting is a user setting of the class (not a result), and every user setting is one
        # (the map's "mode shown" is a choice among the tracks of a computed map)
        settings = {n for n in cls.param if n != "name" and (cls.param[n].precedence or 0) >= 0} - {"mode"}
        assert set(cls.SETTINGS) == settings - {"app_state"}, cls.__name__
    assert url_keys(AppState) == {n: n for n in AppState.SETTINGS}


# a link with every view key off its default: flapwise rotor, tilt input, three outputs, 7 harmonics
LINK = {"model": "flapwise",
        "fr_input": "theta_1", "fr_output_coordinates": '["tilt", "yaw", "theta_1"]', "fr_f_min": "0.3",
        "fr_f_max": "1.7", "fr_n_points": "321", "fr_n_harmonics": "7",
        "id_case": "softening", "id_excitation_scale": "1.5", "id_noise_percent": "2.5", "id_seed": "7",
        "id_method": "pfa", "id_rank": "6", "id_record_revolutions": "12.5", "id_window_revolutions": "2.0",
        "id_rotor_speed": "1.3",
        "map_x_axis": "blade_stiffness_factors_1", "map_x_min": "0.9", "map_x_max": "1.1", "map_x_points": "5",
        "map_y_axis": "rotor_speed", "map_y_min": "2.0", "map_y_max": "20.0", "map_y_points": "3",
        "map_colour": "frequency"}


def test_a_link_goes_into_the_states_and_back_into_the_same_address():
    search = "?" + urllib.parse.urlencode(LINK)
    loc, app, lessons, views = _page(search)
    r, sysid, smap = views["response"], views["identification"], views["map"]
    assert (r.input, r.output_coordinates, r.f_min, r.f_max, r.n_points, r.n_harmonics) == (
        "theta_1", ["tilt", "yaw", "theta_1"], 0.3, 1.7, 321, 7)
    assert (sysid.case, sysid.excitation_scale, sysid.noise_percent, sysid.seed, sysid.method, sysid.rank,
            sysid.record_revolutions, sysid.window_revolutions, sysid.rotor_speed) == (
        "softening", 1.5, 2.5, 7, "pfa", 6, 12.5, 2.0, 1.3)
    assert (smap.x_axis, smap.x_min, smap.x_max, smap.x_points, smap.y_axis, smap.y_min, smap.y_max,
            smap.y_points, smap.colour) == ("blade_stiffness_factors_1", 0.9, 1.1, 5, "rotor_speed", 2.0, 20.0, 3,
                                            "frequency")
    want = parse_query(search)
    for prefix in ("fr_", "id_", "map_"):
        assert _keys(loc, prefix) == {k: v for k, v in want.items() if k.startswith(prefix)}, prefix
    assert url_notes(loc).message == ""
    # and a setting moved on the page goes into the address
    r.n_harmonics = None
    assert parse_query(loc.search)["fr_n_harmonics"] == "null"        # None, as Panel writes it
    smap.y_points = 4
    assert parse_query(loc.search)["map_y_points"] == 4


@pytest.mark.parametrize("key, value, kept, reason", [
    ("fr_n_points", "0", 1500, "at least 1"),
    ("fr_f_max", "abc", 2.3, "abc"),
    ("id_case", "hurricane", "linear", "hurricane"),
    ("id_rank", "99", 8, "at most 40"),
    ("map_x_axis", "tip_speed", "rotor_speed", "tip_speed"),
    ("map_y_points", "1000", 4, "at most 25"),
])
def test_a_value_the_setting_refuses_gives_a_message_and_the_rest_applies(key, value, kept, reason):
    view = {"fr": "response", "id": "identification", "map": "map"}[key.split("_")[0]]
    other = {"response": ("fr_f_min", "0.4", "f_min", 0.4), "identification": ("id_seed", "3", "seed", 3),
             "map": ("map_x_points", "7", "x_points", 7)}[view]
    link = {"model": "flapwise", key: value, other[0]: other[1]}
    loc, app, lessons, views = _page("?" + urllib.parse.urlencode(link))
    state = views[view]
    name = key[len(state.URL_PREFIX):]
    assert getattr(state, name) == kept
    assert getattr(state, other[2]) == other[3]                       # the link's other values are applied
    message = url_notes(loc).message
    assert f"{key}={value}" in message and reason in message, message
    assert f"stays {kept}" in message, message
    assert parse_query(loc.search)[key] == kept                       # the address shows the kept value


def test_an_unknown_lesson_or_model_value_gives_a_message():
    loc, app, lessons, views = _page("?model=windmill&lesson=nope&rotor_speed_rpm=12")
    message = url_notes(loc).message
    assert "model=windmill" in message and "lesson=nope" in message
    assert lessons.lesson is None and app.model == AppState.param.model.default


def test_loading_the_response_lesson_restores_every_response_setting():
    x = lesson("anisotropic-frequency-response")
    loc, app, lessons, views = _page("?model=flapwise")
    r = views["response"]
    r.param.update(input="theta_1", output_coordinates=["yaw"], f_min=0.5, f_max=1.0, n_points=99, n_harmonics=3)
    lessons.load(x.id)
    want = view_settings(x, full=True)
    assert want["n_harmonics"] is None
    assert {n: getattr(r, n) for n in ResponseState.SETTINGS} == want
    query = parse_query("?" + urllib.parse.urlencode(lesson_query(x, full=True)))
    assert {k: v for k, v in parse_query(loc.search).items() if k.startswith("fr_")} == \
        {k: v for k, v in query.items() if k.startswith("fr_")}
    # the controls are free afterwards
    r.f_max = 2.0
    assert parse_query(loc.search)["fr_f_max"] == 2.0 and lessons.lesson == x.id


def test_loading_a_lesson_of_a_view_computed_on_request_starts_its_run():
    runner = RecordingRunner()
    loc, app, lessons, views = _page("", runner)
    lessons.load("stability-map")
    assert "map" in runner.kinds() and views["map"].running
    lessons.load("edgewise-identification")
    assert "sysid" in runner.kinds() and views["identification"].running
    lessons.load("anisotropic-frequency-response")
    assert "response" in runner.kinds() and views["response"].running
    n = len(runner.jobs)
    lessons.load("isotropic-flapwise")                                  # computes by itself: no view run
    assert [k for k in runner.kinds()[n:] if k in ("map", "sysid", "response")] == []
    # cancelling the map run: no comparison, and the card says why
    lessons.load("stability-map")
    views["map"].cancel()
    assert lessons.view_status == "failed" and "no result" in lessons.view_outcome.error


def test_a_link_with_run_starts_its_lessons_view_once_its_tab_exists():
    x = lesson("edgewise-damping-trend")
    runner = RecordingRunner()
    loc = Location(search="?" + urllib.parse.urlencode(lesson_query(x)))
    app = AppState(runner=runner, autorun=False)
    sync_url(loc, app)
    lessons = LessonsState(app, runner=runner, location=loc)
    sync_settings(loc, lessons)
    assert lessons.run and not lessons.start_link_run()                # its tab is not built yet
    sysid = SysIdState(runner=runner)
    sync_settings(loc, sysid)
    assert lessons.register_view("identification", sysid)
    assert runner.kinds()[-1] == "sysid" and sysid.case == "damping+"
    # the same link without run: nothing starts
    plain = {k: v for k, v in lesson_query(x).items() if k != "run"}
    runner2 = RecordingRunner()
    loc2 = Location(search="?" + urllib.parse.urlencode(plain))
    app2 = AppState(runner=runner2, autorun=False)
    sync_url(loc2, app2)
    lessons2 = LessonsState(app2, runner=runner2, location=loc2)
    sync_settings(loc2, lessons2)
    assert not lessons2.start_link_run()
    assert not lessons2.register_view("identification", SysIdState(runner=runner2))
    assert "sysid" not in runner2.kinds()


def test_the_identification_lessons_comparison_is_the_engines_for_the_tabs_own_run(lesson_checks):
    """The view's run (SysIdJob, as the Run button) and then its comparison, computed for real."""
    x = lesson("edgewise-identification")
    runner = SyncRunner()
    loc, app, lessons, views = _page("", runner)
    lessons.load(x.id)
    sysid = views["identification"]
    assert sysid.study is not None and not sysid.running
    assert lessons.view_status == "done", lessons.view_outcome
    got = {v.expected.key: v for v in lessons.view_outcome.check.values}
    want = lesson_checks[x.id]                                          # computed apart, through the engine
    for v in want.values:
        assert got[v.expected.key].computed == pytest.approx(v.computed, rel=1e-9, abs=1e-12), v.expected.key
        assert got[v.expected.key].passed


def test_the_card_above_the_view_shows_the_comparison_of_its_run_and_marks_moved_settings(lesson_checks):
    from app.lessons_view import LessonCard
    x = lesson("anisotropic-frequency-response")
    loc, app, lessons, views = _page("", SyncRunner())
    r = views["response"]
    card = LessonCard(lessons, "response", r)
    other = LessonCard(lessons, "map", views["map"])
    assert not card.box.visible
    lessons.load(x.id)
    assert card.box.visible and not other.box.visible
    assert "3 of 3 within" in card.status.object
    frame = card.table.object
    for row, v in zip(frame.itertuples(index=False), lesson_checks[x.id].values):
        assert float(row.computed.split(" ")[0]) == pytest.approx(v.computed, rel=1e-5), v.expected.key
        assert row.within == "yes"
    r.f_max = 2.0                                    # the user moves a setting of the tab
    assert "settings moved since" in card.status.object
    lessons.load(x.id)
    assert "moved" not in card.status.object and r.f_max == 2.3


def test_changes_made_together_reach_the_address_in_one_write_once_settled():
    """The served page's address is written at most once per SETTLE_S: the changes made meanwhile go in
    that write, in order (the last value stays); a new synchronisation (a model switch) writes at
    once, and a change of the model left behind is not written; a link opened while a change
    waits is applied over it."""
    from app.url_sync import SETTLE_S, apply_query, write_when_settled

    scheduled, searches = [], []
    loc = Location(search="?model=flapwise")
    write_when_settled(loc, lambda write, s: scheduled.append((write, s)))
    app = AppState(runner=RecordingRunner(), autorun=False)
    sync_url(loc, app)
    assert parse_query(loc.search)["rotor_speed_rpm"] == app.current.rotor_speed_rpm  # synchronised at once
    while scheduled:  # (the event loop's turn: the link's values applied to the settings)
        scheduled.pop()[0]()
    loc.param.watch(lambda e: searches.append(e.new), "search")
    for rpm in (10.0, 11.0, 10.5):
        app.current.rotor_speed_rpm = rpm
    app.method = "hill"
    assert searches == [] and [s for _, s in scheduled] == [SETTLE_S]   # one write, not yet made
    scheduled.pop()[0]()
    assert len(searches) == 1
    assert {k: parse_query(loc.search)[k] for k in ("rotor_speed_rpm", "method")} == {"rotor_speed_rpm": 10.5,
                                                                                     "method": "hill"}
    app.current.rotor_speed_rpm = 9.0                  # waits ...
    app.model = "turbine"                              # ... and its model leaves the address at once
    query = parse_query(loc.search)
    assert query["model"] == "turbine" and "rotor_speed_rpm" not in query and "wind_speed" in query
    while scheduled:
        scheduled.pop()[0]()
    assert "rotor_speed_rpm" not in parse_query(loc.search)
    app.current.wind_speed = 12.0                      # waits; then a link is opened (a lesson's load)
    apply_query(loc, {**parse_query(loc.search), "wind_speed": "9.0"})
    while scheduled:
        scheduled.pop()[0]()
    assert app.current.wind_speed == 9.0 and parse_query(loc.search)["wind_speed"] == 9.0


def test_a_location_written_once_settled_is_freed_with_its_page():
    import gc
    import weakref

    from app.url_sync import write_when_settled

    loc = Location(search="?model=flapwise")
    write_when_settled(loc, lambda write, s: None)
    app = AppState(runner=RecordingRunner(), autorun=False)
    sync_url(loc, app)
    app.current.rotor_speed_rpm = 10.0                 # a write waits
    freed = weakref.ref(loc)
    del loc, app
    gc.collect()
    assert freed() is None
