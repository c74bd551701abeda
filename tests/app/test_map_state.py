"""The stability-map view without a server: its state computes the engine's map (the same numbers),
fills in row by row, cancels, refuses bad settings with a message, and a click moves the page's
operating point to the grid point; the heat map shows the engine's least-damped damping."""
import pickle

import holoviews as hv
import numpy as np
import pytest

from app.map_jobs import MapCancel, MapJob, compute_map
from app.map_plots import heat_map, map_grid
from app.map_state import LEAST_DAMPED, MapState, axis_choices, settings_update
from app.state import AppState
from engine.core.units import RAD_S_PER_RPM
from engine.models import FlapwiseModel
from engine.models.turbine.model import TurbineModel
from engine.sweep.runner import SweepCancelled
from engine.sweep.stability_map import MapAxis, stability_map

hv.extension("bokeh")


@pytest.fixture
def flap():
    app = AppState(model="flapwise", autorun=False, settings={"blade_stiffness_factors_2": 0.95,
                                                             "blade_stiffness_factors_3": 0.95})
    state = MapState(app)
    state.param.update(x_axis="rotor_speed", x_min=6.0, x_max=24.0, x_points=4,
                       y_axis="blade_stiffness_factors_1", y_min=0.9, y_max=1.1, y_points=3)
    return app, state


def test_axes_offered_for_the_models():
    turbine = axis_choices(TurbineModel)
    assert turbine["Wind speed (m/s)"] == "wind_speed" and turbine["Rotor speed (rpm)"] == "rotor_speed"
    assert turbine["Ice mass on blade 1 (kg)"] == "ice_mass"
    assert turbine["Blade stiffness factors, blade 2"] == "blade_stiffness_factors_2"
    assert "rpm" not in turbine.values()  # the rotor speed once
    flap = axis_choices(FlapwiseModel)
    assert list(flap.values()) == ["rotor_speed", "blade_stiffness_factors_1", "blade_stiffness_factors_2",
                                   "blade_stiffness_factors_3"]  # no model constants
    structure = axis_choices(TurbineModel, {"aero": False}, TurbineModel(aero=False, rpm=12.0, pitch=0.0))
    assert "wind_speed" not in structure.values() and "shear_exponent" not in structure.values()
    assert "ice_mass" in structure.values() and "pitch" in structure.values()
    from engine.models import EdgewiseModel
    edge = list(axis_choices(EdgewiseModel).values())  # one operating axis: the constants too
    assert edge[0] == "rotor_speed" and len(edge) >= 2


def test_defaults_follow_the_model():
    app = AppState(model="turbine", autorun=False)
    state = MapState(app)
    assert (state.x_axis, state.x_min, state.x_max) == ("wind_speed", 4.0, 24.0)
    assert state.y_axis == "shear_exponent" and (state.y_min, state.y_max) == (0.0, 0.1)
    app.model = "flapwise"
    assert state.x_axis == "rotor_speed" and state.y_axis == "blade_stiffness_factors_1"
    assert (state.y_min, state.y_max) == pytest.approx((0.9, 1.1))


def test_the_map_equals_the_engine_map(flap):
    app, state = flap
    partial = []
    state.PARTIAL_INTERVAL = 0.0
    state._partial_receiver = (lambda original: lambda request: (
        lambda diagram: (partial.append(diagram()), original(request)(diagram))))(state._partial_receiver)
    state.compute()
    assert state.error == "" and not state.running and state.progress == 1.0
    m = state.map
    ref = stability_map(FlapwiseModel(blade_stiffness_factors=(1.0, 0.95, 0.95)),
                        MapAxis("rotor_speed", np.linspace(6, 24, 4) * RAD_S_PER_RPM),
                        MapAxis("blade_stiffness_factors_1", np.linspace(0.9, 1.1, 3)))
    assert m.labels == ref.labels
    np.testing.assert_array_equal(m.eigenvalues, ref.eigenvalues)
    np.testing.assert_allclose(state.x_values(), [6, 12, 18, 24], rtol=1e-13)
    # filled in row by row: the first two rows arrived before the whole map
    assert [p.map.shape for p in partial] == [(1, 4), (2, 4)]
    np.testing.assert_array_equal(partial[1].map.least_damped.damping_ratio, ref.least_damped.damping_ratio[:2])
    assert state.mode_choices()[0] == LEAST_DAMPED and set(state.mode_choices()[1:]) == set(ref.labels)


