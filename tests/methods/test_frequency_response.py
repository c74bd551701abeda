"""Frequency response (harmonic transfer function) against a brute-force time simulation, side bands
of isotropic and anisotropic rotors, peak attribution and the bounds on the work."""
import numpy as np
import pytest

from engine.core.validation import InputError
from engine.methods import forced_response as fr_module
from engine.methods.forced_response import force_input, hill_expansion, output_specs, pole_residues
from engine.methods.frequency_response import MAX_FREQUENCIES, frequency_response, output_names
from engine.methods.hill import hill_matrix
from engine.methods.registry import analyze
from engine.core.fourier import harmonic_coefficients
from engine.models import EdgewiseModel, FlapwiseModel
from tests.oracles.steady_harmonic_simulation import simulate_harmonics

ANISO = (1.1, 0.95, 0.95)
OMEGA = 1.4


def _compare(system, forces, numerators, q, n_windows):
    """Every harmonic |j| <= 8 of every position coordinate: HTF versus the simulation's last window,
    relative to the coordinate's largest harmonic; returns (worst error, worst window change)."""
    sim = simulate_harmonics(system, forces, numerators, q, n_windows)
    f_hz = np.asarray(numerators) / q * system.rotor_speed / (2 * np.pi)
    names = [c.name for c in system.coordinates]
    res = frequency_response(system, forces, names, f_hz, n_harmonics=12, modes=())
    keep = np.isin(res.harmonics, sim.harmonics)
    worst = change = 0.0
    for i, name in enumerate(names):
        htf = res.output(name).coefficients[:, keep]           # (A, J)
        ref = sim.last[:, :, i]
        top = np.abs(ref).max(axis=1, keepdims=True)
        worst = max(worst, float((np.abs(htf - ref) / top).max()))
        change = max(change, float((np.abs(sim.previous[:, :, i] - ref) / top).max()))
    return worst, change, sim


@pytest.mark.slow
@pytest.mark.parametrize("factors", [(1.0, 1.0, 1.0), ANISO])
def test_harmonic_transfer_function_matches_time_simulation_flapwise(factors):
    """Tilt moment plus a flap moment on blade 2 (summed inputs: an inertial and a rotating-frame
    input), three excitation frequencies w = (a/4) Omega, blade damping raised fivefold so the
    transients decay within 32 windows of 4 revolutions (the window change shows they have)."""
    system = FlapwiseModel(blade_stiffness_factors=factors, c_b=5e5).system(OMEGA)
    worst, change, sim = _compare(system, {"tilt": 1e6, "theta_2": 3e5}, [9, 15, 27], 4, n_windows=32)
    assert change < 1e-6
    assert worst < 1e-4
    # the side bands are there in the simulation too: the blade input reaches tilt at w +/- Omega
    tilt = np.abs(sim.last[:, :, 3])
    assert (tilt[:, sim.harmonics != 0].max(axis=1) / tilt.max(axis=1) > 1e-3).all()


@pytest.mark.slow
def test_harmonic_transfer_function_matches_time_simulation_edgewise():
    """Edgewise model (non-dimensional, Omega = 1 rad/s): force on blade 1 only, tower damping raised."""
    system = EdgewiseModel(c_t=40.0, c_b=0.5).system()
    worst, change, _ = _compare(system, {"theta_1": 1.0}, [1, 3, 5], 4, n_windows=20)
    assert change < 1e-6
    assert worst < 1e-4


@pytest.mark.parametrize("coleman", [True, False])
def test_isotropic_rotor_has_no_side_bands_in_inertial_and_multiblade_outputs(coleman):
    """Inertial input on an isotropic rotor: the multi-blade system is time-invariant, so inertial and
    multi-blade outputs answer at the input frequency only (also when expanded in the rotating-frame
    coordinates, where the side bands cancel only numerically); the blade coordinate answers at
    w +/- Omega (the rotating frame)."""
    system = FlapwiseModel().system(OMEGA)
    ex = hill_expansion(system, 12, coleman=coleman)
    names = ["tilt", "yaw", "theta_1"] + (["flap:a0", "flap:a1", "flap:b1"] if coleman else [])
    pr = pole_residues(ex, force_input(system, {"tilt": 1.0}), output_specs(ex, names))
    y = np.abs(pr.evaluate(2 * np.pi * np.linspace(0.2, 2.3, 211)))   # (F, O, J)
    j = pr.harmonics
    for i, name in enumerate(names):
        top = y[:, i, :].max()
        if name == "theta_1":
            assert y[:, i, np.abs(j) == 1].max() > 0.1 * top
            assert y[:, i, np.abs(j) != 1].max() < 1e-8 * top
        else:
            assert y[:, i, j != 0].max() < 1e-8 * top, name


