"""The system-identification tab without a browser: state, pure plot functions, view wiring, runner.

Numbers are checked against the linear modal reference (Coleman, exact for the isotropic edgewise
model) that the tab overlays, and against the direction in which each cubic term must shift the
moving-window estimates (MODELS.md section 2 cases of interest).
"""
import os
import pickle
import subprocess
import sys
import threading
import time

import holoviews as hv
import numpy as np
import pytest

from app import sysid_plots as plots
from app.sysid_state import CASES, SysIdJob, SysIdState, SyncRunner, ThreadRunner, compute_study, max_rank
from engine.methods.registry import analyze
from engine.models import EdgewiseModel

DEFAULTS = SysIdState().settings


def run(**changes):
    out = compute_study({**DEFAULTS, **changes})
    assert out.error == "", out.error
    return out.study


def relative_errors(study):
    df = plots.mode_table(study)
    return df["f error (%)"].to_numpy(), df["zeta error (%)"].to_numpy(), list(df["mode"])


def track(study, label):
    for (lab, ref), tr in zip(plots.track_references(study), study.moving_window.tracks):
        if lab == label:
            return tr, ref
    raise AssertionError(f"no track {label!r} in {[lab for lab, _ in plots.track_references(study)]}")


@pytest.fixture(scope="module")
def linear():
    return run()


@pytest.fixture(scope="module")
def damping_plus():
    return run(case="damping+")


def test_state_module_does_not_import_gui():
    code = "import sys, app.sysid_state; print(any(m in sys.modules for m in ('panel', 'holoviews', 'bokeh')))"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "False"


def test_reference_is_the_engines_coleman_analysis(linear):
    ref = analyze(EdgewiseModel().system(1.0), method="coleman")
    np.testing.assert_allclose(linear.reference.frequencies_hz, ref.frequencies_hz, rtol=1e-12)
    assert [m.label for m in linear.reference.modes] == ["1st tower", "1st BW edge", "1st S edge", "1st FW edge"]


def test_linear_pfa_cpp_recovers_four_modes(linear):
    df, dz, labels = relative_errors(linear)
    assert labels == ["1st tower", "1st BW edge", "1st S edge", "1st FW edge"]
    assert np.all(np.abs(df) < 0.5) and np.all(np.abs(dz) < 5.0)
    # and the state gives the same numbers through its runner
    s = SysIdState()
    s.run()
    assert s.error == "" and not s.running and s.progress == 1.0
    np.testing.assert_allclose(s.study.identification.frequencies_hz, linear.identification.frequencies_hz, rtol=1e-12)


def test_linear_from_half_a_revolution_with_cpp_and_periodic_pfa_from_sixteen():
    for study in (run(record_revolutions=0.5), run(method="pfa", window_revolutions=9.0)):
        df, dz, labels = relative_errors(study)
        assert len(labels) == 4
        assert np.all(np.abs(df) < 0.5) and np.all(np.abs(dz) < 5.0), (study.settings, df, dz)


def test_raw_signals_as_time_invariant_spread_the_singular_values(linear):
    lti = run(method="pfa-lti")

    def significant(study):
        s = study.identification.singular_values
        return int(np.sum(s / s[0] > 1e-6))

    assert significant(linear) == 8
    assert significant(lti) > 12
    df, _, _ = relative_errors(lti)
    assert np.max(np.abs(df)) > 5.0  # rank 8 is not enough: wrong modes


def test_linear_moving_window_is_flat_on_the_reference(linear):
    for tr, ref in [track(linear, lab) for lab in ("1st tower", "1st BW edge", "1st S edge", "1st FW edge")]:
        assert np.all(tr.found)
        np.testing.assert_allclose(tr.damping_ratio, ref.damping_ratio, rtol=1e-3)
        np.testing.assert_allclose(tr.frequency_hz, ref.frequency_hz, rtol=1e-5)


