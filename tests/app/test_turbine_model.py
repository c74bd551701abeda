"""Dashboard state for the default model, the aeroelastic NREL 5-MW turbine, without a browser:
schedule, labels, hidden aero-lag modes, steady loads, isotropic reference, sweeps along the
schedule, per-model sweep defaults, errors; result compaction."""
import numpy as np
import pytest

from app import plots, tables
from engine.core.units import RAD_S_PER_RPM as RPM
from app.jobs import steady_details
from app.state import AppState, compute_sweep
from app.sweep import MAX_HARMONIC
from engine.models.turbine.model import TurbineModel, default_schedule


@pytest.fixture(scope="module")
def turbine():
    s = AppState(autorun=False)
    s.request_point()
    return s


def test_default_is_the_turbine_on_its_schedule(turbine):
    s = turbine
    assert s.model == "turbine" and s.method == "coleman" and s.sweep_axis == "wind_speed"
    op = default_schedule().at(11.4)
    cur = s.current
    assert cur.rpm_scheduled and cur.pitch_scheduled  # rpm and pitch from the schedule (None in the model)
    assert s.engine_model().rpm is None and s.engine_model().pitch is None
    assert cur.rpm == pytest.approx(op.rpm, abs=1e-4) and cur.pitch == pytest.approx(op.pitch_deg, abs=1e-4)
    assert (s.sweep_min, s.sweep_max, s.sweep_points) == (4.0, 24.0, 11)
    assert s.point_error == ""
    # the same numbers and labels as the engine's model at the operating point (isotropic: no gravity,
    # no tilt)
    ref = TurbineModel.operating_point(11.4, gravity=False, tilt=False).modes("coleman")
    raw = s.point.result
    np.testing.assert_allclose(raw.frequencies_hz, ref.frequencies_hz, rtol=1e-9)
    assert [m.label for m in raw.modes] == [m.label for m in ref.modes]
    assert raw.isotropic and raw.exact


def test_turbine_labels_and_hidden_aero_lag(turbine):
    s = turbine
    labels = s.mode_labels
    for lab in ("1st tower FA", "1st tower SS", "1st flap BW", "1st edge FW", "drivetrain"):
        assert lab in labels
    assert not any(lab.startswith("aero lag") for lab in labels)
    lag = [m.label for m in s.point.result.modes if m.label.startswith("aero lag")]  # hidden, not dropped
    assert lag and len(set(lag)) == len(lag)  # each named by the structure it moves most
    n_visible = len(labels)
    s.show_hidden_modes = True
    assert set(lag) <= set(s.mode_labels) and len(s.mode_labels) > n_visible
    assert len(set(s.mode_labels)) == len(s.mode_labels)
    s.show_hidden_modes = False
    assert len(s.mode_labels) == n_visible
    # physics: flap modes highly damped by the aerodynamics, edge and tower SS lightly
    zeta = {m.label: m.damping_ratio for m in s.result.modes}
    assert zeta["1st flap BW"] > 0.3 and zeta["1st edge FW"] < 0.05 and zeta["1st tower SS"] < 0.05


def test_steady_state_details(turbine):
    d = turbine.details
    st = TurbineModel.operating_point(11.4, gravity=False, tilt=False).steady()
    assert d["aerodynamic thrust"] == f"{st.thrust / 1e3:.1f} kN"
    assert d["aerodynamic power"] == f"{st.power / 1e6:.3f} MW"
    assert d["operating point"].startswith("11.40 m/s")
    assert d["wind shear exponent"] == "0.00"
    assert "constant" in d["steady state"]


def test_wind_speed_follows_schedule_without_new_sweep():
    s = AppState(autorun=False, sweep_points=2, sweep_min=10.0, sweep_max=12.0)
    submitted = []
    real = s.runner.submit
    s.runner.submit = lambda kind, *a, **k: (submitted.append(kind), real(kind, *a, **k))
    s.current.wind_speed = 15.0
    op = default_schedule().at(15.0)
    assert s.current.rpm == pytest.approx(op.rpm, abs=1e-4) and s.current.pitch == pytest.approx(op.pitch_deg, abs=1e-4)
    # one point request (rpm and pitch shown with the wind speed, not three), and one sweep request
    assert submitted.count("point") == 1 and submitted.count("sweep") == 1
    s.current.wind_speed = 16.0  # along the schedule the sweep does not depend on the operating point
    assert submitted.count("point") == 2 and submitted.count("sweep") == 1
    assert s.point.wind_speed == pytest.approx(16.0) and s.position == pytest.approx(16.0)
    # by hand: the rotor speed and pitch controls are free, and a rotor-speed sweep depends on them
    s.current.rpm_scheduled = False
    s.current.rpm = 10.0
    assert s.result.rotor_speed == pytest.approx(10.0 * RPM)
    assert s.engine_model().rpm == 10.0 and s.engine_model().pitch is None


def test_invalid_values_give_engine_messages():
    s = AppState(autorun=False, settings=dict(rpm_scheduled=False, rpm=0.0))
    s.request_point()
    assert "Invalid input" in s.point_error and "rpm > 0" in s.point_error
    s2 = AppState(autorun=False, settings=dict(wind_speed=1.0))
    s2.request_point()
    assert "unknown operating point" in s2.point_error and "[3, 28]" in s2.point_error


