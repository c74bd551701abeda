"""OpenFAST files through the public API and the CLI: mode labels, Campbell over operating points,
JSON documents and exit codes."""
import json
from pathlib import Path

import numpy as np
import pytest

from engine.cli.main import main
from engine.models import FlapwiseModel
from engine.models.openfast_lin import lin_campbell, lin_modes, load_lin_set, mbc_average_modes, periodic_system
from engine.modal.openfast_labels import coordinate_label, openfast_labeler
from engine.io.lin_writer import write_system_lin_files
from engine.core.validation import InputError

DATA = Path(__file__).resolve().parents[2] / "engine" / "data" / "openfast-lin"
MAIN = [str(DATA / "5MW_Land_Lin_Rotating" / f"Main.{i}.lin") for i in (1, 12, 24)]
WS03 = [str(DATA / "ws00_ws03" / f"ws03.0.{i}.lin") for i in (1, 13, 34)]


def _run(capsys, *argv):
    code = main(list(argv))
    out, err = capsys.readouterr()
    return code, out, err


def test_labels_from_coordinate_names():
    assert coordinate_label("tower_fa1") == "1st tower FA"
    assert coordinate_label("tower_ss2") == "2nd tower SS"
    assert coordinate_label("flap2") == "2nd flap" and coordinate_label("edge1") == "1st edge"
    assert openfast_labeler("flap1:BW", 1) == "1st flap BW"
    # the coordinate carries the ordinal: a second drivetrain mode is named by the labelling's
    # assignment (engine.modal.labels), never "drivetrain (2)"
    assert openfast_labeler("drivetrain", 2) == "drivetrain"
    # standstill: standing cyclic patterns instead of whirl
    assert openfast_labeler("edge1:vertical", 1) == "1st edge vertical"
    assert openfast_labeler("flap1:tilt", 1) == "1st flap tilt"


def test_mbc_average_modes_on_rotating_set():
    r = mbc_average_modes(load_lin_set(MAIN))
    assert r.method == "mbc-average" and not r.exact and "averaged" in r.message
    labels = [m.label for m in r.modes]
    assert labels[:5] == ["1st flap BW", "1st flap S", "1st flap FW", "1st edge BW", "1st edge FW"]
    # OpenFAST's natural frequencies in info, the engine's damped frequencies in the modes
    nat = np.array(r.diagnostics.natural_frequencies_hz)
    np.testing.assert_allclose(nat[:3], [0.5878, 0.7225, 0.8416], atol=5e-5)
    np.testing.assert_allclose(r.frequencies_hz[:3], [0.4560, 0.6148, 0.7558], atol=5e-5)
    bw = r.modes[0].amplitudes
    assert bw["flap1:BW"] == 1.0 and bw["flap1:FW"] < 0.05
    assert r.multiblade_names[1:4] == ["flap1:a0", "flap1:a1", "flap1:b1"]


def test_isotropic_mbc_average_is_exact_and_equals_floquet(tmp_path):
    system = FlapwiseModel().system(1.0)
    s = load_lin_set(write_system_lin_files(system, tmp_path, [0.1, 2.2, 4.3]))
    avg = mbc_average_modes(s)
    flo = lin_modes(s, "floquet")
    assert avg.exact and avg.isotropic
    np.testing.assert_allclose(avg.eigenvalues, flo.eigenvalues, rtol=1e-9)
    assert [m.label for m in avg.modes] == [m.label for m in flo.modes]


def test_campbell_over_operating_points(tmp_path):
    # three rotor speeds of the anisotropic flapwise model, one directory per operating point
    for k, om in enumerate((0.8, 1.0, 1.2)):
        system = FlapwiseModel(blade_stiffness_factors=(1.1, 0.95, 0.95)).system(om)
        write_system_lin_files(system, tmp_path / f"op{k}", 2 * np.pi * np.arange(8) / 8, basename=f"op{k}")
    c = lin_campbell(str(tmp_path), method="floquet")
    assert c.parameter == "rotor_speed"  # the sets differ in rotor speed only
    np.testing.assert_allclose(c.rotor_speeds, [0.8, 1.0, 1.2])
    assert c.eigenvalues.shape == (5, 3) and not np.isnan(c.eigenvalues).any()
    # tracks keep their identity: each track equals the direct Floquet result at each speed
    from engine.methods.registry import analyze
    for p, om in enumerate((0.8, 1.0, 1.2)):
        direct = analyze(FlapwiseModel(blade_stiffness_factors=(1.1, 0.95, 0.95)).system(om), "floquet")
        np.testing.assert_allclose(np.sort_complex(c.eigenvalues[:, p]), np.sort_complex(direct.eigenvalues),
                                   rtol=1e-8)
    assert set(c.labels) == {"flap BW", "flap S", "flap FW", "nacelle yaw", "tilt"}


