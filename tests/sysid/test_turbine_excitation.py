"""Point-force excitation of the linearised aeroelastic turbine (engine/sysid/turbine_excitation.py):
virtual-work input vector against independent code paths and hand limits, input errors, and the
identification chain (excitation, free decay, PFA with Coleman post-processing) against the
engine's Coleman/Floquet results for the same system (isotropic and in shear)."""
import json
import math

import numpy as np
import pytest

from engine.cli.main import main
from engine.sysid import Excitation, identify, simulate_system
from engine.sysid.turbine_excitation import (TurbineExcitation, _generalised_force_direct, force_input, force_keys,
                                       simulate_turbine)
from engine.models.turbine.model import TurbineModel
from engine.core.validation import InputError

# Record used for identification: 2 revolutions of excitation, free decay from 0.5 to 2 revolutions
# after the switch-off, 32 samples per revolution. rtol 1e-6 gives the same identified frequencies
# and damping ratios to 5 digits as 1e-8 (measured) at half the cost.
SIM = dict(decay_revolutions=2.0, samples_per_revolution=32, rtol=1e-6)
WINDOW = dict(revolutions=1.5, start_revolutions=0.5)
RANK = 16
TOWER_SS = ("tower_ss", {"tower_top_ss": 1e4}, 0.3186)     # N, Hz (near the 1st tower SS mode)
EDGE = ("edge", {"tip_edge_1": 1e4}, 1.11)                  # rotating-frame frequency of the edge whirls


@pytest.fixture(scope="module")
def iso():
    model = TurbineModel.operating_point(11.4, gravity=False, tilt=False)
    return model, model.system()


@pytest.fixture(scope="module")
def tilted_structure():
    """Structure only, with shaft tilt and gravity (rotating force directions with tilt)."""
    return TurbineModel.operating_point(11.4, aero=False)


def _names(model):
    return [c.name for c in model.structure.coordinates]


# --------------------------------------------------------------------------------------------------
def test_tower_top_force_maps_to_the_tower_mode_top_values(iso):
    model, system = iso
    names = _names(model)
    b = force_input(model, {"tower_top_fa": 2.0e4, "tower_top_ss": -3.0e4}, system)
    q = b.generalised_force(np.array([0.0, 1.3, 4.0]))
    basis = model.structure.basis
    # the tower modes are scaled to unit tower-top displacement: Q = F * top value, constant in psi
    assert q[:, names.index("tower_fa1")] == pytest.approx([2.0e4] * 3, rel=1e-12)
    assert q[:, names.index("tower_ss1")] == pytest.approx([-3.0e4] * 3, rel=1e-12)
    assert q[0, names.index("tower_fa2")] == pytest.approx(2.0e4 * basis.tower_top_value["fa"][1], rel=1e-12)
    blades = [i for i, c in enumerate(model.structure.coordinates) if c.is_blade]
    assert np.abs(q[:, blades]).max() == 0.0
    assert np.abs(q[:, names.index("drivetrain")]).max() == 0.0


def test_input_vector_is_inverse_mass_times_generalised_force_in_the_velocity_rows(iso):
    model, system = iso
    b = force_input(model, {"tip_edge_2": 5e3, "tip_flap_3": -2e3, "tower_top_ss": 1e4}, system)
    psi = np.array([0.2, 2.5, 5.7])
    v = b(psi)
    assert v.shape == (3, system.n_states)
    n = model.structure.n
    m = model.structure.mck(psi)[0]
    q = b.generalised_force(psi)
    assert np.einsum("pij,pj->pi", m, v[:, n:2 * n]) == pytest.approx(q, rel=1e-10, abs=1e-9)
    assert np.abs(v[:, :n]).max() == 0.0            # position rows
    assert np.abs(v[:, 2 * n:]).max() == 0.0        # Oye separation states
    assert system.states[n].order == 1 and system.states[2 * n].order is None


def test_fourier_form_equals_direct_virtual_work_off_grid_with_tilt(tilted_structure):
    model = tilted_structure
    forces = {"tip_flap_1": 1e3, "tip_edge_2": -2e3, "tip_edge_3": 5e2, "tower_top_fa": 3e3}
    b = force_input(model, forces)
    psi = np.array([0.123, 1.7, 3.33, 5.9])
    direct = _generalised_force_direct(model.structure, forces, psi)
    assert b.generalised_force(psi) == pytest.approx(direct, rel=1e-12, abs=1e-9)


