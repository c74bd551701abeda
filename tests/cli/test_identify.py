"""``python -m engine identify`` (engine/cli/identify.py): JSON contract and one-line errors."""
import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from engine.cli.main import main
from engine.sysid import write_signals_csv
from sysid_cases import linear_edgewise

ROOT = Path(__file__).resolve().parents[2]


def run(capsys, *argv):
    code = main(["identify", *argv])
    out, err = capsys.readouterr()
    return code, out, err


def test_edgewise_pfa_cpp_json_contract(capsys):
    code, out, err = run(capsys, "--model", "edgewise", "--method", "pfa-cpp", "--rank", "8",
                         "--record", "0.5", "--decay-revs", "1", "--json")
    assert code == 0 and err == ""
    doc = json.loads(out)
    assert set(doc) >= {"modes", "singular_values"}
    assert len(doc["modes"]) == 4
    f = [m["frequency_hz"] for m in doc["modes"]]
    assert f == sorted(f)
    np.testing.assert_allclose(f, [0.194737, 0.460394, 0.617995, 0.781123], rtol=1e-5)
    for m in doc["modes"]:
        assert set(m) >= {"frequency_hz", "damping_ratio", "sigma", "amplitudes"}
        assert set(m["amplitudes"]) == {"a0", "a1", "b1", "tower"}
        assert set(m["whirl_amplitudes"]) == {"edge:S", "edge:BW", "edge:FW", "tower"}
        assert m["sigma"] < 0
    assert [m["label"] for m in doc["modes"]] == ["1st tower", "1st BW edge", "1st S edge", "1st FW edge"]
    assert doc["singular_values"] == sorted(doc["singular_values"], reverse=True)


def test_stabilisation_output(capsys):
    code, out, _ = run(capsys, "--model", "edgewise", "--rank", "8", "--record", "1", "--decay-revs", "1",
                       "--stabilisation", "12", "--json")
    assert code == 0
    pts = json.loads(out)["stabilisation"]
    assert sorted({p["rank"] for p in pts}) == [2, 4, 6, 8, 10, 12]
    at8 = [p for p in pts if p["rank"] == 8]
    assert len(at8) == 4 and all(set(p) == {"rank", "frequency_hz", "damping_ratio", "sigma", "amplitude", "stable"}
                                 for p in at8)


def test_rotor_speed_scales_the_reported_frequency(capsys):
    code, out, _ = run(capsys, "--model", "edgewise", "--rotor-speed", "2", "--rank", "8", "--record", "0.5",
                       "--decay-revs", "1", "--json")
    assert code == 0
    f = [m["frequency_hz"] for m in json.loads(out)["modes"]]
    np.testing.assert_allclose(f, 2 * np.array([0.194737, 0.460394, 0.617995, 0.781123]), rtol=1e-5)


def test_nonlinear_moving_window_json(capsys):
    code, out, _ = run(capsys, "--model", "edgewise", "--nonlinear-damping", "0.01", "0.04", "--method",
                       "pfa-cpp", "--rank", "8", "--window", "1", "--step", "1", "--decay-revs", "6", "--json")
    assert code == 0
    doc = json.loads(out)
    starts = [w["start_rev"] for w in doc["windows"]]
    assert starts == sorted(starts) and starts[0] == 0 and len(starts) == 6
    bw = doc["tracks"][1]["damping_ratio"]
    assert bw[0] > 1.1 * bw[-1]                 # cubic damping: more damping at large amplitude
    assert all(len(w["modes"]) == 4 for w in doc["windows"])


def test_csv_source(tmp_path, capsys):
    rec = linear_edgewise().free_decay(0.5)
    p = tmp_path / "m.csv"
    write_signals_csv(p, rec)
    code, out, err = run(capsys, "--csv", str(p), "--blades", "theta_1", "theta_2", "theta_3", "--tower", "tower",
                         "--rotor-speed", "1.0", "--method", "pfa-cpp", "--rank", "8", "--blade-coordinate", "edge",
                         "--json")
    assert code == 0, err
    doc = json.loads(out)
    assert doc["modes"][1]["label"] == "1st BW edge"
    np.testing.assert_allclose([m["frequency_hz"] for m in doc["modes"]],
                               [0.194737, 0.460394, 0.617995, 0.781123], rtol=1e-5)


