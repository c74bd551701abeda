"""CLI contract of ../shared/spec/CLI.md: JSON fields, tracking, one-line errors with exit code 2."""
import json
import subprocess
import sys

import numpy as np
import pytest

from engine.cli.main import main

MODE_FIELDS = {"label", "frequency_hz", "principal_frequency_hz", "harmonic_index", "sigma",
               "damping_ratio", "log_decrement", "amplitudes"}


def run(capsys, *argv):
    code = main(list(argv))
    out, err = capsys.readouterr()
    return code, out, err


def test_modes_json_contract(capsys):
    code, out, err = run(capsys, "modes", "--model", "flapwise", "--method", "coleman", "--rotor-speed", "1.4",
                         "--json")
    assert code == 0 and err == ""
    doc = json.loads(out)
    assert doc["model"] == "flapwise" and doc["method"] == "coleman"
    assert doc["rotor_speed"] == 1.4 and doc["isotropic"] is True
    assert len(doc["modes"]) == 5
    freqs = [m["frequency_hz"] for m in doc["modes"]]
    assert freqs == sorted(freqs) and min(freqs) > 0
    for m in doc["modes"]:
        assert MODE_FIELDS <= set(m)
        assert set(m["amplitudes"]) == {"flap:S", "flap:BW", "flap:FW", "tilt", "yaw"}
        assert max(m["amplitudes"].values()) == pytest.approx(1.0)
        om = 2 * np.pi * m["frequency_hz"]
        assert m["damping_ratio"] == pytest.approx(-m["sigma"] / np.hypot(m["sigma"], om))
        assert m["log_decrement"] == pytest.approx(-2 * np.pi * m["sigma"] / om)
        assert m["frequency_hz"] == pytest.approx(m["principal_frequency_hz"] + m["harmonic_index"] * 1.4 / (2 * np.pi))
    bw = doc["modes"][0]
    assert bw["label"] == "1st BW flap" and bw["amplitudes"]["flap:BW"] == 1.0


def test_rpm_and_default_speeds(capsys):
    """Rotor speed in rpm; without one, the model's declared default (flapwise 1.4, edgewise 1 rad/s)."""
    _, out, _ = run(capsys, "modes", "--model", "flapwise", "--method", "floquet", "--rpm", "12", "--json")
    assert json.loads(out)["rotor_speed"] == pytest.approx(12 * 2 * np.pi / 60)
    _, out, _ = run(capsys, "modes", "--model", "flapwise", "--method", "floquet", "--json")
    assert json.loads(out)["rotor_speed"] == 1.4
    _, out, _ = run(capsys, "modes", "--model", "edgewise", "--method", "floquet", "--json")
    doc = json.loads(out)
    assert doc["rotor_speed"] == 1.0
    assert [m["label"] for m in doc["modes"]] == ["1st tower", "1st BW edge", "1st S edge", "1st FW edge"]
    assert set(doc["modes"][0]["amplitudes"]) == {"edge:S", "edge:BW", "edge:FW", "tower"}


def test_anisotropic_report(capsys):
    _, out, _ = run(capsys, "modes", "--model", "flapwise", "--method", "coleman", "--rotor-speed", "1.4",
                    "--blade-stiffness-factors", "1.1", "0.95", "0.95", "--json")
    doc = json.loads(out)
    assert doc["isotropic"] is False and doc["exact"] is False and "approximation" in doc["message"]
    _, out, _ = run(capsys, "modes", "--model", "flapwise", "--method", "hill", "--rotor-speed", "1.4",
                    "--blade-stiffness-factors", "1.1", "0.95", "0.95", "--json")
    doc = json.loads(out)
    assert doc["isotropic"] is False and doc["exact"] is True


