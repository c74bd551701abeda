"""Dashboard logic without a browser: AppState, plot data, tables, animation frames, runner."""
import sys
import threading
import time

import numpy as np
import pytest

from app import plots, tables
from app.animation import coordinate_kind, mode_frames
from app.models import MODELS
from engine.core.units import RAD_S_PER_RPM as RPM
from app.state import AppState, ThreadRunner, clear_caches, compute_point, compute_sweep
from engine.methods.registry import analyze
from engine.models import FlapwiseModel


@pytest.fixture(scope="module")
def state():
    return AppState(model="flapwise", sweep_points=8)


def test_state_modules_do_not_import_panel():
    # app.state, app.models, app.plots, app.tables and app.animation are GUI-free
    import subprocess
    code = ("import sys, app.state, app.plots, app.tables, app.animation; "
            "print(any(m in sys.modules for m in ('panel', 'holoviews')))")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "False"


def test_point_matches_engine(state):
    # the state's result equals a direct engine call at the same rotor speed
    ref = analyze(FlapwiseModel(rotor_speed=state.current.rotor_speed_rpm * RPM).system(), method="floquet")
    np.testing.assert_allclose(state.result.frequencies_hz, ref.frequencies_hz, rtol=1e-12)
    assert state.point_error == ""
    assert state.selected_mode == state.result.modes[0].label


def test_rotor_speed_changes_numbers():
    s = AppState(model="flapwise", sweep_points=5)
    f_before = s.result.frequencies_hz.copy()
    s.current.rotor_speed_rpm = 20.0
    assert s.result.rotor_speed == pytest.approx(20.0 * RPM)
    assert not np.allclose(s.result.frequencies_hz, f_before)
    # marker of the Campbell data follows the operating point; the sweep is not recomputed
    data = plots.campbell_data(s.campbell, s.campbell_reference, s.result, s.selected_index)
    assert data["marker"] == pytest.approx(20.0)
    assert data["points"]["x"] == [pytest.approx(20.0)] * len(s.result.modes)


def test_anisotropy_gives_reference_and_deltas():
    s = AppState(model="flapwise", sweep_points=5)
    assert s.reference is None and s.campbell_reference is None
    s.current.param.update(blade_stiffness_factors_1=1.1, blade_stiffness_factors_2=0.95,
                           blade_stiffness_factors_3=0.95)
    assert not s.result.isotropic
    assert s.reference is not None and s.reference.isotropic
    assert s.campbell_reference is not None
    df = tables.mode_table(s.result, s.reference, s.reference_matches())
    d_f = df["Δ frequency vs isotropic (Hz)"].to_numpy()
    # anisotropy shifts the whirling flap modes (classic case: BW down by about 2 mHz at 12 rpm)
    assert np.nanmax(np.abs(d_f)) > 1e-3
    assert np.isfinite(d_f).all()
    # the reference is the engine's: the mean-stiffness rotor, every factor 1.0 here
    assert s.engine_model().isotropic_reference().blade_stiffness_factors == pytest.approx((1.0, 1.0, 1.0))
    assert "blade stiffness factors" in s.anisotropy_note


def test_coleman_approximation_note():
    s = AppState(model="flapwise", sweep_points=4, method="coleman")
    assert s.approximation_note == ""  # isotropic: Coleman is exact
    s.current.blade_stiffness_factors_1 = 1.2
    assert s.method == "coleman"  # chosen by the user: kept with anisotropy
    assert "approximation" in s.approximation_note
    s.method = "floquet"
    assert s.approximation_note == ""


def test_error_is_reported_and_app_recovers():
    s = AppState(model="flapwise", sweep_points=4)
    good = s.result
    s.current.rotor_speed_rpm = 0.0  # floquet needs a rotor period
    assert "rotor_speed must be > 0" in s.point_error
    assert s.result is good  # the last valid result stays
    s.current.rotor_speed_rpm = 10.0
    assert s.point_error == ""
    assert s.result.rotor_speed == pytest.approx(10.0 * RPM)


def test_sweep_error_message():
    s = AppState(model="flapwise", sweep_points=4)
    s.sweep_min = 40.0  # above sweep_max
    assert "sweep range" in s.sweep_error


