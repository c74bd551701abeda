"""``python -m engine response``: the JSON contract, every model, and bad input (exit 2, one line)."""
import json

import numpy as np
import pytest

from engine.cli.main import main
from engine.methods import forced_response as fr_module

FLAP_ANISO = ["--model", "flapwise", "--blade-stiffness-factors", "1.1", "0.95", "0.95", "--rotor-speed", "1.4"]


def run(capsys, *argv):
    code = main(list(argv))
    out, err = capsys.readouterr()
    return code, out, err


def test_response_json_contract(capsys):
    code, out, err = run(capsys, "response", *FLAP_ANISO, "--input", "tilt", "--output", "tilt",
                         "--output", "theta_1", "--frequencies", "0.2:2.3:2101", "--json")
    assert code == 0 and err == ""
    doc = json.loads(out)
    assert {"frequencies_hz", "rotor_speed", "outputs", "peaks"} <= set(doc)
    assert doc["rotor_speed"] == 1.4 and doc["isotropic"] is False and doc["inputs"] == ["tilt"]
    f = np.array(doc["frequencies_hz"])
    assert f.size == 2101 and f[0] == 0.2 and f[-1] == 2.3
    assert [o["coordinate"] for o in doc["outputs"]] == ["tilt", "theta_1"]
    for o in doc["outputs"]:
        amp = np.array(o["amplitude"])
        assert amp.shape == (2101, len(o["harmonics"])) and np.array(o["phase_deg"]).shape == amp.shape
        assert o["harmonics"] == list(range(-12, 13))
        np.testing.assert_allclose(o["rms"], np.sqrt(0.5 * (amp ** 2).sum(axis=1)), rtol=1e-12)
        assert np.abs(o["phase_deg"]).max() <= 180.0
    tilt = [p for p in doc["peaks"] if p["coordinate"] == "tilt"]
    assert {"frequency_hz", "rms", "label", "mode", "harmonic", "text"} <= set(tilt[0])
    side = [p for p in tilt if p["label"] == "1st FW flap" and p["harmonic"] == -2][0]
    assert side["text"] == "0.415 Hz = 1st FW flap - 2P"
    assert side["frequency_hz"] == pytest.approx(0.415, abs=1e-3)
    assert {"1st BW flap", "1st FW flap", "1st yaw", "1st tilt"} <= {p["label"] for p in tilt if p["harmonic"] == 0}


def test_repeated_inputs_are_summed(capsys):
    base = ["response", "--model", "flapwise", "--output", "yaw", "--frequencies", "0.5:1.5:11", "--json"]
    _, once, _ = run(capsys, *base, "--input", "tilt")
    _, twice, _ = run(capsys, *base, "--input", "tilt", "--input", "tilt")
    np.testing.assert_allclose(json.loads(twice)["outputs"][0]["rms"],
                               2 * np.array(json.loads(once)["outputs"][0]["rms"]), rtol=1e-12)


def test_edgewise_blade_input_multiblade_output(capsys):
    code, out, _ = run(capsys, "response", "--model", "edgewise", "--input", "theta_1", "--output", "tower",
                       "--output", "edge:a1", "--frequencies", "0.05:0.9:300", "--harmonics", "4", "--json")
    assert code == 0
    doc = json.loads(out)
    assert doc["outputs"][0]["harmonics"] == list(range(-4, 5))
    # a rotating-frame input reaches the isotropic rotor's tower at w +/- Omega: side bands of the modes
    assert any(p["harmonic"] != 0 for p in doc["peaks"])


