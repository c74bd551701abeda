"""Harmonic spectrum of a mode (engine/modal/spectrum.py), the whirl of its blade harmonics, the
mode's time response and the damping measures.

The whirl of a harmonic with a negative response frequency is derived here from first principles:
the multi-blade (inertial) pattern a_1 cos psi + b_1 sin psi of a mode ~ exp(i omega t) is
(a_1 - i b_1)/2 e^{i psi_b} + (a_1 + i b_1)/2 e^{-i psi_b}; with psi_b = Omega t + 2 pi (b-1)/3 the
second term is the blade harmonic j = -1 at omega - Omega, and it is the forward-whirling part
(A_FW = |a_1 + i b_1|/2, METHODS.md) whatever the sign of omega - Omega.
"""
import numpy as np
import pytest

from engine.core.validation import InputError
from engine.methods.registry import analyze
from engine.modal.results import damping_ratio, log_decrement
from engine.modal.spectrum import WHIRL_THRESHOLD
from engine.modal.whirl import blade_harmonic_whirl, whirl_amplitudes
from engine.models import EdgewiseModel, FlapwiseModel

PHASE = 2 * np.pi * np.arange(3) / 3


@pytest.fixture(scope="module")
def bw_at_3():
    """Isotropic flapwise model at 3 rad/s, its 1st BW flap mode (0.318 Hz < Omega/(2 pi) = 0.477 Hz)."""
    res = analyze(FlapwiseModel().system(3.0), "floquet")
    k = [m.label for m in res.modes].index("1st BW flap")
    return res, k


def _disc_pattern_rate(u, w, om, t):
    """Rate (rad/s) at which the crest of the rotor-disc pattern of one blade harmonic turns in
    the inertial frame: blade signals q_b(t) = Re(U_b e^{i w t}), disc components
    a1 = (2/3) sum q_b cos psi_b, b1 = (2/3) sum q_b sin psi_b, crest at atan2(b1, a1)."""
    q = np.real(u[None, :] * np.exp(1j * w * t)[:, None])
    psi = om * t[:, None] + PHASE[None, :]
    a1 = 2 / 3 * (q * np.cos(psi)).sum(axis=1)
    b1 = 2 / 3 * (q * np.sin(psi)).sum(axis=1)
    return np.diff(np.unwrap(np.arctan2(b1, a1))) / np.diff(t)


def test_negative_response_frequency_harmonic_of_bw_flap_whirls_forward(bw_at_3):
    """The reported disagreement: flapwise, isotropic, 3 rad/s, 1st BW flap, j = -1 at -0.159 Hz.
    The harmonic is the forward part of the mode's elliptical whirl (tilt and yaw differ): FW."""
    res, k = bw_at_3
    mode = res.modes[k]
    om, omega = 3.0, mode.eigenvalue.imag
    sp = res.spectrum(k, max_harmonic=3)
    r = int(np.flatnonzero(sp.harmonics == -1)[0])
    assert sp.response_frequency_hz[r] == pytest.approx(-0.15903, abs=1e-5)
    u = mode.physical_spectrum[mode.harmonics == -1][0, :3]
    # not numerical noise: 1.9 % of the mode's largest amplitude, above the threshold
    flap = next(c for c in sp.physical if c.name == "theta_1")
    assert flap.amplitude[r] == pytest.approx(0.0188, abs=5e-4)
    assert flap.amplitude[r] > 10 * WHIRL_THRESHOLD
    # 1) the algebra: U_{-1,b} = (a1 + i b1)/2 exp(-i 2 pi (b-1)/3) from the j = 0 multi-blade shape
    z0 = mode.mean_shape(multiblade=True)
    a1, b1 = z0[res.multiblade_names.index("flap:a1")], z0[res.multiblade_names.index("flap:b1")]
    np.testing.assert_allclose(u, (a1 + 1j * b1) / 2 * np.exp(-1j * PHASE), atol=1e-9)
    w = whirl_amplitudes(0.0, a1, b1)
    a_bw, a_fw = w.backward, w.forward
    assert a_fw == pytest.approx(np.abs(u).max(), rel=1e-8) and a_fw < 0.05 * a_bw
    # 2) the motion: the disc pattern of this harmonic turns WITH the rotor at omega (forward)
    t = np.linspace(0.0, 0.5, 6)
    np.testing.assert_allclose(_disc_pattern_rate(u, omega - om, om, t), omega, rtol=1e-9)
    # ... while the j = +1 harmonic (the BW part) turns against it at omega
    u_bw = mode.physical_spectrum[mode.harmonics == 1][0, :3]
    np.testing.assert_allclose(_disc_pattern_rate(u_bw, omega + om, om, t), -omega, rtol=1e-9)
    # 3) the engine's letters
    assert sp.whirl_of("flap", -1) == "FW"
    assert sp.whirl_of("flap", 1) == "BW"
    assert sp.whirl_of("flap", 0) == "" and sp.whirl_of("flap", 2) == ""