def test_edgewise_model_and_controls():
    s = AppState(model="edgewise", sweep_points=4)
    # the rotor speed (rpm) and the non-dimensional constants of the model declaration
    names = s.current.setting_names()
    assert names[0] == "rotor_speed_rpm" and {"k_b", "c_t", "S_b"} <= set(names)
    assert s.result.model == "edgewise"
    labels = [m.label for m in s.result.modes]
    assert any("edge" in lab for lab in labels) and any("tower" in lab for lab in labels)
    # non-dimensional model: frequencies proportional to the rotor speed
    f1 = s.result.frequencies_hz.copy()
    s.current.rotor_speed_rpm = 2 * s.current.rotor_speed_rpm
    np.testing.assert_allclose(s.result.frequencies_hz, 2 * f1, rtol=1e-8)


def test_select_mode_and_track(state):
    state.select_mode(2)
    assert state.selected_index == 2
    t = state.campbell.labels.index(state.result.modes[4].label)
    state.select_track(t)
    assert state.selected_index == 4
    # clicking near a track in the Campbell diagram finds it
    cr = state.campbell
    s_mid = len(cr.values) // 2
    x = cr.rotor_speeds[s_mid] / RPM
    assert plots.nearest_track(cr, cr.frequency_hz, x, cr.frequency_hz[1, s_mid] + 1e-3) == 1


def test_damping_data_measures(state):
    d = plots.damping_data(state.campbell, None, state.result, 0, "damping ratio")
    ld = plots.damping_data(state.campbell, None, state.result, 0, "log decrement")
    m = state.result.modes[0]
    assert d["selected"]["y"][0] == pytest.approx(100 * m.damping_ratio)
    assert ld["selected"]["y"][0] == pytest.approx(m.log_decrement)
    # log decrement ~ 2 pi zeta for light damping
    assert ld["selected"]["y"][0] == pytest.approx(2 * np.pi * m.damping_ratio, rel=1e-3)
    assert d["unstable"]["x"] == []  # the reference model is stable


def test_unstable_points_flagged(state):
    from dataclasses import replace
    eig = state.campbell.eigenvalues.copy()
    eig[1] = -eig[1].real + 1j * eig[1].imag  # make track 1 unstable (sigma > 0)
    d = plots.damping_data(replace(state.campbell, eigenvalues=eig), None, None)
    assert len(d["unstable"]["x"]) == len(state.campbell.values)
    assert set(d["unstable"]["mode"]) == {state.campbell.labels[1]} and max(d["unstable"]["y"]) < 0


def test_spectrum_data_anisotropic():
    s = AppState(model="flapwise", sweep_points=4, settings={"blade_stiffness_factors_1": 1.1,
                                                             "blade_stiffness_factors_2": 0.95,
                                                             "blade_stiffness_factors_3": 0.95})
    sp = plots.spectrum_data(s.result, 0, "multi-blade", "harmonic j", 6)
    rows = sp["rows"]
    # amplitudes relative to the largest of the mode over both coordinate sets (the engine's spectrum)
    physical = plots.spectrum_data(s.result, 0, "physical", "harmonic j", 6)["rows"]
    assert max(rows["amplitude"] + physical["amplitude"]) == pytest.approx(1.0)
    # anisotropy spreads the multi-blade mode shape over several harmonics
    assert len(set(rows["j"])) >= 3
    sp_f = plots.spectrum_data(s.result, 0, "multi-blade", "response frequency", 6)
    m = s.result.modes[0]
    for x, j in zip(sp_f["rows"]["x"], sp_f["rows"]["j"]):
        assert x == pytest.approx((m.eigenvalue.imag + j * s.result.rotor_speed) / (2 * np.pi))


def test_whirl_table_of_isotropic_bw_mode(state):
    # an isotropic BW flap mode: in the rotating frame the blades see j = +1 (omega + Omega), BW
    idx = [m.label for m in state.result.modes].index("1st BW flap")
    wt = tables.whirl_table(state.result, state.point.system, idx, 3)
    row = wt[wt["j"] == 1].iloc[0]
    assert row["flap whirl"] == "BW"
    # isotropic rotor: the blades carry only j = +-1 (BW part at +1, its FW part at -1); no collective
    # (j = 0) and no higher harmonics
    # (j = 0) and no higher harmonics: the table lists only the harmonics with motion
    assert set(wt["j"]) <= {-1, 1} and 1 in set(wt["j"])
    assert set(wt[wt["j"] == -1]["flap whirl"]) <= {"FW"}


def test_campbell_csv_roundtrip(state):
    import io
    import pandas as pd
    df = pd.read_csv(io.StringIO(tables.campbell_csv(state.campbell)))
    assert len(df) == len(state.campbell.labels) * len(state.campbell.values)
    t0 = df[df["track"] == 0]
    np.testing.assert_allclose(t0["frequency (Hz)"], state.campbell.frequency_hz[0], rtol=1e-9)
    mt = pd.read_csv(io.StringIO(tables.mode_table(state.result).to_csv(index=False)))
    np.testing.assert_allclose(mt["frequency (Hz)"], state.result.frequencies_hz, rtol=1e-9)


