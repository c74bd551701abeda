"""The frequency-response tab without a server: state, job, plot data against the engine."""
import pickle

import numpy as np

from app.response_jobs import ResponseJob
from app.response_plots import marker_data, peak_table
from app.response_state import ResponseState
from app.response_view import ResponseView
from app.state import AppState
from engine.models import FlapwiseModel
from engine.sysid.model_response import model_frequency_response

ANISO = {"blade_stiffness_factors_1": 1.1, "blade_stiffness_factors_2": 0.95, "blade_stiffness_factors_3": 0.95}


def test_view_computes_and_plots_the_engine_result():
    app = AppState(model="flapwise", settings=ANISO, autorun=False)
    view = ResponseView(app)          # computes on opening (SyncRunner: at once)
    s = view.state
    assert s.error == "" and s.result is not None
    assert s.input == "tilt" and s.output_coordinates == ["tilt"]
    assert "theta_1" in s.param.input.objects and "flap:a1" in s.param.output_coordinates.objects
    ref = model_frequency_response(app.engine_model(), ["tilt"], ["tilt"], np.linspace(0.2, 2.3, 1500))
    np.testing.assert_allclose(view.figure.curves[0].data["rms"], ref.outputs[0].rms, rtol=1e-12)
    assert list(view.figure.peaks.data["f"]) == [p.frequency_hz for p in ref.peaks]
    texts = view.figure.markers.data["text"]
    assert "1st FW flap - 2P" in texts and "1st BW flap + 2P" in texts
    assert list(view.table.value["attribution"]) == [p.text for p in ref.peaks]
    # a second output is drawn as a second line, with its hover harmonics
    s.output_coordinates = ["tilt", "theta_1"]
    s.request()
    data = view.figure.curves[1].data
    assert len(data["f"]) == 1500 and set(data["output"]) == {"flap, blade 1"} and "amp_m1" in data  # in words


def test_isotropic_rotor_marks_only_the_modal_frequencies():
    app = AppState(model="flapwise", autorun=False)
    view = ResponseView(app)
    m = marker_data(view.state.result)
    assert set(m["kind"]) == {"mode"} and m["text"] == ["1st BW flap", "1st FW flap", "1st yaw", "1st tilt"]


def test_model_switch_resets_the_choices_and_errors_are_shown():
    app = AppState(model="flapwise", autorun=False)
    s = ResponseState(app)
    app.model = "edgewise"
    assert (s.input, s.output_coordinates, s.f_min, s.f_max) == ("tower", ["tower"], 0.05, 1.0)
    s.f_min, s.f_max = 1.0, 0.5
    s.request()
    assert "the range needs from < to" in s.error and s.result is None
    s.f_min, s.f_max = 0.05, 1.0
    s.input = "mast"
    s.request()
    assert "unknown input coordinate 'mast'; choose one of theta_1" in s.error
    s.input = "theta_1"
    s.request()
    assert s.error == "" and s.result is not None
    assert any(p.harmonic != 0 for p in s.result.peaks)   # a blade force reaches the tower at f +/- Omega


def test_job_is_picklable_and_reports_failures():
    job = ResponseJob(FlapwiseModel(), ("tilt",), ("yaw",), 0.2, 2.0, 100)
    out = pickle.loads(pickle.dumps(job))()
    assert out.error == "" and len(out.result.frequencies_hz) == 100
    assert pickle.loads(pickle.dumps(out)).result.outputs[0].coordinate == "yaw"
    assert "Computation failed: boom" in job.failed("boom").error
    assert list(peak_table(None).columns) == ["output", "peak (Hz)", "RMS", "mode", "harmonic n", "attribution",
                                              "off resonance (half-bandwidths)",
                                              "other candidate (half-bandwidths off)"]


def test_a_new_operating_point_marks_the_result_stale():
    app = AppState(model="flapwise", autorun=False)
    view = ResponseView(app)
    s = view.state
    app.request_point()
    assert s.stale is False   # the same operating point
    app.current.blade_stiffness_factors_1 = 1.1
    assert s.stale is True and view.stale_alert.visible
    s.request()
    assert s.stale is False and not view.stale_alert.visible
    assert s.result.isotropic is False