@pytest.mark.parametrize("argv, message", [
    (["--model", "edgewise", "--rank", "80", "--record", "0.5", "--decay-revs", "1"], "rank 80 too large"),
    (["--model", "edgewise", "--method", "era"], "unknown method 'era'"),
    (["--model", "edgewise", "--noise", "-1"], "--noise must be >= 0"),
    (["--model", "chain"], "unknown model 'chain' for identify; choose edgewise, flapwise, turbine"),
    (["--rank", "8"], "give a signal source"),
    (["--model", "flapwise"], "needs exactly one of --rotor-speed"),
    (["--model", "flapwise", "--rpm", "12", "--nonlinear-damping", "1", "1"], "only defined for --model edgewise"),
    (["--csv", "/no/such.csv", "--blades", "a", "b", "c", "--rotor-speed", "1"], "cannot read CSV file"),
    (["--csv", "x.csv", "--blades", "a", "b", "c"], "exactly one of azimuth column"),
    (["--model", "edgewise", "--window", "40", "--decay-revs", "1"], "longer than the record"),
    (["--model", "edgewise", "--nonlinear-damping", "0.1"], "expected 2 arguments"),
    (["--model", "edgewise", "--decay-revs", "1", "--stabilisation", "1"],
     "--stabilisation MAXRANK must be in [2, 400]"),
])
def test_bad_input_exits_2_with_one_line(capsys, argv, message):
    code, out, err = run(capsys, *argv, "--json")
    assert code == 2 and out == ""
    assert err.count("\n") == 1 and message in err


def test_module_entry_point_subprocess():
    proc = subprocess.run([sys.executable, "-m", "engine", "identify", "--model", "edgewise", "--rank", "8",
                           "--record", "0.5", "--decay-revs", "1", "--json"], cwd=ROOT,
                          capture_output=True, text=True, timeout=120)
    assert proc.returncode == 0, proc.stderr
    assert len(json.loads(proc.stdout)["modes"]) == 4


def test_simulated_model_takes_the_generated_options(capsys, monkeypatch):
    """identify's model options are the model's declarations: per-blade factors and constants reach
    the simulated model; --nonlinear-damping is the edgewise model's g_t, g_b."""
    import engine.sysid.simulate as simulate
    seen = {}

    def spy(real):
        def wrapped(model, **kw):
            seen["model"], seen["rotor_speed"] = model, kw["rotor_speed"]
            return real(model, **kw)
        return wrapped

    monkeypatch.setattr(simulate, "simulate_flapwise", spy(simulate.simulate_flapwise))
    monkeypatch.setattr(simulate, "simulate_edgewise", spy(simulate.simulate_edgewise))
    code, _, err = run(capsys, "--model", "flapwise", "--rpm", "12", "--blade-stiffness-factors", "1.1", "0.95",
                       "0.95", "--c-b", "2e5", "--record", "0.5", "--decay-revs", "1", "--json")
    assert code == 0, err
    assert seen["model"].blade_stiffness_factors == (1.1, 0.95, 0.95) and seen["model"].c_b == 2e5
    assert seen["rotor_speed"] == pytest.approx(12 * np.pi / 30, rel=1e-15)
    code, _, err = run(capsys, "--model", "edgewise", "--nonlinear-damping", "0.01", "0.04", "--d-b", "0.5",
                       "--rotor-speed", "2", "--record", "0.5", "--decay-revs", "1", "--json")
    assert code == 0, err
    m = seen["model"]
    assert (m.g_t, m.g_b, m.d_t, m.d_b) == (0.01, 0.04, 0.0, 0.5) and seen["rotor_speed"] == 2.0