def test_campbell_tracks_crossing_modes(capsys):
    """The FW flap mode rises through the symmetric flap mode near 0.4 rad/s: tracking by shape
    keeps each line on its own mode, so the FW line increases monotonically and crosses S."""
    code, out, _ = run(capsys, "campbell", "--model", "flapwise", "--method", "floquet",
                       "--rotor-speeds", "0.1:2.0:20", "--json")
    assert code == 0
    doc = json.loads(out)
    assert len(doc["rotor_speeds"]) == 20
    lines = {m["label"]: np.array(m["frequency_hz"]) for m in doc["modes"]}
    assert set(lines) == {"1st BW flap", "1st FW flap", "1st S flap", "1st yaw", "1st tilt"}
    fw, s, bw = lines["1st FW flap"], lines["1st S flap"], lines["1st BW flap"]
    assert np.all(np.diff(fw) > 0) and np.all(np.diff(bw) < 0)
    assert fw[0] < s[0] and fw[-1] > s[-1]  # they cross
    for m in doc["modes"]:
        assert len(m["sigma"]) == len(m["damping_ratio"]) == 20


def test_campbell_in_rpm(capsys):
    _, out, _ = run(capsys, "campbell", "--model", "flapwise", "--method", "coleman", "--rpms", "0:12:4", "--json")
    doc = json.loads(out)
    assert doc["rotor_speeds"][-1] == pytest.approx(12 * 2 * np.pi / 60)


def test_spectrum_json(capsys):
    code, out, _ = run(capsys, "spectrum", "--model", "flapwise", "--method", "floquet", "--rotor-speed", "1.4",
                       "--blade-stiffness-factors", "1.1", "0.95", "0.95", "--mode", "0", "--json")
    assert code == 0
    doc = json.loads(out)
    j = np.array(doc["harmonics"])
    assert list(j) == list(range(-12, 13))
    f = np.array(doc["response_frequency_hz"])
    assert np.allclose(np.diff(f), 1.4 / (2 * np.pi))
    assert f[j == 0][0] == pytest.approx(doc["frequency_hz"])
    names = set(doc["coordinates"])
    assert {"theta_1", "theta_2", "theta_3", "tilt", "yaw", "flap:a0", "flap:a1", "flap:b1"} <= names
    # BW flap: blade motion at omega + Omega (j = +1) in the rotating frame, whirling backward
    th1 = np.array(doc["coordinates"]["theta_1"]["amplitude"])
    assert j[np.argmax(th1)] == 1
    assert doc["whirl"]["flap"][list(j).index(1)] == "BW"


@pytest.mark.parametrize("argv, fragment", [
    (["modes", "--model", "nope", "--json"], "unknown model 'nope'"),
    (["modes", "--model", "flapwise", "--method", "magic", "--rotor-speed", "1", "--json"], "unknown method 'magic'"),
    (["modes", "--model", "flapwise", "--rotor-speed", "-1", "--json"], "--rotor-speed must be >= 0"),
    (["modes", "--model", "flapwise", "--method", "floquet", "--rotor-speed", "0", "--json"], "must be > 0"),
    (["modes", "--model", "flapwise", "--rotor-speed", "nan", "--json"], "finite"),
    (["modes", "--model", "flapwise", "--rotor-speed", "1", "--blade-stiffness-factors", "1", "1", "--json"],
     "needs 3 values"),
    (["modes", "--model", "flapwise", "--rotor-speed", "1", "--blade-stiffness-factors", "1", "-1", "1", "--json"],
     "must be > 0"),
    (["modes", "--model", "edgewise", "--rotor-speed", "0", "--json"], "must be > 0"),
    (["campbell", "--model", "flapwise", "--rotor-speeds", "0:1", "--json"], "START:STOP:COUNT"),
    (["campbell", "--model", "flapwise", "--method", "floquet", "--rotor-speeds", "0:1:5", "--json"], "must be > 0"),
    (["spectrum", "--model", "flapwise", "--rotor-speed", "1", "--mode", "7", "--json"], "--mode must be in [0, 4]"),
    (["modes", "--model", "flapwise", "--rotor-speed", "1", "--rpm", "9", "--json"],
     "give either --rotor-speed or --rpm"),
    (["modes", "--json"], "choose a model with --model"),
    (["steady", "--model", "flapwise", "--json"], "steady needs --model turbine"),
    (["modes", "--model", "flapwise", "--shear-exponent", "0.2", "--json"], "unrecognized arguments: --shear-exponent"),
    (["frobnicate"], "invalid choice"),
])
def test_bad_input_one_line_exit_2(capsys, argv, fragment):
    code, out, err = run(capsys, *argv)
    assert code == 2
    assert out == ""
    assert err.count("\n") == 1 and fragment in err