@pytest.mark.slow
def test_turbine_point_force_and_modal_coordinates(capsys):
    """Tower-top fore-aft point force (N) to the first tower fore-aft coordinate: the largest peak is
    the first tower fore-aft mode at its modal frequency."""
    code, out, err = run(capsys, "response", "--model", "turbine", "--wind-speed", "11", "--input", "tower_top_fa",
                         "--output", "tower_fa1", "--output", "flap1_1", "--frequencies", "0.1:0.6:501", "--json")
    assert code == 0, err
    doc = json.loads(out)
    _, mout, _ = run(capsys, "modes", "--model", "turbine", "--wind-speed", "11", "--method", "floquet", "--json")
    tower = [m for m in json.loads(mout)["modes"] if m["label"] == "1st tower FA"][0]
    peaks = [p for p in doc["peaks"] if p["coordinate"] == "tower_fa1"]
    top = max(peaks, key=lambda p: p["rms"])
    assert top["label"] == "1st tower FA" and top["harmonic"] == 0
    assert top["frequency_hz"] == pytest.approx(tower["frequency_hz"], abs=0.01)


@pytest.mark.parametrize("argv, fragment", [
    (["--model", "flapwise", "--input", "mast", "--output", "tilt", "--frequencies", "0.2:2:10"],
     "unknown input coordinate 'mast'; choose one of theta_1, theta_2, theta_3, tilt, yaw"),
    (["--model", "flapwise", "--input", "tilt", "--output", "mast", "--frequencies", "0.2:2:10"],
     "unknown output coordinate 'mast'; choose one of theta_1, theta_2, theta_3, tilt, yaw, theta_1_dot"),
    (["--model", "flapwise", "--input", "tilt", "--output", "tilt", "--frequencies", "0.2:2:20000"],
     "frequencies: give 1 to 10000 excitation frequencies, got 20000"),
    (["--model", "flapwise", "--input", "tilt", "--output", "tilt", "--frequencies=-1:2:10"],
     "frequencies must be finite and in [0, 10000] Hz, got -1 to 2 Hz"),
    (["--model", "flapwise", "--input", "tilt", "--output", "tilt", "--frequencies", "0:1e308:10"],
     "frequencies must be finite and in [0, 10000] Hz, got 0 to 1e+308 Hz"),
    (["--model", "flapwise", "--input", "tilt", "--output", "tilt", "--frequencies", "2:1:10"],
     "frequencies: the range needs from < to (from = to for a single frequency), got 2 to 1 Hz"),
    (["--model", "flapwise", "--input", "tilt", "--output", "tilt", "--frequencies", "0.2:2:10",
      "--harmonics", "41"], "harmonics must be an integer in [0, 40], got 41"),
    (["--model", "flapwise", "--output", "tilt", "--frequencies", "0.2:2:10"], "--input"),
    (["--model", "flapwise", "--input", "tilt", "--output", "tilt", "--frequencies", "0.2:2"],
     "--frequencies must be START:STOP:COUNT"),
])
def test_bad_input_one_line_exit_2(capsys, argv, fragment):
    code, out, err = run(capsys, "response", *argv, "--json")
    assert code == 2 and out == ""
    assert err.count("\n") == 1 and fragment in err


def test_turbine_unknown_input_lists_coordinates_and_point_forces(capsys):
    code, _, err = run(capsys, "response", "--model", "turbine", "--no-aero", "--rpm", "12", "--input", "nacelle",
                       "--output", "tower_fa1", "--frequencies", "0.1:1:10", "--json")
    assert code == 2 and err.count("\n") == 1
    assert "flap1_1" in err and "tower_fa1" in err and "tower_top_fa" in err and "tip_flap_1" in err


def test_too_large_expansion_is_refused_before_any_eigenvalue_work(capsys, monkeypatch):
    """Harmonics whose hypermatrix exceeds the limit: exit 2 before the decomposition or the modal
    analysis runs (nothing large is allocated)."""
    def refuse(*a, **k):
        raise AssertionError("work done for a refused request")

    monkeypatch.setattr(fr_module.scipy.linalg, "eig", refuse)
    monkeypatch.setattr("engine.methods.registry.analyze", refuse)
    code, out, err = run(capsys, "response", "--model", "turbine", "--no-aero", "--rpm", "12",
                         "--blade-stiffness-factors", "1.05", "1", "1", "--input", "tower_fa1",
                         "--output", "tower_fa1", "--frequencies", "0.1:1:10", "--harmonics", "40", "--json")
    assert code == 2 and out == ""
    assert "above the limit 1500" in err and err.count("\n") == 1
