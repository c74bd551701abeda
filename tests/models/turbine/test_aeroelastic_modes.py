"""Modes of the linearised aeroelastic turbine: Coleman = Floquet when isotropic, aerodynamic
damping, anisotropy (shear, icing) in the harmonic spectra, CLI."""
import json

import numpy as np
import pytest

from engine.methods.registry import analyze
from engine.cli.main import main
from engine.core.coleman import isotropy_check
from engine.modal.labels import label_family
from engine.models.turbine.model import AERO_LAG_LABEL, TurbineModel

N_STEPS = 256


def _structural(result):
    return [m for m in result.modes if label_family(m.label) != AERO_LAG_LABEL]


@pytest.fixture(scope="module")
def iso_model():
    return TurbineModel(wind_speed=11.4, rpm=12.1, pitch=0.0, gravity=False, tilt=False)


@pytest.fixture(scope="module")
def iso_system(iso_model):
    return iso_model.system()


@pytest.fixture(scope="module")
def iso_results(iso_model, iso_system):
    # the model owns its labelling (OpenFAST names, energy shares, aero lag modes)
    col = analyze(iso_system, method="coleman", labelling=iso_model.labelling())
    flo = analyze(iso_system, method="floquet", n_steps=N_STEPS, labelling=iso_model.labelling())
    return col, flo


def test_isotropic_aeroelastic_system_is_time_invariant_in_mbc(iso_system):
    assert isotropy_check(iso_system).variation < 1e-10


def test_coleman_equals_floquet_isotropic(iso_results):
    col, flo = iso_results
    assert col.isotropic and flo.isotropic
    a, b = _structural(col), _structural(flo)
    assert len(a) == len(b) >= 12
    for ma, mb in zip(a, b):
        assert ma.label == mb.label
        assert mb.frequency_hz == pytest.approx(ma.frequency_hz, rel=1e-5)
        assert mb.damping_ratio == pytest.approx(ma.damping_ratio, rel=1e-4, abs=1e-6)


def test_aerodynamic_damping_pattern(iso_results):
    col, _ = iso_results
    by = {m.label: m for m in col.modes}
    for lab in ("1st flap BW", "1st flap FW"):
        assert by[lab].damping_ratio > 0.3, lab          # flap modes highly damped
    for lab in ("1st edge BW", "1st edge FW", "1st tower SS"):
        assert 0.0 < by[lab].damping_ratio < 0.05, lab   # edge and tower SS lightly damped
    assert "drivetrain" in by and "2nd flap BW" in by


def test_energy_labels_name_the_tower_fore_aft_mode(iso_results):
    res, _ = iso_results
    by = {m.label: m for m in res.modes}
    for lab in ("1st tower FA", "1st tower SS", "1st flap BW", "1st flap S", "1st flap FW", "1st edge BW",
                "1st edge FW", "drivetrain", "2nd flap BW", "2nd flap S", "2nd flap FW", "2nd tower FA"):
        assert lab in by, lab
    # tower fore-aft: aerodynamic damping of a few percent (structure alone: 1 %)
    assert 0.03 < by["1st tower FA"].damping_ratio < 0.2
    assert by["1st tower FA"].damping_ratio > 3 * by["1st tower SS"].damping_ratio


def test_aero_lag_modes_by_participation_factors(iso_results):
    """Lag modes are owned by the Oye states, structural modes by the structure, cleanly."""
    col, flo = iso_results
    for res in (col, flo):
        lag = [m for m in res.modes if label_family(m.label) == AERO_LAG_LABEL]
        assert lag
        assert min(m.first_order_share for m in lag) > 0.99
        assert max(m.first_order_share for m in _structural(res)) < 0.01
        assert min(m.damping_ratio for m in lag) > 0.5
        # no structural label is pushed to a repeat count by lag modes
        assert not any("(" in m.label for m in _structural(res) if "flap" in m.label and "1st" in m.label)
    lag = [m for m in col.modes if label_family(m.label) == AERO_LAG_LABEL]
    # the cyclic lag modes appear at 1P in multi-blade coordinates
    assert sum(abs(m.frequency_hz - col.rotor_speed / (2 * np.pi)) < 1e-3 for m in lag) >= 12


def _inertial_harmonic_energy(result, mode):
    idx = [i for i, s in enumerate(result.states) if s.is_position and not s.coordinate.is_blade]
    spec = np.abs(mode.physical_spectrum[:, idx]) ** 2
    return mode.harmonics, spec.sum(axis=1)


def test_shear_floquet_anisotropic_with_3p_harmonics():
    model = TurbineModel(wind_speed=11.4, rpm=12.1, pitch=0.0, gravity=False, shear_exponent=0.55)
    res = analyze(model.system(), method="floquet", n_steps=N_STEPS, labelling=model.labelling())
    assert not res.isotropic
    mode = next(m for m in res.modes if m.label == "1st tower SS")
    j, e = _inertial_harmonic_energy(res, mode)
    off = e[(j % 3) != 0].sum() / e.sum()
    assert off < 1e-6                          # inertial coordinates: only multiples of 3P
    assert e[(j != 0) & (j % 3 == 0)].sum() / e.sum() > 1e-8   # and they are present


