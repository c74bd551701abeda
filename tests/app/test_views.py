"""The dashboard's layout without a server: generated controls per model (relevance, schedule
toggles, constants card), refreshes on state changes, the model switch."""
import panel as pn
import pytest

from app.state import AppState
from app.views import Dashboard, shown


@pytest.fixture(scope="module")
def flapwise():
    s = AppState(model="flapwise", sweep_points=4, settings={"rotor_speed_rpm": 12.0})
    return s, Dashboard(s)


def test_setting_change_refreshes_table_and_marker(flapwise):
    s, d = flapwise
    f0 = d.mode_table.value["frequency (Hz)"].iloc[0]
    s.current.rotor_speed_rpm = 20.0
    assert d.campbell_fig.marker.location == pytest.approx(20.0)
    assert d.mode_table.value["frequency (Hz)"].iloc[0] == pytest.approx(s.result.modes[0].frequency_hz, abs=1e-5)
    assert d.mode_table.value["frequency (Hz)"].iloc[0] != f0
    s.current.rotor_speed_rpm = 12.0


def test_constants_in_a_collapsed_card(flapwise):
    s, d = flapwise
    controls = d.model_controls["flapwise"]
    cards = [o for o in controls.layout.objects if isinstance(o, pn.Card)]
    assert len(cards) == 1 and cards[0].collapsed and cards[0].title == "Model constants"
    assert isinstance(controls.widgets["G_b"], pn.widgets.FloatInput)
    assert isinstance(controls.widgets["rotor_speed_rpm"], pn.widgets.FloatSlider)
    # the page shows the current model's controls only
    assert d.controls_box.objects == [controls.layout]


def test_turbine_controls_relevance_and_schedule():
    s = AppState(autorun=False)
    s.runner.submit = lambda *a, **k: None  # the layout only
    d = Dashboard(s)
    c = d.model_controls["turbine"]
    assert d.controls_box.objects == [c.layout]
    assert c.widgets["rpm"].disabled and c.widgets["pitch"].disabled  # from the schedule
    s.current.rpm_scheduled = False
    assert not c.widgets["rpm"].disabled and c.widgets["pitch"].disabled
    assert c.rows["shear_exponent"].visible
    s.current.aero = False  # without aerodynamics the inflow parameters mean nothing
    assert not c.rows["shear_exponent"].visible and not c.rows["tilt"].visible
    assert c.rows["ice_mass"].visible and c.rows["wind_speed"].visible  # the schedule's pitch needs it
    s.current.pitch_scheduled = False  # structure only, rpm and pitch by hand: no wind speed
    assert not c.rows["wind_speed"].visible
    s.current.aero = True
    assert c.rows["wind_speed"].visible and c.rows["shear_exponent"].visible
    # pitch offsets are controls of the page
    assert {"pitch_offsets_1", "pitch_offsets_2", "pitch_offsets_3"} <= set(c.widgets)
    assert set(d.model_controls) == {"turbine"}  # the other models' controls are built when first shown
    s.model = "turbine-structure"
    assert set(d.model_controls) == {"turbine", "turbine-structure"}
    assert d.controls_box.objects == [d.model_controls["turbine-structure"].layout]
    assert "aero" not in d.model_controls["turbine-structure"].widgets
    s.model = "turbine"  # back: the same widgets, still showing the settings changed above
    assert d.controls_box.objects == [c.layout] and not c.widgets["rpm"].disabled


def test_point_progress_in_the_progress_bar_and_status_text(flapwise):
    s, d = flapwise
    s.point_running = True
    s._apply_point_progress(0.6)
    assert shown(d.point_progress) and d.point_progress.value == 60
    assert "Operating point computing" in d.status.object
    s.point_running = False
    assert not shown(d.point_progress)
    assert "Operating point computing" not in d.status.object


def test_a_discarded_session_leaves_nothing_behind():
    """Nothing outside a session refers to its state or page (no class-level watchers, registries
    or caches holding them): once discarded, both are garbage-collected, so the server's memory
    does not grow with the number of sessions it has served."""
    import gc
    import weakref
    refs = []
    for k in range(3):
        s = AppState(model="flapwise", settings={"rotor_speed_rpm": 5.0 + k})
        d = Dashboard(s)
        d.__panel__()
        refs.append((weakref.ref(s), weakref.ref(d)))
        del s, d
    gc.collect()
    assert all(a() is None and b() is None for a, b in refs)
