"""Independent check of Hill's method sign convention (METHODS.md, "Hill's method").

With x(t) = exp(lambda t) sum_r X_r exp(i r Omega t) in x' = A(t) x and A(t) = sum_l A_l
exp(i l Omega t), the r-th balance is lambda X_r = sum_c A_{r-c} X_c - i r Omega X_r. A scalar
system with a known closed-form solution pins down both the block placement (A_{r-c}, not A_{c-r})
and the sign of the i r Omega shift: the shifted eigenvalue sets are the same for either sign, only
the eigenvectors tell them apart.
"""
from math import factorial

import numpy as np
import pytest

from engine.methods.registry import analyze
from engine.methods.hill import hill_matrix
from engine.models import FlapwiseModel


def test_hill_eigenvector_of_closed_form_scalar_system():
    """x' = (a + c e^{i Omega t}) x has x = exp(a t + c/(i Omega) e^{i Omega t}), i.e. exponent a and
    Fourier coefficients X_r = (c/(i Omega))^r / r! for r >= 0, X_r = 0 for r < 0."""
    a, c, om, n = -0.3 + 0.7j, 0.9 - 0.2j, 1.7, 10
    coeffs = {l: np.zeros((1, 1), dtype=complex) for l in range(-2 * n, 2 * n + 1)}
    coeffs[0][0, 0] = a
    coeffs[1][0, 0] = c
    hm = hill_matrix(coeffs, n, om)
    lam, vec = np.linalg.eig(hm)
    # (for the lower-triangular truncation the spectrum is exactly a - i r Omega, r = -n..n)
    np.testing.assert_allclose(np.sort_complex(lam), np.sort_complex(a - 1j * om * np.arange(-n, n + 1)),
                               atol=1e-12)
    k = int(np.argmin(np.abs(lam - a)))
    x = vec[:, k] / vec[n, k]  # X_0 = 1
    expected = np.array([0.0] * n + [(c / (1j * om)) ** r / factorial(r) for r in range(n + 1)])
    np.testing.assert_allclose(x, expected, atol=1e-12)


def test_hill_block_placement_with_both_harmonics():
    """x' = (a + c e^{i Omega t} + d e^{-i Omega t}) x: exponent a exactly (the periodic part
    integrates to a periodic function); the basis copy of Hill's eigenvalues must converge to it."""
    a, c, d, om = -0.2 + 0.5j, 0.4, 0.3j, 1.1
    n = 14
    coeffs = {l: np.zeros((1, 1), dtype=complex) for l in range(-2 * n, 2 * n + 1)}
    coeffs[0][0, 0], coeffs[1][0, 0], coeffs[-1][0, 0] = a, c, d
    lam, vec = np.linalg.eig(hill_matrix(coeffs, n, om))
    k = int(np.argmin(np.abs(lam - a)))
    assert abs(lam[k] - a) < 1e-12
    # eigenvector = Fourier series of exp(c/(i Om) e^{i Om t} - d/(i Om) e^{-i Om t}); check r = +1, -1
    x = vec[:, k] / vec[n, k]
    t = 2 * np.pi / om * np.arange(256) / 256
    f = np.exp(c / (1j * om) * np.exp(1j * om * t) - d / (1j * om) * np.exp(-1j * om * t))
    fc = np.fft.fft(f) / 256
    f0 = fc[0]
    np.testing.assert_allclose([x[n + 1], x[n - 1], x[n + 2]], [fc[1] / f0, fc[-1] / f0, fc[2] / f0], atol=1e-12)


@pytest.mark.parametrize("coleman", [True, False])
def test_hill_identified_exponents_equal_floquet_anisotropic(coleman):
    """Full identified exponents (not only modulo i Omega) agree with Floquet to 1e-8 in both the
    physical-coordinate and the Coleman-transformed expansion."""
    sys = FlapwiseModel(blade_stiffness_factors=(1.1, 0.95, 0.95)).system(1.4)
    fl = analyze(sys, "floquet")
    hi = analyze(sys, "hill", coleman=coleman, n_harmonics=12 if coleman else 16)
    assert len(hi.modes) == len(fl.modes) == 5
    for mh, mf in zip(hi.modes, fl.modes):
        assert abs(mh.eigenvalue - mf.eigenvalue) < 1e-8 * abs(mf.eigenvalue)
        assert mh.damping_ratio == pytest.approx(mf.damping_ratio, rel=1e-6)
        assert mh.harmonic_index == mf.harmonic_index