def test_tip_forces_against_the_tip_deflection_and_torque(iso):
    """Virtual work on the blade's own coordinates equals the tip deflection per unit coordinate
    (AeroelasticModel.tip_deflection, an independent code path); the drivetrain gets the torque
    of an edgewise tip force divided by the tip radius (its coordinate is arc length at the tip):
    Q_dt = -F cos(precone); blades are 120 degrees apart (isotropic structure)."""
    model, system = iso
    names = _names(model)
    t = model.structure.turbine
    tip = model.aeroelastic.tip_deflection(np.eye(model.structure.n))          # (n, B, 2): per unit q_k
    for d, col in (("flap", 0), ("edge", 1)):
        for j in (1, 2, 3):
            q = force_input(model, {f"tip_{d}_{j}": 1.0}, system).generalised_force(np.array([0.7]))[0]
            own = [names.index(f"{c}_{j}") for c in ("flap1", "edge1", "flap2")]
            assert q[own] == pytest.approx(tip[own, j - 1, col], rel=1e-9, abs=1e-12)
            others = [i for i, c in enumerate(model.structure.coordinates) if c.is_blade and c.blade != j]
            assert np.abs(q[others]).max() == 0.0
            if d == "edge":
                assert q[names.index("drivetrain")] == pytest.approx(-math.cos(t.precone), rel=1e-9)
    q1 = force_input(model, {"tip_edge_1": 1.0}, system).generalised_force(np.array([0.4 + 2 * np.pi / 3]))[0]
    q2 = force_input(model, {"tip_edge_2": 1.0}, system).generalised_force(np.array([0.4]))[0]
    inertial = [i for i, c in enumerate(model.structure.coordinates) if not c.is_blade]
    assert q2[inertial] == pytest.approx(q1[inertial], rel=1e-9, abs=1e-9)
    # edge force at blade 1 pointing down (psi = 0) is along -y: pushes the tower top sideways
    # through the tower-top rotation (lever arm below the top) and the translation
    assert abs(q1[names.index("tower_ss1")]) > 0


def test_force_input_errors_name_the_parameter(iso):
    model, system = iso
    with pytest.raises(InputError, match=r"unknown force name\(s\) 'tip_edge_4', 'tower_fa'.*tip_flap_1"):
        force_input(model, {"tip_edge_4": 1.0, "tower_fa": 1.0, "tip_flap_1": 1.0}, system)
    with pytest.raises(InputError, match=r"force 'tip_flap_2' \(N\) must be a finite number"):
        force_input(model, {"tip_flap_2": float("nan")}, system)
    with pytest.raises(InputError, match="force 'tower_top_ss' .* must be a number"):
        force_input(model, {"tower_top_ss": "big"}, system)
    with pytest.raises(InputError, match="non-empty dict"):
        force_input(model, {}, system)
    assert force_keys()[:2] == ("tip_flap_1", "tip_edge_1") and force_keys()[-1] == "tower_top_ss"


def test_simulation_errors(iso):
    model, system = iso
    with pytest.raises(InputError, match="excitation frequency_hz must be >= 0"):
        TurbineExcitation({"tower_top_ss": 1.0}, -1.0)
    with pytest.raises(InputError, match="excitation revolutions must be > 0"):
        TurbineExcitation({"tower_top_ss": 1.0}, 0.3, revolutions=0.0)
    with pytest.raises(InputError, match="must be an integer"):
        simulate_turbine(model, TurbineExcitation({"tower_top_ss": 1.0}, 0.3, revolutions=1.01),
                         samples_per_revolution=32, system=system)
    with pytest.raises(InputError, match="unknown blade coordinate 'edge'; choose one of flap1, edge1, flap2"):
        simulate_turbine(model, TurbineExcitation({"tower_top_ss": 1.0}, 0.3, revolutions=1.0),
                         blade_coordinate="edge", system=system)
    with pytest.raises(InputError, match="unknown force name"):
        simulate_turbine(model, TurbineExcitation({"tip_edge": 1.0}, 0.3, revolutions=1.0), system=system)


