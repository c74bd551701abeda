"""Independent check of frequency identification and of limits derivable by hand.

- Symmetric flap mode: decoupled from tilt and yaw at every rotor speed (sum of cos psi_j and
  sin psi_j vanish), J_b a0'' + c_b a0' + (G_b + Omega^2 J_b) a0 = 0, so
  lambda_S = -c_b/(2 J_b) + i sqrt((G_b + Omega^2 J_b)/J_b - (c_b/(2 J_b))^2); at standstill and
  undamped f = sqrt(G_b/J_b)/(2 pi).
- Standstill cyclic modes: with theta_j = a1 cos psi_j + b1 sin psi_j the blade equations projected
  with (2/3) cos psi_j give J_b a1'' + J_b theta_x'' + G_b a1 = 0 and the tilt equation
  (J_x + 1.5 J_b + J_0) theta_x'' + 1.5 J_b a1'' + G_x theta_x = 0 (b1 with yaw likewise, with
  -sin psi_j): 2 x 2 undamped eigenproblems.
- Isotropic rotor: every method returns the Coleman exponents including the frequency branch.
- Anisotropic rotor (1.1, 0.95, 0.95): identified frequencies stay close to Coleman's averaged
  ones on the same branch; the multi-blade spectra gain harmonics j = +-1, +-2 at first order in
  the anisotropy (A_B contains 1 Omega and 2 Omega terms: (2/3) sum dG_j cos psi_j and
  (1/3) sum dG_j cos 2 psi_j), higher |j| at higher order.
"""
import numpy as np
import pytest
import scipy.linalg

from engine.methods.registry import analyze
from engine.models import FlapwiseModel

JB, JX, JZ, GB, GX, GZ, CB = 4e6, 8e6, 6e6, 8e7, 7e8, 4e8, 1e5
J0 = 3 * 12e3 * 4.0 ** 2


def symmetric_exponent(om, cb=CB):
    s = -cb / (2 * JB)
    return complex(s, np.sqrt((GB + om ** 2 * JB) / JB - s ** 2))


def test_standstill_symmetric_frequency_by_hand_undamped_and_damped():
    f_hand = np.sqrt(GB / JB) / (2 * np.pi)
    assert f_hand == pytest.approx(0.7117625434171772, rel=1e-14)  # sqrt(20)/(2 pi)
    assert FlapwiseModel().standstill_symmetric_frequency_hz() == pytest.approx(f_hand, rel=1e-15)
    undamped = FlapwiseModel(c_b=0, c_x=0, c_z=0)
    for method in ("coleman", "hill"):
        res = analyze(undamped.system(0.0), method)
        sym = [m for m in res.modes if m.label == "1st flap collective"]
        assert len(sym) == 1
        assert sym[0].frequency_hz == pytest.approx(f_hand, rel=1e-13)
        assert abs(sym[0].sigma) < 1e-13
        res_d = analyze(FlapwiseModel().system(0.0), method)
        lam = [m.eigenvalue for m in res_d.modes if m.label == "1st flap collective"][0]
        assert abs(lam - symmetric_exponent(0.0)) < 1e-12 * abs(lam)


def test_standstill_cyclic_frequencies_by_hand():
    """The two 2x2 problems above give the four other standstill frequencies."""
    mxx, mzz = JX + 1.5 * JB + J0, JZ + 1.5 * JB + J0
    w_tilt = np.sqrt(scipy.linalg.eigvals(np.diag([GB, GX]), np.array([[JB, JB], [1.5 * JB, mxx]])).real)
    w_yaw = np.sqrt(scipy.linalg.eigvals(np.diag([GB, GZ]), np.array([[JB, -JB], [-1.5 * JB, mzz]])).real)
    hand = np.sort(np.concatenate([w_tilt, w_yaw, [np.sqrt(GB / JB)]])) / (2 * np.pi)
    res = analyze(FlapwiseModel(c_b=0, c_x=0, c_z=0).system(0.0), "coleman")
    np.testing.assert_allclose(np.sort(res.frequencies_hz), hand, rtol=1e-12)


@pytest.mark.parametrize("om", [0.05, 0.5, 1.4, 3.0])
def test_symmetric_mode_by_hand_at_any_speed_all_methods(om):
    sys = FlapwiseModel().system(om)
    for method in ("coleman", "floquet", "hill") + (("implicit-floquet",) if om >= 0.5 else ()):
        res = analyze(sys, method)
        lam = [m.eigenvalue for m in res.modes if m.label == "1st S flap"]
        assert len(lam) == 1, method
        assert abs(lam[0] - symmetric_exponent(om)) < 1e-9 * abs(lam[0]), method