def test_heat_map_shows_the_least_damped_damping(flap):
    app, state = flap
    state.compute()
    m = state.map
    grid = map_grid(m, None, state.x_values(), state.y_values(), "x", "y", "t")
    np.testing.assert_array_equal(grid.zeta_pct, 100 * m.least_damped.damping_ratio)
    fig = hv.render(heat_map(grid))
    points = next(r.data_source.data for r in fig.renderers if "zeta_pct" in r.data_source.data)
    np.testing.assert_array_equal(points["zeta_pct"], 100 * m.least_damped.damping_ratio.ravel())
    image = next(r.data_source.data for r in fig.renderers if "image" in r.data_source.data)
    np.testing.assert_array_equal(image["image"][0], 100 * m.least_damped.damping_ratio)  # Bokeh: row 0 at the bottom
    assert any(type(r.glyph).__name__ == "MultiLine" for r in fig.renderers)  # contour lines
    # one track
    t = m.labels.index("1st BW flap")
    grid = map_grid(m, t, state.x_values(), state.y_values(), "x", "y", "t")
    np.testing.assert_array_equal(grid.zeta_pct, 100 * m.damping_ratio[t])
    # a partial map: the rows not computed yet are blank
    grid = map_grid(state.outcome.map, None, state.x_values(), np.linspace(0.9, 1.1, 5), "x", "y", "t")
    assert np.isnan(grid.zeta_pct[3:]).all() and np.isfinite(grid.zeta_pct[:3]).all()
    hv.render(heat_map(grid))


def test_click_sets_the_operating_point(flap):
    app, state = flap
    state.compute()
    assert state.set_operating_point(13.0, 1.07) == (12.0, 1.1)  # the nearest grid point
    cur = app.current
    assert cur.rotor_speed_rpm == 12.0 and cur.blade_stiffness_factors_1 == 1.1
    model = app.engine_model()
    assert model.rotor_speed == pytest.approx(12 * RAD_S_PER_RPM) and model.blade_stiffness_factors == (1.1, 0.95, 0.95)


def test_turbine_settings_along_the_schedule():
    app = AppState(model="turbine", autorun=False, settings={"rpm_scheduled": False, "rpm": 9.0})
    cur = app.current
    assert settings_update(cur, "rotor_speed", 10.0) == {"rpm_scheduled": False, "rpm": 10.0}
    assert settings_update(cur, "ice_mass", 200.0) == {"ice_mass": 200.0}
    assert settings_update(cur, "pitch_offsets_2", 1.0) == {"pitch_offsets_2": 1.0}
    outcome = compute_map(app.engine_model(), "coleman", ("wind_speed", 8.0, 14.0, 2), ("ice_mass", 0.0, 100.0, 2))
    assert outcome.error == "" and outcome.map.shape == (2, 2)
    # the map follows the schedule (rpm unset) although the page had fixed the rpm
    np.testing.assert_allclose(outcome.map.rotor_speeds[0], np.array([9.1311, 12.1]) * RAD_S_PER_RPM, rtol=1e-12)
    state = MapState(app)
    state.outcome = outcome
    state.set_operating_point(14.0, 100.0)
    assert cur.rpm_scheduled and cur.pitch_scheduled and cur.wind_speed == 14.0 and cur.ice_mass == 100.0


def test_bad_settings_give_a_message(flap):
    app, state = flap
    state.y_axis = "rotor_speed"
    state.compute()
    assert state.error == "Invalid input: the map axes must differ, got 'rotor-speed' twice" and not state.running
    state.param.update(y_axis="blade_stiffness_factors_1", x_points=40, y_points=25)
    state.compute()
    assert state.error == "Invalid input: a map has at most 400 points (x count times y count), got 40 x 25 = 1000"
    state.param.update(x_points=4, y_points=3, y_min=-1.0)
    state.compute()
    assert "blade_stiffness_factors[1] must be > 0" in state.error and state.map is None
    state.param.update(y_min=0.9, x_min=0.0)
    state.compute()
    assert "needs a turning rotor" in state.error
    state.param.update(x_min=6.0)
    state.compute()
    assert state.error == "" and state.map is not None  # the session keeps working