# --------------------------------------------------------------------------------------------------
def _simulate(model, system, case):
    _, forces, f = case
    return simulate_turbine(model, TurbineExcitation(forces, f, revolutions=2.0), system=system, **SIM)


def _closest(identified, reference_mode):
    """Identified mode nearest (in the complex plane) to a reference mode."""
    lam = reference_mode.eigenvalue
    lam = complex(lam.real, abs(lam.imag))
    return min(identified.modes, key=lambda m: abs(m.eigenvalue - lam))


def _check(identified, reference, labels, rel_f, rel_zeta):
    by = {m.label: m for m in reference.modes}
    out = {}
    for lab in labels:
        ref = by[lab]
        got = _closest(identified, ref)
        assert got.frequency_hz == pytest.approx(ref.frequency_hz, rel=rel_f), lab
        assert got.damping_ratio == pytest.approx(ref.damping_ratio, rel=rel_zeta), lab
        out[lab] = (got.frequency_hz, got.damping_ratio, ref.frequency_hz, ref.damping_ratio)
    return out


@pytest.fixture(scope="module")
def iso_records(iso):
    model, system = iso
    return {case[0]: _simulate(model, system, case) for case in (TOWER_SS, EDGE)}


def test_simulated_record_layout_and_switch_off(iso, iso_records):
    model, system = iso
    sim = iso_records["tower_ss"]
    rec = sim.record
    assert rec.names == ("edge1_1", "edge1_2", "edge1_3", "tower_fa1", "tower_fa2", "tower_ss1", "tower_ss2",
                         "drivetrain")
    assert rec.blade_names == ("edge1_1", "edge1_2", "edge1_3") and rec.blade_coordinate == "edge1"
    assert sim.decay_start == 64 and rec.n_samples == 64 + 64 + 1
    assert np.allclose(np.diff(rec.time), rec.period / 32)
    assert rec.psi == pytest.approx(model.rotor_speed * rec.time)
    # the resonant tower-top side-side force drives the tower side-side coordinate most
    rms = np.sqrt(np.mean(rec.values ** 2, axis=1))
    assert rec.names[int(np.argmax(rms[3:])) + 3] == "tower_ss1"


def test_forced_response_equals_the_generalised_force_route_of_simulate_system():
    """Structure only, isotropic: the tower-top force has a constant generalised force Q, so
    simulate_system's own route (f0 = Q, cos(h psi) with h = 2 pi f / Omega, its own switch-off)
    is an independent check of the exciter oscillator and the two-piece integration."""
    model = TurbineModel.operating_point(11.4, aero=False, gravity=False, tilt=False)
    system = model.system()
    forces, f = {"tower_top_ss": 1e4, "tower_top_fa": -5e3}, 0.3186
    mine = simulate_turbine(model, TurbineExcitation(forces, f, revolutions=1.5), decay_revolutions=1.0,
                            samples_per_revolution=32, system=system, rtol=1e-10)
    q = force_input(model, forces, system).generalised_force(np.array([0.0]))[0]
    ref = simulate_system(system, Excitation(tuple(q), harmonic=2 * np.pi * f / model.rotor_speed,
                                             revolutions=1.5), blade_coordinate="edge1", decay_revolutions=1.0,
                          samples_per_revolution=32, rtol=1e-10)
    assert mine.record.names == ref.record.names and mine.decay_start == ref.decay_start == 48
    scale = np.abs(ref.record.values).max()
    assert scale > 1e-3                                      # m: a real response
    assert np.abs(mine.record.values - ref.record.values).max() < 1e-7 * scale


def test_isotropic_identification_matches_coleman_and_floquet(iso, iso_records):
    """Tower SS from the tower-top side-side force, 1st edge BW/FW (and tower SS) from an
    edgewise tip force on blade 1: PFA with CPP on 1.5 revolutions of free decay, rank 16."""
    model, system = iso
    coleman = model.modes("coleman")
    floquet = model.modes("floquet")
    ss = identify(iso_records["tower_ss"].free_decay(**WINDOW), "pfa-cpp", RANK)
    edge = identify(iso_records["edge"].free_decay(**WINDOW), "pfa-cpp", RANK)
    # measured: directly excited modes within 1e-5 in frequency and 0.1 % in damping ratio
    for ref in (coleman, floquet):
        _check(ss, ref, ["1st tower SS"], 2e-4, 0.01)
        _check(edge, ref, ["1st edge BW", "1st edge FW"], 2e-4, 0.01)
        _check(edge, ref, ["1st tower SS"], 1e-3, 0.02)
    # drivetrain and the well damped tower fore-aft mode come out too (edge excitation)
    _check(edge, coleman, ["drivetrain", "1st tower FA"], 1e-2, 0.10)