@pytest.mark.parametrize("om", [0.05, 0.3, 1.4, 3.0])
def test_isotropic_every_method_reproduces_coleman_exactly(om):
    sys = FlapwiseModel().system(om)
    ref = analyze(sys, "coleman")
    assert ref.isotropic and ref.exact
    methods = ["floquet", "hill"] + (["implicit-floquet"] if om >= 0.3 else [])
    for method in methods:
        res = analyze(sys, method)
        assert len(res.modes) == 5
        for m, r in zip(res.modes, ref.modes):
            assert abs(m.frequency_hz - r.frequency_hz) < 1e-8 * r.frequency_hz, method
            assert abs(m.sigma - r.sigma) < 1e-8 * abs(r.sigma), method
            assert m.harmonic_index == r.harmonic_index, method
            assert m.label == r.label, method
        # isotropic: the identified multi-blade shape is constant (only j = 0)
        for m in res.modes:
            z = np.abs(m.multiblade_spectrum[:, res.position_indices]).max(axis=1)
            assert z[m.harmonics != 0].max() < 1e-8 * z[m.harmonics == 0][0], method


def _mb_harmonics(res):
    """max over position coordinates of |Z_j| (j = -4..4) per mode, identified shape normalised."""
    out = []
    for m in res.modes:
        z = np.abs(m.multiblade_spectrum[:, res.position_indices]).max(axis=1)
        out.append({int(j): z[m.harmonics == j][0] / z[m.harmonics == 0][0] for j in range(-4, 5)})
    return out


def test_anisotropic_identification_close_to_coleman_with_extra_harmonics():
    om = 1.4
    iso = analyze(FlapwiseModel().system(om), "coleman")
    full = analyze(FlapwiseModel(blade_stiffness_factors=(1.1, 0.95, 0.95)).system(om), "floquet")
    half = analyze(FlapwiseModel(blade_stiffness_factors=(1.05, 0.975, 0.975)).system(om), "floquet")
    avg = analyze(FlapwiseModel(blade_stiffness_factors=(1.1, 0.95, 0.95)).system(om), "coleman")
    assert not full.isotropic and full.exact
    assert not avg.isotropic and not avg.exact and "approximation" in avg.message
    # azimuth-averaged Coleman of this anisotropy equals the isotropic one (the mean stiffness
    # is kept and A_B depends linearly on G_j)
    np.testing.assert_allclose(avg.eigenvalues, iso.eigenvalues, rtol=1e-12)
    for m, r in zip(full.modes, avg.modes):
        assert abs(m.frequency_hz / r.frequency_hz - 1) < 0.01
        assert abs(m.frequency_hz / r.frequency_hz - 1) > 1e-5  # but not equal: a real effect
        assert m.harmonic_index == r.harmonic_index
        assert m.label == r.label
    hf, hh = _mb_harmonics(full), _mb_harmonics(half)
    for a, b in zip(hf, hh):
        first = max(a[j] for j in (-2, -1, 1, 2))
        first_half = max(b[j] for j in (-2, -1, 1, 2))
        higher = max(a[j] for j in (-4, -3, 3, 4))
        higher_half = max(b[j] for j in (-4, -3, 3, 4))
        assert first > 5e-3  # visible extra harmonics
        assert 1.6 < first / first_half < 2.6  # first order in the anisotropy
        assert higher < first
        assert higher / higher_half > 2.8  # second order (about 4)


@pytest.mark.parametrize("method", ["floquet", "implicit-floquet", "hill"])
def test_principal_exponent_and_multiplier_consistency(method):
    """omega_p in ]-Omega/2, Omega/2], lambda = lambda_p + i j Omega, and exp(lambda T) is a
    Floquet multiplier of the classical analysis (the identified branch changes nothing mod i Omega)."""
    om = 1.4
    sys = FlapwiseModel(blade_stiffness_factors=(1.1, 0.95, 0.95)).system(om)
    rho = analyze(sys, "floquet").diagnostics.multipliers
    res = analyze(sys, method)
    for m in res.modes:
        wp = m.principal_eigenvalue.imag
        assert -om / 2 < wp <= om / 2
        assert abs(m.eigenvalue - (m.principal_eigenvalue + 1j * m.harmonic_index * om)) < 1e-12 * abs(m.eigenvalue)
        mult = np.exp(m.eigenvalue * sys.period)
        assert np.min(np.abs(rho - mult)) < 1e-8
        assert m.frequency_hz > 0
        assert m.damping_ratio == pytest.approx(-m.sigma / abs(m.eigenvalue), rel=1e-14)
        assert m.log_decrement == pytest.approx(-2 * np.pi * m.sigma / m.eigenvalue.imag, rel=1e-14)


def test_edgewise_methods_agree_and_scale_with_rotor_speed():
    """Edgewise model (non-dimensional time): Coleman, Floquet and Hill agree at Omega = 1, and at
    Omega = 2.5 every identified exponent is exactly 2.5 times the Omega = 1 one (same branch)."""
    from engine.models import EdgewiseModel
    ref = analyze(EdgewiseModel().system(1.0), "coleman")
    assert ref.isotropic and len(ref.modes) == 4
    for method in ("floquet", "hill"):
        res = analyze(EdgewiseModel().system(1.0), method)
        np.testing.assert_allclose(res.eigenvalues, ref.eigenvalues, rtol=1e-8)
        assert [m.label for m in res.modes] == [m.label for m in ref.modes]
        scaled = analyze(EdgewiseModel().system(2.5), method)
        np.testing.assert_allclose(scaled.eigenvalues, 2.5 * res.eigenvalues, rtol=1e-8)
        np.testing.assert_allclose(scaled.damping_ratios, res.damping_ratios, rtol=1e-6)