def test_jobs_pickle_and_cancel():
    job = MapJob(FlapwiseModel(), "floquet", ("rotor_speed", 6.0, 24.0, 3), ("blade_stiffness_factors_1", 0.9, 1.1, 2))
    again = pickle.loads(pickle.dumps(job))
    assert again == job
    assert MapCancel()().cancelled
    out = job(should_stop=lambda: True)
    assert out.cancelled and out.map is None
    with pytest.raises(SweepCancelled):
        raise SweepCancelled("superseded")


def test_view_without_a_server(flap):
    from app.map_view import MapView
    app, _ = flap
    view = MapView(app)
    s = view.state
    assert view.x_select.value == "rotor_speed" and view.cancel_button.disabled
    s.param.update(x_min=6.0, x_max=24.0, x_points=3, y_min=0.9, y_max=1.1, y_points=2)
    view.compute_button.clicks += 1
    assert isinstance(view.plot.object, hv.Overlay) and "Map of 6 points" in view.status.object
    assert view.mode_select.options[0] == LEAST_DAMPED and len(view.mode_select.options) == 6
    view.mode_select.value = "1st BW flap"
    assert s.mode == "1st BW flap"
    t = s.map.labels.index("1st BW flap")
    shown = view.plot.object.get(0).dimension_values(2, flat=False)  # the image, rows along y upwards
    np.testing.assert_array_equal(shown, 100 * s.map.damping_ratio[t])
    view._on_tap(x=23.0, y=0.95)
    assert "Operating point set to Rotor speed (rpm) = 24" in view.point_note.object
    assert app.current.rotor_speed_rpm == 24.0 and app.current.blade_stiffness_factors_1 == 0.9
    s.x_points = 40
    s.y_points = 20
    view.compute_button.clicks += 1
    assert view.alert.visible and "at most 400 points" in view.alert.object


def test_colour_shows_the_damping_or_the_frequency(flap):
    """The colour (and the contours and title) follow the choice; the image shows the engine's
    damping ratio in percent or its frequency in Hz of the mode shown."""
    from app.map_state import FREQUENCY_COLOUR
    from app.map_view import MapView
    app, _ = flap
    view = MapView(app)
    s = view.state
    s.param.update(x_min=6.0, x_max=24.0, x_points=3, y_min=0.9, y_max=1.1, y_points=2)
    view.compute_button.clicks += 1
    assert list(view.colour_select.options) == ["damping ratio", "frequency"] and s.colour == "damping ratio"
    view.mode_select.value = "1st FW flap"
    t = s.map.labels.index("1st FW flap")
    image = view.plot.object.get(0)
    np.testing.assert_array_equal(image.dimension_values(2, flat=False), 100 * s.map.damping_ratio[t])
    assert image.vdims[0].name == "zeta_pct" and view.plot.object.opts["title"].startswith("Damping of 1st FW flap")
    view.colour_select.value = FREQUENCY_COLOUR
    assert s.colour == FREQUENCY_COLOUR
    image = view.plot.object.get(0)
    np.testing.assert_array_equal(image.dimension_values(2, flat=False), s.map.frequency_hz[t])
    assert image.vdims[0].name == "frequency_hz"
    assert view.plot.object.opts["title"].startswith("Frequency of 1st FW flap")
    fig = hv.render(view.plot.object)
    bokeh_image = next(r.data_source.data for r in fig.renderers if "image" in r.data_source.data)
    np.testing.assert_array_equal(bokeh_image["image"][0], s.map.frequency_hz[t])
    # the least-damped mode's frequency
    view.mode_select.value = LEAST_DAMPED
    np.testing.assert_array_equal(view.plot.object.get(0).dimension_values(2, flat=False),
                                  s.map.least_damped.frequency_hz)


def test_range_labels_carry_the_engine_axis_unit(flap):
    """The range inputs name the unit of the engine's axis (rpm on the page for the rotor speed;
    a dimensionless stiffness factor has none)."""
    from app.map_view import MapView
    app, _ = flap
    view = MapView(app)
    s = view.state
    assert (s.unit("rotor_speed"), s.unit("blade_stiffness_factors_1")) == ("rpm", "-")
    assert [w.name for w in view.range_widgets[:2]] == ["from (rpm)", "to (rpm)"]
    assert [w.name for w in view.range_widgets[3:5]] == ["from", "to"]