def test_classification_keeps_the_sign_of_the_response_frequency():
    # the coefficient of exp(i w t) is classified as is: phi_b = phi_1 - 2 pi (b-1)/3 is FW at any w;
    # its conjugate (the same real motion written at -w) has the BW phase order
    fw = 0.3 * np.exp(0.7j) * np.exp(-1j * PHASE)
    assert blade_harmonic_whirl(fw) == "FW"
    assert blade_harmonic_whirl(np.conj(fw)) == "BW"
    assert blade_harmonic_whirl(np.full(3, 0.2 + 0.1j)) == "S"
    assert blade_harmonic_whirl(np.zeros(3)) == ""
    assert blade_harmonic_whirl(np.array([1.0, -1.0])) == "alt"
    assert blade_harmonic_whirl(np.array([1.0, 1.0])) == "S"


def _modes_cases():
    iso = analyze(FlapwiseModel().system(3.0), "floquet")
    aniso = analyze(FlapwiseModel(blade_stiffness_factors=(1.1, 0.95, 0.95)).system(1.4), "floquet")
    aniso_fast = analyze(FlapwiseModel(blade_stiffness_factors=(1.2, 0.9, 1.0)).system(3.0), "hill")
    edge = analyze(EdgewiseModel().system(1.0), "floquet")
    return {"isotropic 3 rad/s": iso, "anisotropic 1.4 rad/s": aniso, "anisotropic 3 rad/s hill": aniso_fast,
            "edgewise": edge}


@pytest.fixture(scope="module")
def cases():
    return _modes_cases()


def test_spectrum_amplitudes_phases_and_threshold(cases):
    """Amplitudes are |U_j| over the mode's largest (both coordinate sets), phases arg U_j, and a
    whirl letter exactly where a blade harmonic exceeds 1e-3 of that largest amplitude."""
    n_negative = 0
    for res in cases.values():
        for k, mode in enumerate(res.modes):
            sp = res.spectrum(k, max_harmonic=4)
            sel = np.abs(mode.harmonics) <= 4
            np.testing.assert_array_equal(sp.harmonics, np.arange(-4, 5))
            np.testing.assert_allclose(sp.response_frequency_hz,
                                       (mode.eigenvalue.imag + sp.harmonics * res.rotor_speed) / (2 * np.pi))
            pos = res.position_indices
            top = max(np.abs(mode.physical_spectrum[:, pos]).max(), np.abs(mode.multiblade_spectrum[:, pos]).max())
            assert max(max(c.amplitude.max() for c in sp.physical),
                       max(c.amplitude.max() for c in sp.multiblade)) == pytest.approx(1.0)
            for c, i in zip(sp.physical, pos):
                assert c.name == res.state_names[i]
                np.testing.assert_allclose(c.amplitude, np.abs(mode.physical_spectrum[sel, i]) / top)
                np.testing.assert_allclose(np.exp(1j * c.phase),
                                           np.exp(1j * np.angle(mode.physical_spectrum[sel, i])), atol=1e-12)
            blades = res.blade_groups()
            assert set(sp.whirl) == set(blades)
            for local, idx in blades.items():
                rows = mode.physical_spectrum[sel][:, idx]
                for r, letter in enumerate(sp.whirl[local]):
                    big = np.abs(rows[r]).max() > WHIRL_THRESHOLD * top
                    assert (letter != "") == big
                    if big:
                        assert letter == blade_harmonic_whirl(rows[r])
                        n_negative += sp.response_frequency_hz[r] < 0
    assert n_negative >= 3  # the set covers harmonics below zero frequency