def test_python_m_engine_subprocess():
    """The real entry point: exit code 2 and a single stderr line, no traceback."""
    p = subprocess.run([sys.executable, "-m", "engine", "modes", "--model", "flapwise", "--method", "coleman",
                        "--rotor-speed", "nan", "--json"], capture_output=True, text=True, timeout=60)
    assert p.returncode == 2 and p.stdout == "" and len(p.stderr.strip().splitlines()) == 1
    p = subprocess.run([sys.executable, "-m", "engine", "modes", "--model", "flapwise", "--method", "coleman",
                        "--rotor-speed", "1.4", "--json"], capture_output=True, text=True, timeout=60)
    assert p.returncode == 0 and len(json.loads(p.stdout)["modes"]) == 5


def test_engine_does_not_import_gui_stack():
    code = "import engine, engine.cli.main, engine.methods.registry, engine.sweep.campbell, sys; " \
           "print([m for m in ('panel', 'holoviews', 'bokeh') if m in sys.modules])"
    p = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=60)
    assert p.stdout.strip() == "[]", p.stderr


def test_campbell_with_worker_processes_equals_serial(capsys):
    argv = ["campbell", "--model", "flapwise", "--method", "floquet", "--rotor-speeds", "0.5:2:4", "--json"]
    _, serial, _ = run(capsys, *argv)
    code, parallel, _ = run(capsys, *argv, "--workers", "2")
    assert code == 0 and json.loads(parallel) == json.loads(serial)


@pytest.mark.parametrize("argv, absent", [
    (["modes", "--model", "flapwise", "--json"],
     ("engine.models.turbine", "engine.models.openfast_lin", "engine.sysid", "engine.sweep", "engine.io")),
    (["campbell", "--model", "flapwise", "--rotor-speeds", "0.5:1:2", "--json"],
     ("engine.models.turbine", "engine.models.openfast_lin", "engine.sysid", "engine.io")),
    (["identify", "--model", "edgewise", "--record", "0.5", "--decay-revs", "1", "--json"],
     ("engine.models.turbine", "engine.models.openfast_lin", "engine.sweep")),
])
def test_a_command_imports_only_what_it_needs(argv, absent):
    """Start-up: the flapwise commands load neither the turbine, nor the OpenFAST reader, nor
    the identification (measured in benchmarks/bench_cli_startup.py)."""
    code = ("import contextlib, io, sys\nfrom engine.cli.main import main\n"
            f"with contextlib.redirect_stdout(io.StringIO()): rc = main({argv!r})\n"
            "print(rc, ' '.join(sorted(m for m in sys.modules if m.startswith('engine.'))))")
    p = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)
    rc, _, loaded = p.stdout.strip().partition(" ")
    assert rc == "0", p.stderr
    loaded = loaded.split()
    assert "engine.cli.main" in loaded
    for prefix in absent:
        assert not [m for m in loaded if m == prefix or m.startswith(prefix + ".")], prefix


def test_help_lists_the_commands(capsys):
    code, out, _ = run(capsys, "--help")
    assert code == 0 and all(c in out for c in ("modes", "campbell", "spectrum", "steady", "identify"))
    code, _, err = run(capsys)
    assert code == 2 and "give a command: modes, campbell, spectrum, steady, identify" in err


def test_modes_info_reports_the_method_diagnostics(capsys):
    """docs/cli.md: ``info`` has the Magnus step count (Floquet), the harmonic count (Hill) and the
    time-invariance error of A_B (0 for the isotropic rotor, > 0 for the anisotropic one)."""
    _, out, _ = run(capsys, "modes", "--model", "flapwise", "--method", "floquet", "--n-steps", "128", "--json")
    info = json.loads(out)["info"]
    assert info["n_steps"] == 128 and info["time_invariance_error"] < 1e-9
    _, out, _ = run(capsys, "modes", "--model", "flapwise", "--method", "hill", "--harmonics", "6",
                    "--blade-stiffness-factors", "1.1", "0.95", "0.95", "--json")
    info = json.loads(out)["info"]
    assert info["n_harmonics"] == 6 and info["time_invariance_error"] > 1e-3