def test_shear_gives_isotropic_reference_and_notes():
    s = AppState(autorun=False, method="coleman", settings=dict(shear_exponent=0.2))
    s.request_point()
    assert not s.result.isotropic and not s.result.exact
    assert "approximation" in s.approximation_note
    assert "wind shear exponent" in s.anisotropy_note
    ref = s.reference
    assert ref is not None and ref.isotropic
    # the reference is the same operating point without the shear
    iso = TurbineModel.operating_point(11.4, gravity=False, tilt=False).modes("coleman")
    np.testing.assert_allclose([m.frequency_hz for m in s.point.reference.modes], iso.frequencies_hz, rtol=1e-9)
    df = tables.mode_table(s.result, s.reference, s.reference_matches())
    d_f = df["Δ frequency vs isotropic (Hz)"].to_numpy()
    assert np.isfinite(d_f).sum() >= len(df) - 1 and 0 < np.nanmax(np.abs(d_f)) < 0.05
    s.current.param.update(gravity=True, ice_mass=100.0)
    assert s.anisotropy_causes() == ["wind shear exponent", "ice mass on blade 1", "gravity"]


def test_sweep_along_schedule_and_rays():
    s = AppState(autorun=False)
    out = compute_sweep(s.engine_model(), "coleman", "wind_speed", 6.0, 16.0, 3)
    assert out.error == "", out.error
    cr = out.campbell
    assert cr.parameter == "wind_speed" and list(cr.values) == [6.0, 11.0, 16.0]
    rpm = [default_schedule().at(v).rpm for v in cr.values]
    np.testing.assert_allclose(cr.rotor_speeds / RPM, rpm, rtol=1e-9)
    assert "1st tower FA" in cr.labels
    data = plots.campbell_data(cr, None, None, position=11.0)
    # nP versus wind speed: n times the scheduled rotor speed of each point
    np.testing.assert_allclose(data["rays"]["ys"][1], 3 * np.array(rpm) / 60.0)
    np.testing.assert_allclose(data["rays"]["xs"][1], cr.values)
    assert data["marker"] == 11.0 and "wind speed" in data["x_title"]
    csv = tables.campbell_frame(cr)
    assert "wind speed (m/s)" in csv.columns
    # versus rotor speed at the fixed wind speed and pitch: straight rays from the origin
    out = compute_sweep(s.engine_model(), "coleman", "rotor_speed", 8.0, 12.0, 2)
    assert out.error == "" and out.campbell.parameter == "rotor_speed"
    np.testing.assert_allclose(out.campbell.rotor_speeds / RPM, [8.0, 12.0])
    data = plots.campbell_data(out.campbell, None, None)
    assert data["rays"]["xs"][0][0] == 0.0 and "rotor speed" in data["x_title"]


def test_model_change_applies_sweep_defaults_unless_given():
    s = AppState(autorun=False)
    s.runner.submit = lambda *a, **k: None  # no computation needed
    s.model = "flapwise"
    sweep = ("method", "sweep_axis", "sweep_min", "sweep_max", "sweep_points")
    assert tuple(getattr(s, k) for k in sweep) == ("floquet", "rotor_speed", 1.0, 30.0, 25)
    s.model = "turbine"
    assert tuple(getattr(s, k) for k in sweep) == ("coleman", "wind_speed", 4.0, 24.0, 11)
    s.sweep_axis = "rotor_speed"
    assert (s.sweep_min, s.sweep_max, s.sweep_points) == (4.0, 14.0, 11)
    # a shared URL gives model and sweep together: its values win
    s.param.update(model="flapwise", sweep_min=5.0, method="hill")
    assert (s.sweep_min, s.sweep_max, s.method) == (5.0, 14.0, "hill")
    # a method the model does not offer falls back to the model's default
    s.method = "mbc-average"
    assert s.method == "floquet"


def test_anisotropy_selects_an_exact_method_unless_chosen():
    s = AppState(autorun=False)
    s.runner.submit = lambda *a, **k: None  # the method only
    assert s.method == "coleman"  # isotropic: Coleman is exact (and fast)
    s.current.shear_exponent = 0.2
    assert s.method == "floquet"
    s.current.shear_exponent = 0.0
    assert s.method == "coleman"
    s.current.ice_mass = 200.0  # any anisotropy the engine knows of
    assert s.method == "floquet"
    s.method = "coleman"  # the user's choice is kept
    s.current.shear_exponent = 0.1
    assert s.method == "coleman"
    # the structure-only form likewise (a new model: the user's choice is forgotten)
    s.model = "turbine-structure"
    assert s.method == "coleman"
    s.current.gravity = True
    assert s.method == "floquet"
    # a shared link naming the method keeps it
    t = AppState(autorun=False, method="coleman", settings=dict(shear_exponent=0.2))
    assert t.method == "coleman"


def test_compact_result_keeps_the_shown_harmonics():
    m = TurbineModel.operating_point(11.4, gravity=False, tilt=False, aero=False)
    from engine.methods.registry import analyze
    full = analyze(m.system(), method="floquet", n_steps=256)
    small = full.compact(MAX_HARMONIC)
    assert max(np.abs(full.modes[0].harmonics)) > MAX_HARMONIC
    for a, b in zip(full.modes, small.modes):
        assert np.abs(b.harmonics).max() <= max(MAX_HARMONIC, abs(a.harmonic_index))
        k = np.flatnonzero(np.isin(a.harmonics, b.harmonics))
        np.testing.assert_array_equal(a.physical_spectrum[k], b.physical_spectrum)
        assert b.eigenvalue == a.eigenvalue and b.label == a.label
        np.testing.assert_array_equal(a.mean_shape(), b.mean_shape())


def test_details_name_the_inflow_of_the_shown_result():
    """The shown operating state says which wind shear its result is for (the result lags the
    slider while the next one computes)."""
    d = steady_details(TurbineModel.operating_point(11.4, gravity=False, tilt=False, shear_exponent=0.25))
    assert d["wind shear exponent"] == "0.25"
    assert d["operating point"].startswith("11.40 m/s")
    assert "periodic" in d["steady state"]