def test_isotropic_modes_whirl_letters(cases):
    """Isotropic rotor: every mode's blades carry j = 0 (S), +1 (BW part) and -1 (FW part) only."""
    res = cases["isotropic 3 rad/s"]
    for k in range(len(res.modes)):
        sp = res.spectrum(k, 3)
        letters = dict(zip(sp.harmonics.tolist(), sp.whirl["flap"]))
        assert {j for j, s in letters.items() if s} <= {-1, 0, 1}
        assert letters[-1] in ("", "FW") and letters[1] in ("", "BW") and letters[0] in ("", "S")


def test_spectrum_rejects_bad_input(bw_at_3):
    res, _ = bw_at_3
    with pytest.raises(InputError, match=r"mode_index must be in \[0, 4\]"):
        res.spectrum(5)
    with pytest.raises(InputError, match="max_harmonic"):
        res.spectrum(0, -1)


def test_time_response_is_the_harmonic_sum_and_a_free_solution(bw_at_3):
    """x(t) = Re sum_j U_j exp((lambda + i j Omega) t): at t = 0 the real part of the shape sum, and
    the analytic signal solves x' = A(t) x (checked by central differences)."""
    res, k = bw_at_3
    mode = res.modes[k]
    system = FlapwiseModel().system(3.0)
    x0 = mode.time_response(0.0, 3.0)
    np.testing.assert_allclose(x0[0], mode.physical_spectrum.sum(axis=0).real, atol=1e-12)
    t, h = 0.37, 1e-4
    xs = mode.time_response([t - h, t, t + h], 3.0)
    a = system.state_matrix(np.array([3.0 * t]))[0]
    np.testing.assert_allclose((xs[2] - xs[0]) / (2 * h), a @ xs[1], rtol=1e-5, atol=1e-6 * np.abs(xs).max())
    # without decay the envelope stays: x(t + T_k) = x(t) for a mode drawn at omega = m Omega / n
    assert mode.sigma < 0
    period = 2 * np.pi / 3.0
    xa = mode.time_response([0.2, 0.2 + period], 3.0, frequency=3.0, decay=False)
    np.testing.assert_allclose(xa[1], xa[0], atol=1e-9 * np.abs(xa).max())
    xd = mode.time_response([0.2, 0.2 + period], 3.0, frequency=3.0)
    np.testing.assert_allclose(xd[1], np.exp(mode.sigma * period) * xd[0], atol=1e-9 * np.abs(xd).max())


def test_damping_measures_scalar_and_array():
    lam = np.array([-0.1 + 2j, 0.05 + 1j, np.nan + 1j * np.nan, -0.3 + 0j, 0j])
    zeta = damping_ratio(lam)
    np.testing.assert_allclose(zeta[:2], [0.1 / np.hypot(0.1, 2), -0.05 / np.hypot(0.05, 1)])
    assert np.isnan(zeta[2]) and zeta[3] == 1.0 and zeta[4] == 0.0
    delta = log_decrement(lam)
    np.testing.assert_allclose(delta[:2], [2 * np.pi * 0.1 / 2, -2 * np.pi * 0.05])
    assert np.isnan(delta[2]) and delta[3] == np.inf
    assert isinstance(damping_ratio(-0.1 + 2j), float) and damping_ratio(-0.1 + 2j) == pytest.approx(zeta[0])