def test_anisotropic_rotor_has_side_bands():
    system = FlapwiseModel(blade_stiffness_factors=ANISO).system(OMEGA)
    res = frequency_response(system, ["tilt"], ["tilt", "flap:a1"], [0.6, 1.2], modes=())
    for o in res.outputs:
        side = o.amplitude[:, res.harmonics != 0].max(axis=1) / o.amplitude[:, res.harmonics == 0][:, 0]
        assert (side > 1e-3).all()


def test_pole_residue_form_equals_direct_hill_solve():
    """The class-shifted modal sum of the multi-blade expansion equals solving the physical Hill
    system (i w I - A_hat) X = b_hat at each frequency (no diagonalisation, no Coleman)."""
    system = FlapwiseModel(blade_stiffness_factors=ANISO).system(OMEGA)
    n_h = 14
    b = force_input(system, {"tilt": 1.0, "theta_3": 0.5})
    res = frequency_response(system, {"tilt": 1.0, "theta_3": 0.5}, system.state_names, [0.31, 0.86, 1.7],
                             n_harmonics=n_h, modes=())
    psi = 2 * np.pi * np.arange(128) / 128
    a_hat = hill_matrix(harmonic_coefficients(system.state_matrix(psi), 2 * n_h), n_h, OMEGA)
    bc = harmonic_coefficients(b(psi), n_h)
    b_hat = np.concatenate([bc[r] for r in range(-n_h, n_h + 1)])
    n = system.n_states
    for fi, f in enumerate(res.frequencies_hz):
        x = np.linalg.solve(1j * 2 * np.pi * f * np.eye(a_hat.shape[0]) - a_hat, b_hat).reshape(2 * n_h + 1, n)
        for si, name in enumerate(system.state_names):
            got = res.output(name).coefficients[fi]
            ref = x[:, si]
            mid = np.abs(np.arange(-n_h, n_h + 1)) <= 6   # away from both truncations
            assert np.abs(got[mid] - ref[mid]).max() < 1e-7 * np.abs(ref).max()


def test_peak_attribution_of_the_anisotropic_flapwise_rotor():
    """1.1/0.95/0.95 at 1.4 rad/s, tilt moment to tilt: the modal peaks and the side bands at
    omega_k + n Omega; each peak lies where its stated mode and harmonic say."""
    system = FlapwiseModel(blade_stiffness_factors=ANISO).system(OMEGA)
    modes = analyze(system, "floquet")
    res = frequency_response(system, ["tilt"], ["tilt"], np.linspace(0.2, 2.3, 2101), modes=modes)
    texts = [p.text for p in res.peaks]
    assert texts == ["0.415 Hz = 1st FW flap - 2P", "0.447 Hz = 1st BW flap", "0.525 Hz = 1st S flap - 1P",
                     "0.86 Hz = 1st FW flap", "0.892 Hz = 1st BW flap + 2P", "0.971 Hz = 1st S flap + 1P",
                     "1.14 Hz = 1st tilt - 2P", "1.46 Hz = 1st yaw", "1.59 Hz = 1st tilt", "2.03 Hz = 1st tilt + 2P"]
    for p in res.peaks:
        m = modes.modes[p.mode_index]
        expected = p.resonance.sign * m.frequency_hz + p.harmonic * OMEGA / (2 * np.pi)
        bandwidth = abs(m.sigma) / (2 * np.pi)
        assert p.resonance.frequency_hz == pytest.approx(expected, abs=1e-6)
        assert abs(p.frequency_hz - expected) < 1.5 * bandwidth + 1e-3
    # the 2P side band of the first forward whirl is the example: 0.41 Hz
    fw = [p for p in res.peaks if p.label == "1st FW flap" and p.harmonic == -2][0]
    assert fw.frequency_hz == pytest.approx(0.415, abs=2e-3)


def test_isotropic_rotor_shows_only_the_modal_peaks():
    system = FlapwiseModel().system(OMEGA)
    modes = analyze(system, "floquet")
    res = frequency_response(system, ["tilt"], ["tilt", "theta_1"], np.linspace(0.2, 2.3, 2101), modes=modes)
    assert {r.harmonic for r in res.resonances} == {0} and all(r.sign == 1 for r in res.resonances)
    assert [p.label for p in res.peaks_of("tilt")] == ["1st BW flap", "1st FW flap", "1st yaw", "1st tilt"]
    assert all(not p.resonance.is_side_band for p in res.peaks)


