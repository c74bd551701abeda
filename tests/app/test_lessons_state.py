"""The Lessons page's state without a server: a lesson's query names only page and model
settings, loading it gives the page exactly the lesson's engine model, method, mode and view,
the controls stay free afterwards, and the comparison comes from the engine through a runner job."""
import urllib.parse

import pytest

from app.lessons_state import (PAGE_VIEWS, VIEW_URL_KEYS, LessonJob, LessonsState, app_model_key, clear_cache,
                               lesson_link, lesson_query, model_settings, settings_match)
from app.lessons_view import LessonsView, comparison_frame
from app.models import MODELS
from app.state import AppState
from engine.lessons import LESSONS, check_lesson, lesson
from recording_runner import RecordingRunner

IDS = [x.id for x in LESSONS]


def test_page_models_of_the_lessons():
    keys = {x.id: app_model_key(x) for x in LESSONS}
    assert keys["isotropic-flapwise"] == "flapwise" and keys["edgewise-identification"] == "edgewise"
    assert keys["nrel5mw-standstill"] == "turbine-structure"      # aero=False
    assert keys["nrel5mw-extreme-shear"] == "turbine" and keys["iea15mw-campbell"] == "turbine-iea15mw"


@pytest.mark.parametrize("lesson_id", IDS)
def test_query_names_page_and_model_settings_only(lesson_id):
    x = lesson(lesson_id)
    entry = MODELS[app_model_key(x)]
    allowed = set(AppState.SETTINGS) | set(entry.settings_class.setting_names()) | set(LessonsState.SETTINGS)
    if x.view in VIEW_URL_KEYS:
        allowed |= set(VIEW_URL_KEYS[x.view].values())
    full = lesson_query(x, full=True)
    assert set(full) <= allowed
    assert set(entry.settings_class.setting_names()) <= set(full)
    short = lesson_query(x)
    assert short.items() <= full.items()
    assert short["view"] == x.view and short["lesson"] == x.id and short["method"] == x.method
    link = lesson_link(x)
    assert link.startswith("?") and dict(urllib.parse.parse_qsl(link[1:])) == short


@pytest.mark.parametrize("lesson_id", IDS)
def test_loading_sets_the_lessons_engine_model_and_leaves_controls_free(lesson_id):
    x = lesson(lesson_id)
    app = AppState(runner=RecordingRunner(), autorun=False)
    page = LessonsState(app, runner=RecordingRunner())
    page.load(lesson_id)
    assert page.view == x.view and page.lesson == x.id and page.loaded == x.id
    assert settings_match(app, x) == {}
    assert app.model == app_model_key(x) and app.method == x.method
    assert app.selected_mode == x.selected_mode or not x.selected_mode
    # the page computes exactly the lesson's engine model
    assert app.engine_model().parameter_values() == x.engine_model().parameter_values()
    for k, v in x.display.items():
        assert getattr(app, k) == v
    # every control is free afterwards: a change sticks and the page's model follows it
    cur = app.current
    name = next(n for n in cur.setting_names() if isinstance(getattr(cur, n), float) and n in model_settings(x, True)
                and not n.endswith("_scheduled") and cur.param[n].bounds is not None)
    lo, hi = cur.param[name].bounds
    new = lo + 0.5 * (hi - lo) if getattr(cur, name) != lo + 0.5 * (hi - lo) else lo + 0.25 * (hi - lo)
    setattr(cur, name, new)
    assert getattr(cur, name) == new
    assert app.engine_model().parameter_values() != x.engine_model().parameter_values()
    app.method = "hill"
    assert app.method == "hill"
    page.view = "lessons"
    assert page.view == "lessons"


def test_loading_after_other_changes_gives_the_same_page():
    """A full query: settings changed before (another model, display) do not leak into the lesson."""
    x = lesson("anisotropic-mode-shapes")
    app = AppState(runner=RecordingRunner(), autorun=False, model="edgewise", max_harmonic=12)
    app.models["flapwise"].param.update(rotor_speed_rpm=25.0, c_b=3e5)
    page = LessonsState(app, runner=RecordingRunner())
    page.load(x.id)
    assert app.max_harmonic == AppState.param.max_harmonic.default
    assert app.models["flapwise"].c_b == 1e5
    assert app.engine_model().parameter_values() == x.engine_model().parameter_values()