def test_campbell_ws_sets_from_case_names():
    c = lin_campbell(str(DATA / "ws00_ws03"))
    assert c.parameter == "wind_speed"
    np.testing.assert_allclose(c.values, [0.0, 3.0])
    assert c.labels[0] == "1st tower SS"
    np.testing.assert_allclose(c.frequency_hz[0], [0.3141, 0.3140], atol=1e-4)


def test_cli_modes_mbc_average_json(capsys):
    code, out, err = _run(capsys, "modes", "--lin", *MAIN, "--method", "mbc-average", "--json")
    assert code == 0 and err == ""
    doc = json.loads(out)
    assert doc["model"] == "openfast" and doc["method"] == "mbc-average"
    assert doc["rotor_speed"] == pytest.approx(0.9425)
    assert doc["modes"][0]["label"] == "1st flap BW"
    assert doc["modes"][0]["damping_ratio"] == pytest.approx(0.6311, abs=5e-5)
    assert set(doc["modes"][0]["amplitudes"]) >= {"gen_azimuth", "flap1:S", "flap1:BW", "flap1:FW", "edge1:BW"}


def test_cli_modes_floquet_reports_sampling_note(capsys):
    code, out, _ = _run(capsys, "modes", "--lin", *WS03, "--method", "floquet", "--json")
    assert code == 0
    doc = json.loads(out)
    assert "too uneven for 1 harmonic" in doc["message"]
    assert len(doc["modes"]) == 14


def test_cli_campbell_lin_dir(capsys):
    code, out, _ = _run(capsys, "campbell", "--lin-dir", str(DATA / "ws00_ws03"), "--method", "mbc-average", "--json")
    assert code == 0
    doc = json.loads(out)
    assert doc["wind_speeds"] == [0.0, 3.0] and len(doc["modes"]) == 14


@pytest.mark.parametrize("argv,message", [
    (["modes", "--lin", "missing.lin", "--json"], "cannot read linearisation file"),
    (["modes", "--lin", str(DATA / "Standstill.1.lin"), "--method", "floquet", "--json"], "needs a rotating rotor"),
    (["modes", "--lin", *MAIN, "--method", "nonsense", "--json"], "unknown method 'nonsense'"),
    (["modes", "--lin", *MAIN, "--rpm", "9", "--json"], "rotor speed comes from the .lin files"),
    (["modes", "--lin", *MAIN, "--method", "floquet", "--lin-harmonics", "2", "--json"], "needs at least 5"),
    (["campbell", "--lin", *MAIN, "--json"], "needs --lin-dir"),
])
def test_cli_bad_input_exit_2(capsys, argv, message):
    code, out, err = _run(capsys, *argv)
    assert code == 2 and out == ""
    assert message in err and err.count("\n") == 1 and "Traceback" not in err


def test_cli_bad_file_exit_2(capsys, tmp_path):
    lines = Path(MAIN[0]).read_text().splitlines()
    i = lines.index("A: 20 x 20") + 15
    lines[i] = lines[i].replace("E+00", "x+00", 1)
    bad = tmp_path / "bad.1.lin"
    bad.write_text("\n".join(lines))
    code, out, err = _run(capsys, "modes", "--lin", str(bad), "--method", "mbc-average", "--json")
    assert code == 2 and out == "" and "bad.1.lin, line" in err and "is not a number" in err


def test_periodic_system_states_for_engine():
    ps = periodic_system(load_lin_set(MAIN))
    blade = [s for s in ps.states if s.coordinate.is_blade]
    assert {s.coordinate.local for s in blade} == {"flap1", "edge1", "flap2"}
    assert {s.order for s in ps.states} == {0, 1}
    with pytest.raises(InputError):
        lin_modes(load_lin_set(MAIN), "mbc-average", fit_harmonics=1)