def test_rms_is_the_time_rms_of_the_multi_harmonic_response():
    system = FlapwiseModel(blade_stiffness_factors=ANISO).system(OMEGA)
    f = 0.37  # not a multiple of Omega / 2: all response frequencies distinct
    res = frequency_response(system, ["yaw"], ["theta_1"], [f], modes=())
    o = res.output("theta_1")
    t = np.linspace(0, 4000, 400001)
    y = np.real(np.exp(1j * np.outer(t, 2 * np.pi * res.response_frequencies_hz()[0])) @ o.coefficients[0])
    assert o.rms[0] == pytest.approx(np.sqrt(np.mean(y ** 2)), rel=1e-3)


def test_unknown_names_list_the_valid_ones():
    system = FlapwiseModel().system(OMEGA)
    with pytest.raises(InputError, match=r"unknown input coordinate 'mast'; choose one of theta_1, theta_2, "
                                         r"theta_3, tilt, yaw$"):
        frequency_response(system, ["mast"], ["tilt"], [1.0], modes=())
    with pytest.raises(InputError, match=r"unknown output coordinate 'mast'; choose one of theta_1, .*flap:a1"):
        frequency_response(system, ["tilt"], ["mast"], [1.0], modes=())
    assert "flap:b1" in output_names(system) and "tilt_dot" in output_names(system)


def test_work_is_bounded_before_allocation(monkeypatch):
    system = FlapwiseModel(blade_stiffness_factors=ANISO).system(OMEGA)
    with pytest.raises(InputError, match=f"1 to {MAX_FREQUENCIES} excitation frequencies"):
        frequency_response(system, ["tilt"], ["tilt"], np.zeros(MAX_FREQUENCIES + 1), modes=())
    with pytest.raises(InputError, match=r"harmonics must be an integer in \[0, 40\], got 41"):
        hill_expansion(system, 41)
    with pytest.raises(InputError, match=r"frequencies must be finite and in \[0, 10000\] Hz"):
        frequency_response(system, ["tilt"], ["tilt"], [-1.0], modes=())

    def no_eig(*a, **k):
        raise AssertionError("diagonalised a refused hypermatrix")

    monkeypatch.setattr(fr_module, "MAX_HYPERMATRIX_SIZE", 200)
    monkeypatch.setattr(fr_module.scipy.linalg, "eig", no_eig)
    with pytest.raises(InputError, match=r"hypermatrix of size 250 \(25 harmonic blocks x 10 states\), above the "
                                         r"limit 200; use at most 9 harmonics"):
        hill_expansion(system, 12)


def test_default_truncation_keeps_the_hypermatrix_small():
    iso = hill_expansion(FlapwiseModel().system(OMEGA))
    aniso = hill_expansion(FlapwiseModel(blade_stiffness_factors=ANISO).system(OMEGA))
    assert (iso.step, iso.size, iso.n_harmonics) == (0, 10, 12)      # time-invariant in multi-blade form
    assert (aniso.step, aniso.size, aniso.n_harmonics) == (1, 250, 12)


def test_a_nearly_defective_expansion_carries_a_warning(monkeypatch):
    from engine.methods import frequency_response as mod
    system = FlapwiseModel().system(OMEGA)
    res = frequency_response(system, ["tilt"], ["tilt"], [1.0], modes=())
    assert res.message == "" and 1 <= res.condition < 1e3
    monkeypatch.setattr(mod, "CONDITION_WARNING", 1.0)
    res = frequency_response(system, ["tilt"], ["tilt"], [1.0], modes=())
    assert "nearly defective (eigenvector condition" in res.message


def test_peaks_of_single_resonances_lie_within_their_half_bandwidth():
    system = FlapwiseModel(blade_stiffness_factors=ANISO).system(OMEGA)
    res = frequency_response(system, ["tilt"], ["tilt"], np.linspace(0.2, 2.3, 2101), modes=analyze(system, "floquet"))
    d = {p.text: p.detuning_half_bandwidths for p in res.peaks}
    assert d["0.415 Hz = 1st FW flap - 2P"] < 1 and d["0.86 Hz = 1st FW flap"] < 1 and d["1.59 Hz = 1st tilt"] < 1