def test_animation_frames(state):
    fr = mode_frames(state.result, 0, state.point.system, MODELS["flapwise"].geometry, n_frames=60)
    assert fr.rest_front_x.shape == (60, sum(fr.segments))
    # the rotor turns: blade-1 azimuth advances by Omega t
    np.testing.assert_allclose(fr.psi_deg[1] - fr.psi_deg[0], np.degrees(state.result.rotor_speed * fr.time_s[1]))
    # the undeformed rotor at psi = 0: blade 1 points down (tip below the hub)
    tip1 = sum(fr.segments[:3]) - 1
    assert fr.rest_front_y[0, tip1] < fr.rest_front_y[0, sum(fr.segments[:2])]
    # deflections scaled to the visual peak and changing between frames
    assert np.abs(fr.delta_side_x).max() == pytest.approx(0.22)
    assert not np.allclose(fr.delta_side_x[0], fr.delta_side_x[10])
    # a different mode gives different frames
    fr2 = mode_frames(state.result, 3, state.point.system, MODELS["flapwise"].geometry, n_frames=60)
    assert not np.allclose(fr.delta_side_x, fr2.delta_side_x)


def test_coordinate_kinds():
    assert coordinate_kind("flap", {}) == "flap"
    assert coordinate_kind("tower", {"tower": "tower_ss"}) == "tower_ss"
    assert coordinate_kind("tower_fa1", {}) == "tower_fa"
    assert coordinate_kind("edge2", {}) == "edge"
    assert coordinate_kind("unknown", {}) == ""


def test_controls_have_titles_and_tooltips():
    for entry in MODELS.values():
        if entry.settings_class is None:
            continue
        obj = entry.settings_class()
        for c in obj.controls():
            p = obj.param[c.name]
            assert p.label and len(p.doc) > 10, c.name
            if c.widget in ("slider", "int_slider"):
                lo, hi = p.softbounds or p.bounds
                assert lo <= getattr(obj, c.name) <= hi


def test_thread_runner_supersedes_and_cancels():
    delivered = []
    runner = ThreadRunner(deliver=lambda cb: cb())
    started = threading.Event()

    def slow(stop, progress):
        started.set()
        for _ in range(200):
            if stop():
                return "cancelled"
            time.sleep(0.005)
        return "slow"

    runner.submit("sweep", slow, delivered.append)
    started.wait(2)
    runner.submit("sweep", lambda stop, progress: "queued-1", delivered.append)
    runner.submit("sweep", lambda stop, progress: "newest", delivered.append)
    deadline = time.time() + 5
    while "newest" not in delivered and time.time() < deadline:
        time.sleep(0.01)
    runner.shutdown()
    assert delivered == ["newest"]  # the superseded and the skipped job deliver nothing


def test_compute_sweep_cancel_and_cache():
    clear_caches()
    out = compute_sweep(FlapwiseModel(), "coleman", "rotor_speed", 1, 20, 5, should_stop=lambda: True)
    assert out.cancelled and out.campbell is None
    calls = []
    out = compute_sweep(FlapwiseModel(), "coleman", "rotor_speed", 1, 20, 5, progress=calls.append)
    assert out.campbell is not None and calls[-1] == pytest.approx(1.0)
    np.testing.assert_allclose(out.campbell.rotor_speeds, np.linspace(1, 20, 5) * RPM)
    bad = compute_point(FlapwiseModel(rotor_speed=0.0), "floquet")  # never raises: the message
    assert bad.result is None and bad.error.startswith("Invalid input") and "rotor_speed" in bad.error


def test_turbine_structure_entry():
    s = AppState(model="turbine-structure", method="coleman", sweep_points=3, settings={"rpm": 12.1})
    assert s.engine_model().aero is False and s.engine_model().rpm == 12.1
    assert "aero" not in s.current.setting_names()  # fixed in this form
    # parameters that mean nothing without aerodynamics are hidden
    shear = next(c for c in s.current.controls() if c.name == "shear_exponent")
    assert not s.current.relevant(shear)
    assert s.point_error == "" and s.sweep_error == ""
    labels = s.mode_labels
    assert any("tower" in lab for lab in labels) and any("flap" in lab for lab in labels)
    assert s.reference is None
    s.current.ice_mass = 500.0  # ice on blade 1: anisotropic, reference without ice
    assert not s.result.isotropic and s.reference is not None
    assert "approximation" in s.approximation_note
    fr = mode_frames(s.result, s.selected_index, s.point.system, s.entry.geometry, n_frames=12)
    assert np.abs(fr.delta_front_x).max() + np.abs(fr.delta_side_x).max() > 0