@pytest.mark.parametrize("label", ["1st BW edge", "1st S edge", "1st FW edge"])
def test_positive_cubic_damping_decreases_toward_linear(damping_plus, label):
    tr, ref = track(damping_plus, label)
    z = tr.damping_ratio
    n = z.size
    assert z[0] > 1.1 * ref.damping_ratio
    assert z[0] > z[n // 4] > z[n // 2] > z[-1]
    assert abs(z[-1] - ref.damping_ratio) < 0.01 * ref.damping_ratio
    # the amplitude decays along the windows, so damping versus amplitude rises with amplitude
    assert tr.amplitude[0] > 10 * tr.amplitude[-1]


def test_negative_cubic_damping_increases_toward_linear():
    tr, ref = track(run(case="damping-"), "1st BW edge")
    z = tr.damping_ratio
    assert z[0] < 0.97 * ref.damping_ratio
    assert z[0] < z[z.size // 2] < z[-1]
    assert abs(z[-1] - ref.damping_ratio) < 0.01 * ref.damping_ratio


@pytest.mark.parametrize("case, sign", [("stiffening", 1), ("softening", -1)])
def test_cubic_stiffness_shifts_frequency_then_converges(case, sign):
    tr, ref = track(run(case=case), "1st BW edge")
    f = tr.frequency_hz
    assert sign * (f[0] - ref.frequency_hz) > 0.004 * ref.frequency_hz  # > 0.4 % at the largest amplitude
    assert sign * (f[0] - f[f.size // 2]) > 0
    assert abs(f[-1] - ref.frequency_hz) < 2e-4 * ref.frequency_hz


def test_noise_degrades_gracefully_and_shows_in_the_stabilisation(linear):
    noisy = run(noise_percent=2.0)
    df, dz, labels = relative_errors(noisy)
    assert len(labels) == 4
    assert np.all(np.abs(df) < 0.1) and np.all(np.abs(dz) < 5.0)
    assert not np.allclose(dz, 0.0, atol=1e-3)  # but no longer exact

    def unstable_fraction(study):
        return 1.0 - np.mean(study.stabilisation.arrays()["stable"])

    assert unstable_fraction(noisy) > unstable_fraction(linear) + 0.1


def test_bad_input_is_reported_and_keeps_the_last_result():
    s = SysIdState()
    s.run()
    good = s.study
    s.param.update(method="pfa", window_revolutions=1.0)
    assert s.stale
    s.run()
    assert s.error.startswith("Invalid input: window length 1 revolutions supports at most rank 0 with method pfa")
    assert s.study is good and not s.running
    s.param.update(window_revolutions=9.0, record_revolutions=4.0)
    s.run()
    assert "rank 8 is too large for an analysed record of 4 revolutions with method pfa (at most 3)" in s.error
    s.record_revolutions = 16.0
    s.run()
    assert s.error == "" and s.study is not good and not s.stale


def test_max_rank_matches_the_engine():
    from engine.sysid import identify, simulate_edgewise
    from engine.core.validation import InputError
    rec = simulate_edgewise(EdgewiseModel(), decay_revolutions=4.0).free_decay()
    for method in ("pfa", "pfa-cpp"):
        r = max_rank(rec.n_samples, rec.n_signals, 64, method)
        identify(rec, method, r)  # accepted
        if method == "pfa":
            assert r == 3
            with pytest.raises(InputError, match="too large"):
                identify(rec, method, r + 1)


def test_cases_are_those_of_models_md():
    assert {k: c.coefficients for k, c in CASES.items() if not c.linear} == {
        "damping+": {"g_t": 0.01, "g_b": 0.04, "d_t": 0.0, "d_b": 0.0},
        "damping-": {"g_t": -0.002, "g_b": -0.01, "d_t": 0.0, "d_b": 0.0},
        "softening": {"g_t": 0.0, "g_b": 0.0, "d_t": -0.01, "d_b": -0.03},
        "stiffening": {"g_t": 0.0, "g_b": 0.0, "d_t": 0.01, "d_b": 0.04}}


def test_rotor_speed_scales_the_frequencies(linear):
    fast = run(rotor_speed=2.0, window_revolutions=1.0)
    np.testing.assert_allclose(fast.identification.frequencies_hz, 2 * linear.identification.frequencies_hz, rtol=1e-6)
    np.testing.assert_allclose(fast.identification.damping_ratios, linear.identification.damping_ratios, rtol=1e-5)


# ---- plots ---------------------------------------------------------------------------------------
def test_plots_carry_the_results(damping_plus):
    st = damping_plus
    sv = plots.singular_values_plot(st)
    scatters = [e for e in sv if isinstance(e, hv.Scatter)]
    values = np.concatenate([e.dimension_values("singular value") for e in scatters])
    np.testing.assert_allclose(np.sort(values)[::-1], st.identification.singular_values[:40])

    stab = plots.stabilisation_plot(st)
    a = st.stabilisation.arrays()
    stable = [e for e in stab if isinstance(e, hv.Scatter) and e.label == "stable"][0]
    assert len(stable) == int(a["stable"].sum()) > 0
    spikes = [e for e in stab if isinstance(e, hv.Spikes)][0]
    np.testing.assert_allclose(spikes.dimension_values(0), st.reference.frequencies_hz)

    dt = plots.damping_time_plot(st)
    curves = [e for e in dt if isinstance(e, hv.Curve)]
    assert len(curves) == len(st.moving_window.tracks) == 4
    tr, ref = track(st, "1st BW edge")
    bw = [c for c in curves if c.label == "1st BW edge"][0]
    np.testing.assert_allclose(bw.dimension_values("damping ratio (%)"), 100 * tr.damping_ratio)
    hlines = [e for e in dt if isinstance(e, hv.HLines)][0]
    np.testing.assert_allclose(sorted(hlines.dimension_values(0)), sorted(100 * st.reference.damping_ratios))

    amp = plots.damping_amplitude_plot(st)
    assert [c for c in amp if isinstance(c, hv.Curve)][0].kdims[0].name == "amplitude"

    sig = plots.signals_plot(st)
    assert len(sig) == 4
    recon = [e for e in sig.values()[0] if isinstance(e, hv.Curve) and e.label == "reconstruction"][0]
    np.testing.assert_allclose(recon.dimension_values(1), st.identification.reconstruction().values[0])


def test_mode_table_and_placeholders(linear):
    df = plots.mode_table(linear)
    assert list(df.columns) == plots.TABLE_COLUMNS and len(df) == 4
    np.testing.assert_allclose(df["f identified (Hz)"], linear.identification.frequencies_hz)
    np.testing.assert_allclose(df["f reference (Hz)"], linear.reference.frequencies_hz)
    assert plots.mode_table(None).empty
    for fn in (plots.signals_plot, plots.singular_values_plot, plots.stabilisation_plot, plots.damping_time_plot,
               plots.damping_amplitude_plot, plots.frequency_time_plot):
        hv.render(fn(None), backend="bokeh")  # placeholders draw


# ---- view (no server) and runner -----------------------------------------------------------------
def test_view_shows_results_errors_and_stale_note():
    from app.sysid_view import FIGURES, SysIdView
    view = SysIdView()
    view.__panel__()
    assert view.table.value.empty and not view.error_alert.visible
    view.run_button.clicks += 1  # as a browser click
    s = view.state
    assert s.error == "" and s.study is not None
    assert len(view.table.value) == 4
    np.testing.assert_allclose(view.table.value["f identified (Hz)"], s.study.identification.frequencies_hz, atol=1e-5)
    assert {k: p.object.name for k, p in view.panes.items()} == {k: k for k in FIGURES if k != "sysid_signals"}
    assert [p.object.name for p in view.signal_panes] == [f"sysid_signals_{i}" for i in range(4)]
    assert not view.progress.visible and "finished in" in view.status.object
    s.method = "pfa"
    assert view.stale_alert.visible
    view.run_button.clicks += 1
    assert view.error_alert.visible and "window length" in view.error_alert.object
    assert "last successful run" in view.error_alert.object
    assert len(view.table.value) == 4  # the last valid result stays


def test_thread_runner_supersedes_older_runs():
    gate = threading.Event()
    delivered, done = [], threading.Event()
    runner = ThreadRunner(lambda cb: cb())

    def slow(stop, progress):
        gate.wait(5)
        return "old"

    runner.submit("sysid", slow, delivered.append)
    runner.submit("sysid", lambda stop, progress: "new", lambda v: (delivered.append(v), done.set()))
    gate.set()
    assert done.wait(5)
    runner.shutdown()
    assert delivered == ["new"]


def test_sync_runner_is_the_default():
    assert isinstance(SysIdState().runner, SyncRunner)


# ---- the run as a picklable job ------------------------------------------------------------------
def test_job_pickles_and_gives_the_direct_result(linear):
    job = SysIdJob.of(DEFAULTS)
    clone = pickle.loads(pickle.dumps(job))
    assert clone == job and dict(clone.settings) == DEFAULTS
    fractions = []
    out = clone(lambda: False, fractions.append)
    assert out.error == "" and fractions == [0.5, 0.8]
    np.testing.assert_allclose(out.study.identification.frequencies_hz, linear.identification.frequencies_hz,
                               rtol=1e-12)
    np.testing.assert_allclose(out.study.identification.damping_ratios, linear.identification.damping_ratios,
                               rtol=1e-12)
    assert SysIdJob.of({**DEFAULTS, "rank": 99})(lambda: False, fractions.append).error.startswith("Invalid input")
    assert job.failed("worker lost").error == "Identification failed: worker lost"


class PicklingRunner:
    """Runs each job as a worker process would receive it: pickled, then called (synchronously)."""

    def __init__(self):
        self.jobs = []

    def submit(self, kind, job, on_done, on_progress=None):
        copy = pickle.loads(pickle.dumps(job))
        self.jobs.append((kind, copy))
        on_done(copy(lambda: False, on_progress or (lambda f: None)))

    def shutdown(self):
        pass


def test_state_sends_a_picklable_job_and_renders_after_it(linear):
    progress = []
    s = SysIdState(runner=PicklingRunner(), render=lambda study: ("figures", study.settings["rank"]))
    s.param.watch(lambda e: progress.append(e.new), "progress")
    s.run()
    [(kind, job)] = s.runner.jobs
    assert kind == "sysid" and isinstance(job, SysIdJob)
    assert s.error == "" and s.rendered == ("figures", 8) and not s.running and s.progress == 1.0
    assert progress == [0.5, 0.8, 0.9, 1.0]
    np.testing.assert_allclose(s.study.identification.frequencies_hz, linear.identification.frequencies_hz, rtol=1e-12)
    # a failing render is the page's message; the study is not shown with missing figures
    s.render = lambda study: 1 / 0
    s.run()
    assert s.error.startswith("Plotting failed (ZeroDivisionError)") and s.rendered == ("figures", 8)


def test_served_state_computes_in_a_worker_process(linear, caplog):
    from app.runners import ProcessRunner
    from app.scheduler import Scheduler
    scheduler = Scheduler(1, warm_up=None)
    drawn = []
    try:
        runner = ProcessRunner(scheduler, deliver=lambda cb: cb())
        s = SysIdState(runner=runner, render=lambda study: drawn.append(os.getpid()) or "figures")
        with caplog.at_level("WARNING", logger="rotormodes.runners"):
            s.run()
            deadline = time.time() + 120
            while s.running and time.time() < deadline:
                time.sleep(0.02)
        assert not s.running and s.error == "" and s.rendered == "figures"
        assert "cannot be sent to a worker process" not in caplog.text
        assert scheduler.stats["completed"] >= 1
        assert drawn == [os.getpid()]  # the figures belong to the server's documents
        np.testing.assert_allclose(s.study.identification.frequencies_hz, linear.identification.frequencies_hz,
                                   rtol=1e-12)
        s.shutdown()
    finally:
        scheduler.shutdown()