def test_identification_in_shear_matches_floquet():
    """Shear exponent 0.2 (periodic system): CPP treats the multi-blade signals as time-invariant;
    the lightly damped modes still match the Floquet modal frequencies and damping."""
    model = TurbineModel.operating_point(11.4, shear_exponent=0.2, gravity=False, tilt=False)
    system = model.system()
    assert not model.is_isotropic
    floquet = model.modes("floquet")
    ss = identify(_simulate(model, system, TOWER_SS).free_decay(**WINDOW), "pfa-cpp", RANK)
    edge = identify(_simulate(model, system, EDGE).free_decay(**WINDOW), "pfa-cpp", RANK)
    # measured: 1e-4 in frequency and 0.05 % in damping ratio (acceptance 1 % and 10 %)
    _check(ss, floquet, ["1st tower SS"], 1e-3, 0.02)
    _check(edge, floquet, ["1st edge BW", "1st edge FW"], 1e-3, 0.02)


# --------------------------------------------------------------------------------------------------
def test_cli_identify_turbine_edge_excitation(iso, capsys):
    """``identify --model turbine``: edgewise tip force at the blade edge frequency (default), JSON
    modes match the Coleman edge whirl modes."""
    model, _ = iso
    code = main(["identify", "--model", "turbine", "--operating-point", "11.4", "--no-gravity", "--no-tilt",
                 "--excitation", "edge", "--excitation-revs", "1.5", "--decay-revs", "1.5",
                 "--samples-per-rev", "32", "--method", "pfa-cpp", "--rank", "16", "--json"])
    out = capsys.readouterr()
    assert code == 0, out.err
    doc = json.loads(out.out)
    exc = doc["excitation"]
    assert exc["force"] == "tip_edge_1" and exc["amplitude_n"] == 1e4
    assert exc["frequency_hz"] == pytest.approx(model.structure.basis.blade_frequencies_hz[1])
    assert doc["signals"][:3] == ["a0", "a1", "b1"] and doc["record_revolutions"] == pytest.approx(1.0, abs=0.05)
    assert doc["operating_point"]["isotropic"] is True
    freqs = np.array([m["frequency_hz"] for m in doc["modes"]])
    assert np.all(np.diff(freqs) >= 0)
    coleman = {m.label: m for m in model.modes("coleman").modes}
    for lab in ("1st edge BW", "1st edge FW"):
        ref = coleman[lab]
        got = doc["modes"][int(np.argmin(np.abs(freqs - ref.frequency_hz)))]
        assert got["frequency_hz"] == pytest.approx(ref.frequency_hz, rel=1e-3), lab
        assert got["damping_ratio"] == pytest.approx(ref.damping_ratio, rel=0.02), lab


@pytest.mark.parametrize("argv, message", [
    (["--model", "turbine", "--operating-point", "11.4", "--excitation", "twr"],
     "unknown --excitation 'twr'; choose one of tower-ss, tower-fa, edge, flap"),
    (["--model", "edgewise", "--excitation", "edge"], "--excitation is only used with --model turbine"),
    (["--model", "turbine"], "needs --wind-speed WS"),
    (["--model", "turbine", "--operating-point", "11.4", "--excitation-revs", "1.01"], "must be an integer"),
    (["--model", "turbine", "--operating-point", "11.4", "--blade-coordinate", "edge"],
     "unknown blade coordinate 'edge'"),
    (["--model", "turbine", "--operating-point", "11.4", "--excitation-frequency", "-1"],
     "--excitation-frequency must be >= 0 Hz"),
    (["--model", "turbine", "--operating-point", "11.4", "--nonlinear-damping", "1", "1"],
     "only defined for --model edgewise"),
])
def test_cli_identify_turbine_bad_input_exits_2(argv, message, capsys):
    code = main(["identify", *argv, "--json"])
    out = capsys.readouterr()
    assert code == 2 and out.out == ""
    assert message in out.err and len(out.err.strip().splitlines()) == 1