def test_animation_loops_seamlessly(state):
    from app.animation import _responses, loop_revolutions
    # k revolutions and an integer number m of drawn mode cycles: the frame after the last is the first
    loop = loop_revolutions(2 * np.pi * 0.32, 2 * np.pi * 0.2)
    k, w = loop.revolutions, loop.frequency
    # omega/Omega = 1.6: k = 1, 2, 3, 4 give 1.6, 3.2, 4.8, 6.4 cycles; 4.8 ~ 5 is the nearest (4 %)
    assert k == 3 and w / (2 * np.pi) == pytest.approx(5 * 0.2 / 3)
    assert (w * k / (2 * np.pi * 0.2)) == pytest.approx(round(w * k / (2 * np.pi * 0.2)))
    n = 60
    fr = mode_frames(state.result, 0, state.point.system, MODELS["flapwise"].geometry, n_frames=n)
    period = fr.time_s[1] * n  # the loop duration
    m = state.result.modes[0]
    w = loop_revolutions(m.eigenvalue.imag, state.result.rotor_speed).frequency
    x0 = _responses(state.result, m, np.array([0.0]), w)
    x_end = _responses(state.result, m, np.array([period]), w)
    np.testing.assert_allclose(x_end, x0, atol=1e-9 * np.abs(x0).max())
    revolutions = period * state.result.rotor_speed / (2 * np.pi)
    assert revolutions == pytest.approx(round(revolutions))


def test_thread_runner_new_point_does_not_wait_for_a_long_superseded_one():
    delivered = []
    runner = ThreadRunner(deliver=lambda cb: cb())
    started, release = threading.Event(), threading.Event()

    def long_job(stop, progress):
        started.set()
        release.wait(5)
        return "long"

    runner.submit("point", long_job, delivered.append)
    started.wait(2)
    runner.submit("point", lambda stop, progress: "new", delivered.append)
    deadline = time.time() + 5
    while "new" not in delivered and time.time() < deadline:
        time.sleep(0.01)
    assert delivered == ["new"]  # delivered while the long job still runs
    release.set()
    time.sleep(0.05)
    runner.shutdown()
    assert delivered == ["new"]  # the superseded long job delivers nothing


def test_jobs_are_picklable_and_pure():
    import pickle

    from app.jobs import PointJob, SweepJob
    job = PointJob(FlapwiseModel(rotor_speed=1.2), "floquet")
    clear_caches()
    again = pickle.loads(pickle.dumps(job))
    assert again == job
    out = again(lambda: False, lambda f: None)
    np.testing.assert_allclose(out.result.frequencies_hz,
                               analyze(FlapwiseModel(rotor_speed=1.2).system(), method="floquet").frequencies_hz)
    assert job.cached() is out  # the same job answers from the cache of this process
    sweep = SweepJob(FlapwiseModel(), "coleman", "rotor_speed", 1.0, 20.0, 3)
    assert pickle.loads(pickle.dumps(sweep)) == sweep


def test_point_progress_reaches_the_state_by_stage():
    """The single point reports its stages (analysis, then the isotropic reference) to the state
    while it runs, and the status text shows it; a finished point stops reporting."""
    from app.jobs import PointJob, clear_caches
    from engine.models import FlapwiseModel

    clear_caches()
    seen = []
    job = PointJob(FlapwiseModel(rotor_speed=1.4, blade_stiffness_factors=(1.1, 0.95, 0.95)), "floquet")
    outcome = job(lambda: False, seen.append)
    assert outcome.error == "" and outcome.reference is not None
    assert seen == [0.02, 0.6, 0.95]
    clear_caches()
    seen.clear()
    PointJob(FlapwiseModel(rotor_speed=1.4), "floquet")(lambda: False, seen.append)
    assert seen == [0.02, 0.95]  # isotropic: no reference stage

    clear_caches()
    seen.clear()
    asked = []

    def superseded_after_the_first_stage():
        asked.append(len(seen))
        return len(seen) >= 1

    outcome = job(superseded_after_the_first_stage, seen.append)
    assert "superseded" in outcome.error and outcome.result is None
    assert seen == [0.02] and asked == [0, 1]  # stopped before its reference
    assert job.cached() is None  # a stopped point is not kept

    from engine.models.turbine.model import TurbineModel
    seen.clear()
    turbine = PointJob(TurbineModel(wind_speed=11.4, shear_exponent=0.2), "floquet")
    outcome = turbine(lambda: len(seen) >= 2, seen.append)
    assert seen == [0.02, 0.35] and "superseded" in outcome.error  # steady state and linear system only

    from app.state import AppState
    s = AppState(model="flapwise", autorun=False)
    s.point_running = True
    s._apply_point_progress(0.6)
    assert s.point_progress == 0.6
    s.point_running = False
    s._apply_point_progress(0.95)
    assert s.point_progress == 0.6  # after the result: ignored