def test_rms_where_response_frequencies_coincide():
    """At f = 0 the steady response is the static deflection (its RMS is |x_static|, not
    |x_static|/sqrt 2), and at 2w = k Omega the terms at w + j Omega and -(w + k' Omega) add
    before squaring: the RMS equals that of the sampled time signal."""
    from engine.methods.forced_response import response_rms
    omega, w = 1.4, 0.7  # 2 w = Omega: nu_0 = 0.7 and nu_-1 = -0.7 coincide
    harmonics = np.array([-1, 0, 1])
    y = np.array([[0.3 - 0.2j, 1.0 + 0.5j, 0.1j]])
    t = np.linspace(0.0, 2 * np.pi / 0.7, 4001)[:-1]
    x = np.real(sum(y[0, k] * np.exp(1j * (w + j * omega) * t) for k, j in enumerate(harmonics)))
    np.testing.assert_allclose(response_rms(y, [w], omega, harmonics), [np.sqrt(np.mean(x ** 2))], rtol=1e-12)
    # static input: x = Re(Y_0)
    y0 = np.array([[0.0, 2.0 + 0.7j, 0.0]])
    np.testing.assert_allclose(response_rms(y0, [0.0], omega, harmonics), [2.0], rtol=1e-12)
    # distinct frequencies: the plain sum
    np.testing.assert_allclose(response_rms(y, [0.3], omega, harmonics), np.sqrt(0.5 * np.sum(np.abs(y) ** 2)),
                               rtol=1e-12)


def test_static_response_of_the_flapwise_rotor_is_its_static_deflection():
    from engine.methods.frequency_response import frequency_response
    model = FlapwiseModel(rotor_speed=1.4)
    r = frequency_response(model.system(), ["tilt"], ["tilt"], np.array([0.0, 1e-6]))
    rms = r.outputs[0].rms
    # the static deflection is Re(Y_0) at f = 0 (real there) and the RMS equals its magnitude
    y0 = r.outputs[0].coefficients[0][list(r.outputs[0].harmonics).index(0)]
    assert abs(y0.imag) < 1e-12 * abs(y0)
    np.testing.assert_allclose(rms[0], abs(y0.real), rtol=1e-9)
    np.testing.assert_allclose(rms[0], rms[1] * np.sqrt(2), rtol=1e-4)  # just above 0: the plain formula


def test_close_peaks_are_attributed_one_to_one_or_name_both_candidates():
    """Tilt moment to theta_1 of the anisotropic rotor: two maxima near the 2P side band of the
    first forward whirl (0.397 and 0.416 Hz). The one at the resonance is it; the other, a
    shoulder with no resonance of its own, names its two candidates with their distances in
    half-bandwidths, so no two peaks of an output read alike."""
    system = FlapwiseModel(blade_stiffness_factors=ANISO).system(OMEGA)
    modes = analyze(system, "floquet")
    res = frequency_response(system, ["tilt"], ["theta_1"], np.linspace(0.05, 3, 3000), modes=modes)
    texts = [p.text for p in res.peaks]
    assert len(set(texts)) == len(texts)
    near = [p for p in res.peaks if 0.39 < p.frequency_hz < 0.42]
    assert [p.unique for p in near] == [False, True]
    assert near[1].text == "0.416 Hz = 1st FW flap - 2P" and near[1].detuning_half_bandwidths < 1
    shoulder = near[0]
    assert shoulder.resonance is near[1].resonance and shoulder.detuning_half_bandwidths > 5
    assert shoulder.alternatives[0].label == "1st BW flap"
    assert shoulder.text == (f"0.397 Hz ≈ 1st FW flap - 2P ({shoulder.detuning_half_bandwidths:.3g} half-bandwidths "
                             f"off) or 1st BW flap ({shoulder.alternatives[0].detuning_half_bandwidths:.3g} "
                             f"half-bandwidths off)")
    # a resonance is attributed to at most one unique peak of an output
    poles = [p.resonance.pole for p in res.peaks if p.unique]
    assert len(set(poles)) == len(poles)
    # the distance is in half-bandwidths |Re p| of the resonance
    p = near[1]
    pole = complex(-p.resonance.damping_ratio, np.sqrt(1 - p.resonance.damping_ratio ** 2))
    w_res = 2 * np.pi * p.resonance.frequency_hz
    half = abs(pole.real) / pole.imag * w_res
    assert p.detuning_half_bandwidths == pytest.approx(abs(2 * np.pi * p.frequency_hz - w_res) / half, rel=1e-6)


def test_one_to_one_assignment_moves_a_peak_to_its_own_resonance():
    """Two peaks whose nearest candidate is the same pole get distinct poles when the second
    pole is a candidate of one of them (least total distance)."""
    from engine.methods.response_peaks import assign_one_to_one
    assert assign_one_to_one([{1: 0.5, 2: 3.0}, {1: 0.2, 2: 9.0}]) == [2, 1]
    assert assign_one_to_one([{1: 0.5}, {1: 4.0}]) == [1, 1]   # no distinct candidate: both the nearest