def test_choosing_a_lesson_submits_its_comparison_job():
    runner = RecordingRunner()
    page = LessonsState(None, runner=runner)
    assert runner.jobs == []
    page.lesson = "nrel5mw-standstill"
    (kind, job, on_done), = runner.jobs
    assert kind == "lesson" and job == LessonJob("nrel5mw-standstill") and page.running
    clear_cache()
    assert job.cached() is None
    outcome = job()
    assert outcome.error == "" and outcome.check.passed
    job.store(outcome)
    assert job.cached() is outcome
    on_done(outcome)
    assert page.outcome is outcome and not page.running
    # the same numbers as the engine's own check
    ref = check_lesson(lesson("nrel5mw-standstill"))
    assert [v.computed for v in outcome.check.values] == [v.computed for v in ref.values]


def test_comparison_table_before_and_after_the_computation():
    x = lesson("nrel5mw-standstill")
    before = comparison_frame(x)
    assert list(before["published / reference"]) == ["0.324 Hz", "0.312 Hz", "0.6664 Hz", "1.0793 Hz", "1.9337 Hz"]
    assert set(before["computed"]) == {"…"}
    after = comparison_frame(x, check_lesson(x))
    assert set(after["within"]) == {"yes"}
    assert after["computed"][0].endswith(" Hz") and after["difference"][0].endswith("%)")
    assert after["source"][0].startswith("published: Jonkman")
    shear = comparison_frame(lesson("iced-blade"))
    assert shear["published / reference"][0].startswith("≥")


def test_view_shows_narrative_and_table_and_loads(monkeypatch):
    app = AppState(runner=RecordingRunner(), autorun=False)
    from app.runners import SyncRunner
    page = LessonsState(app, runner=SyncRunner())
    view = LessonsView(page)
    assert page.lesson == IDS[0] and page.outcome.check.passed
    assert "Coleman and Floquet agree" in view.title.object
    assert view.table.object.shape[0] == len(LESSONS[0].expected)
    view.choice.value = "iced-blade"
    assert page.lesson == "iced-blade" and "iced blade" in view.title.object
    assert "lesson=iced-blade" in view.link.object
    view.load_button.clicks += 1
    assert page.loaded == "iced-blade" and app.model == "turbine" and app.current.ice_mass == 500.0
    assert "Loaded into the page" in view.loaded_note.object
    assert set(PAGE_VIEWS) == {"modes", "response", "identification", "map", "lessons"}


def test_view_settings_of_the_identification_and_map_lessons():
    from app.lessons_state import VIEW_URL_KEYS, view_settings
    from app.map_state import MapState
    from app.sysid_state import SysIdState
    assert view_settings(lesson("edgewise-damping-trend"))["case"] == "damping+"
    assert view_settings(lesson("edgewise-stiffness-trend"))["case"] == "stiffening"
    assert view_settings(lesson("edgewise-identification"))["case"] == "linear"
    m = view_settings(lesson("stability-map"))
    assert m["x_axis"] == "rotor_speed" and m["x_min"] == pytest.approx(1.0) and m["x_max"] == pytest.approx(30.0)
    assert m["y_points"] == 5
    q = lesson_query(lesson("stability-map"))
    assert q["map_y_points"] == "5" and q["map_x_axis"] == "rotor_speed"
    assert VIEW_URL_KEYS["identification"] == {n: "id_" + n for n in SysIdState.SETTINGS}
    # loading without a location sets the registered view states too
    app = AppState(runner=RecordingRunner(), autorun=False)
    page = LessonsState(app, runner=RecordingRunner())
    sysid, smap = SysIdState(runner=RecordingRunner()), MapState(app)
    page.view_states.update(identification=sysid, map=smap)
    page.load("edgewise-damping-trend")
    assert sysid.case == "damping+" and sysid.method == "pfa-cpp" and sysid.window_revolutions == 1.0
    page.load("stability-map")
    assert app.model == "flapwise"
    assert (smap.x_axis, smap.y_axis, smap.y_points) == ("rotor_speed", "blade_stiffness_factors_1", 5)
    assert (smap.x_min, smap.x_max, smap.y_min, smap.y_max) == pytest.approx((1.0, 30.0, 0.9, 1.1))