def test_sweep_points_reach_the_page_as_they_arrive():
    """While a sweep runs, the tracked diagram of the points collected so far replaces the page's
    sweep after each point (1, 2, ... of 5), then the complete sweep; the partial diagrams agree
    with the complete one on the points they have."""
    from app.jobs import clear_caches

    clear_caches()
    s = AppState(model="flapwise", sweep_points=5, autorun=False)
    s.PARTIAL_SWEEP_INTERVAL = 0.0  # every point (the served page redraws at most every 0.5 s)
    seen = []
    s.param.watch(lambda e: seen.append(e.new.campbell), "sweep")
    s.request_sweep(force=True)
    sizes = [len(c.values) for c in seen if c is not None]
    assert sizes == [1, 2, 3, 4, 5]
    full = seen[-1]
    part = seen[-2]
    for t, label in enumerate(part.labels):
        row = full.labels.index(label)
        np.testing.assert_allclose(part.frequency_hz[t], full.frequency_hz[row, :4], rtol=1e-12)
    assert not s.sweep_running and s.campbell is full


def test_partial_sweep_diagrams_come_less_often_as_a_sweep_runs_long(monkeypatch):
    """Partial diagrams at least PARTIAL_SWEEP_INTERVAL apart and at least as far apart as the
    sweep has run: a point every 0.25 s for 12 s shows the first point, then diagrams at about
    1.25, 2.5, 5 and 10 s (5 redraws, not the 12 of a fixed 1 s gap)."""
    import app.state as state_module

    clock = [100.0]
    monkeypatch.setattr(state_module.time, "monotonic", lambda: clock[0])
    s = AppState(model="flapwise", autorun=False)
    receive = s._partial_sweep_receiver(request=1)
    shown = []
    for k in range(1, 49):
        clock[0] = 100.0 + 0.25 * k
        receive(lambda: shown.append(clock[0] - 100.0))
    assert shown == [0.25, 1.25, 2.5, 5.0, 10.0]


def test_a_running_sweep_keeps_the_isotropic_reference_and_the_whole_axis():
    """Turning an anisotropy on reuses the isotropic rotor's sweep as the reference (no point of it
    computed again), and every partial diagram of the anisotropic sweep carries that reference and
    the whole sweep's span, so the page's reference lines and x axis stay while the points arrive."""
    from app.jobs import clear_caches

    clear_caches()
    s = AppState(model="flapwise", sweep_points=5, autorun=False)
    s.request_sweep(force=True)
    isotropic = s.campbell
    assert s.sweep.reference is None and s.sweep.span is None
    s.PARTIAL_SWEEP_INTERVAL = 0.0
    seen = []
    s.param.watch(lambda e: seen.append(e.new), "sweep")
    s.current.param.update(blade_stiffness_factors_1=1.1, blade_stiffness_factors_2=0.95,
                           blade_stiffness_factors_3=0.95)
    s.request_sweep()
    outcomes = [o for o in seen if o is not None and o.campbell is not None]
    assert [len(o.campbell.values) for o in outcomes] == [1, 2, 3, 4, 5]
    for o in outcomes:
        assert o.reference is isotropic  # the cached isotropic sweep itself
    lo, hi = isotropic.values[0], isotropic.values[-1]
    assert all(o.span == (pytest.approx(lo), pytest.approx(hi)) for o in outcomes[:-1])
    assert outcomes[-1].span is None  # the complete sweep spans its own points
    # the page's x axis: the whole sweep from the first partial diagram on
    full = plots.campbell_data(outcomes[-1].campbell, isotropic, None)["x_range"]
    first = plots.campbell_data(outcomes[0].campbell, outcomes[0].reference, None, span=outcomes[0].span)
    assert first["x_range"] == pytest.approx(full)
    assert plots.damping_data(outcomes[0].campbell, None, None, span=outcomes[0].span)["x_range"] == pytest.approx(full)
    # without the span, a partial diagram's axis covers only its points
    assert plots.campbell_data(outcomes[0].campbell, None, None)["x_range"][1] < full[1] / 2