def test_ice_floquet_anisotropic_with_all_harmonics():
    model = TurbineModel(wind_speed=11.4, rpm=12.1, pitch=0.0, gravity=False, tilt=False, ice_mass=2000.0)
    res = analyze(model.system(), method="floquet", n_steps=N_STEPS, labelling=model.labelling())
    assert not res.isotropic
    mode = next(m for m in res.modes if m.label == "1st tower SS")
    j, e = _inertial_harmonic_energy(res, mode)
    assert e[np.abs(j) == 1].sum() / e.sum() > 1e-6   # 1P side bands from the unbalanced rotor
    assert e[np.abs(j) == 2].sum() / e.sum() > 1e-8


def _run(capsys, argv):
    code = main(argv)
    out = capsys.readouterr()
    return code, out.out, out.err


def test_cli_steady_json(capsys):
    code, out, err = _run(capsys, ["steady", "--model", "turbine", "--wind-speed", "11.4", "--rpm", "12.1",
                                   "--pitch", "0", "--no-gravity", "--no-tilt", "--json"])
    assert code == 0, err
    doc = json.loads(out)
    for key in ("thrust", "torque", "power", "tip_flap_deflection", "tip_edge_deflection"):
        assert key in doc
    assert 5e5 < doc["thrust"] < 9e5 and 4.5e6 < doc["power"] < 6.5e6
    assert doc["power"] == pytest.approx(doc["torque"] * 12.1 * np.pi / 30)


@pytest.mark.parametrize("argv, word", [
    (["steady", "--model", "turbine", "--wind-speed", "-3", "--json"], "wind_speed"),
    (["steady", "--model", "turbine", "--wind-speed", "11", "--pitch", "95", "--json"], "pitch"),
    (["steady", "--model", "turbine", "--wind-speed", "11", "--pitch", "-11", "--json"], "pitch"),
    (["steady", "--model", "turbine", "--wind-speed", "11", "--ice-mass", "-1", "--json"], "ice_mass"),
    (["modes", "--model", "turbine", "--operating-point", "35", "--json"], "operating point"),
    (["campbell", "--model", "turbine", "--wind-speeds", "2:10:3", "--json"], "operating point"),
])
def test_cli_bad_input_exit_2(capsys, argv, word):
    code, out, err = _run(capsys, argv)
    assert code == 2 and out == ""
    assert word in err and len(err.strip().splitlines()) == 1


def test_cli_modes_structure_only(capsys):
    code, out, err = _run(capsys, ["modes", "--model", "turbine", "--operating-point", "8", "--no-aero",
                                   "--method", "coleman", "--json"])
    assert code == 0, err
    labels = [m["label"] for m in json.loads(out)["modes"]]
    assert "1st tower FA" in labels and "1st flap BW" in labels


def test_cli_campbell_over_wind_speed(capsys):
    code, out, err = _run(capsys, ["campbell", "--model", "turbine", "--wind-speeds", "6:18:3", "--method",
                                   "coleman", "--no-gravity", "--no-tilt", "--json"])
    assert code == 0, err
    doc = json.loads(out)
    assert doc["wind_speeds"] == [6.0, 12.0, 18.0]
    assert doc["isotropic"] == [True, True, True]
    # rotor speed from the schedule: below rated at 6 m/s, rated above
    assert doc["rotor_speeds"][0] < doc["rotor_speeds"][1] == pytest.approx(doc["rotor_speeds"][2], rel=1e-3)
    labels = [m["label"] for m in doc["modes"]]
    assert "1st tower FA" in labels and "1st edge BW" in labels


def test_cli_spectrum_shear_3p(capsys):
    code, out, err = _run(capsys, ["modes", "--model", "turbine", "--operating-point", "11.4",
                                   "--shear-exponent", "0.55", "--no-gravity", "--json"])
    assert code == 0, err
    modes = json.loads(out)["modes"]
    idx = next(i for i, m in enumerate(modes) if m["label"] == "1st tower SS")
    code, out, err = _run(capsys, ["spectrum", "--model", "turbine", "--operating-point", "11.4",
                                   "--shear-exponent", "0.55", "--no-gravity", "--mode", str(idx), "--json"])
    assert code == 0, err
    doc = json.loads(out)
    assert doc["isotropic"] is False
    amp = np.array(doc["coordinates"]["tower_ss1"]["amplitude"])
    j = np.array(doc["harmonics"])
    assert amp[j == 0][0] > 0.1
    assert np.all(amp[(j % 3) != 0] < 1e-3)
