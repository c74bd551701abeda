"""Fourier series of uniformly sampled periodic quantities (engine/core/fourier.py), against series
written out by hand."""
import numpy as np
import pytest

from engine.core.fourier import (fourier_coefficients, fourier_series, harmonic_coefficients, harmonic_indices,
                                 real_fourier_coefficients, real_fourier_evaluate)

# x(psi) = 0.5 + (1 - 2i) e^{i psi} + 0.25i e^{-2 i psi} + 0.1 e^{3 i psi}
TERMS = {0: 0.5, 1: 1 - 2j, -2: 0.25j, 3: 0.1}


def _samples(p, psi=None):
    psi = 2 * np.pi * np.arange(p) / p if psi is None else psi
    return sum(c * np.exp(1j * j * psi) for j, c in TERMS.items())


@pytest.mark.parametrize("p", [8, 9, 16])
def test_complex_coefficients_of_a_trigonometric_polynomial(p):
    coef = fourier_coefficients(_samples(p))
    j = harmonic_indices(p)
    assert sorted(j.tolist()) == list(range(-(p // 2), (p + 1) // 2))
    for k, jj in enumerate(j):
        assert coef[k] == pytest.approx(TERMS.get(int(jj), 0.0), abs=1e-14)
    series = fourier_series(np.stack([_samples(p), 2 * _samples(p)], axis=1), axis=0)
    assert np.all(np.diff(series.harmonics) == 1)
    np.testing.assert_allclose(series.coefficients[series.harmonics == 1], [[1 - 2j, 2 - 4j]], atol=1e-14)
    blocks = harmonic_coefficients(_samples(p), 3)
    assert set(blocks) == set(range(-3, 4)) and blocks[-2] == pytest.approx(0.25j, abs=1e-14)


def test_real_interpolant_reproduces_the_series_off_the_grid():
    p = 9
    grid = 2 * np.pi * np.arange(p) / p
    x = np.stack([np.cos(grid) - 0.3 * np.sin(2 * grid), 1.0 + np.cos(4 * grid)], axis=1)
    coef = real_fourier_coefficients(x)
    assert coef.shape == (5, 2)
    assert coef[1, 0] == pytest.approx(0.5) and coef[2, 0] == pytest.approx(0.15j)
    psi = np.array([0.1, 1.7, 5.9])
    exact = np.stack([np.cos(psi) - 0.3 * np.sin(2 * psi), 1.0 + np.cos(4 * psi)], axis=1)
    np.testing.assert_allclose(real_fourier_evaluate(coef, p, psi), exact, atol=1e-13)
    # even sample count: the Nyquist term enters once, the interpolant passes through the samples
    p = 8
    grid = 2 * np.pi * np.arange(p) / p
    y = np.cos(4 * grid) + 0.2
    np.testing.assert_allclose(real_fourier_evaluate(real_fourier_coefficients(y), p, grid), y, atol=1e-14)

