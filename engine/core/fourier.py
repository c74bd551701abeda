"""Fourier series of quantities sampled uniformly over one rotor period (the one definition).

Samples x_m = x(psi_m) at psi_m = 2 pi m / P, m = 0..P-1, of a periodic quantity

.. math:: x(\\psi) = \\sum_j C_j\\, e^{i j \\psi}, \\qquad C_j = \\frac1P \\sum_m x_m e^{-i j \\psi_m},

(exact for |j| < P/2 when x is a trigonometric polynomial of that degree). With psi = Omega t the
C_j are the coefficients of exp(i j Omega t). For real samples the one-sided coefficients
C_0..C_{P//2} suffice (C_{-j} = conj C_j); :func:`real_fourier_evaluate` evaluates their real
trigonometric interpolant anywhere.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

__all__ = ["FourierSeries", "fourier_coefficients", "harmonic_indices", "fourier_series",
           "harmonic_coefficients", "real_fourier_coefficients", "real_fourier_evaluate"]


def fourier_coefficients(samples, axis: int = 0) -> np.ndarray:
    """C_j along ``axis`` in FFT order (index j mod P) of samples on the uniform grid."""
    samples = np.asarray(samples)
    return np.fft.fft(samples, axis=axis) / samples.shape[axis]


def harmonic_indices(n_samples: int) -> np.ndarray:
    """The harmonic index j of every FFT bin of ``n_samples`` samples: 0, 1, ..., -2, -1 (int)."""
    return np.fft.fftfreq(n_samples, 1.0 / n_samples).round().astype(int)


@dataclass(frozen=True)
class FourierSeries:
    """Coefficients C_j sorted by harmonic index: ``coefficients`` has the harmonics along ``axis``
    in the order of ``harmonics`` (ascending; for even P the Nyquist bin -P/2 comes first)."""

    harmonics: np.ndarray
    coefficients: np.ndarray
    axis: int = 0


def fourier_series(samples, axis: int = 0) -> FourierSeries:
    """The :class:`FourierSeries` of samples on the uniform grid (harmonics sorted ascending)."""
    coef = fourier_coefficients(samples, axis)
    j = harmonic_indices(coef.shape[axis])
    order = np.argsort(j, kind="stable")
    return FourierSeries(harmonics=j[order], coefficients=np.take(coef, order, axis=axis), axis=axis)


def harmonic_coefficients(samples, max_harmonic: int) -> dict:
    """j -> C_j (axis 0) for |j| <= ``max_harmonic`` (e.g. the blocks A_l of Hill's hypermatrix).
    Above P/2 the indices alias (C_{j mod P}); callers sample densely enough."""
    coef = fourier_coefficients(samples, 0)
    p = coef.shape[0]
    return {j: coef[j % p] for j in range(-max_harmonic, max_harmonic + 1)}


def real_fourier_coefficients(samples, axis: int = 0) -> np.ndarray:
    """One-sided C_0..C_{P//2} (along ``axis``) of real samples on the uniform grid."""
    samples = np.asarray(samples, dtype=float)
    return np.fft.rfft(samples, axis=axis) / samples.shape[axis]


def real_fourier_evaluate(coef: np.ndarray, n_samples: int, psi) -> np.ndarray:
    """Evaluate the real trigonometric interpolant of :func:`real_fourier_coefficients` (axis 0,
    from ``n_samples`` samples) at azimuths ``psi`` (shape (Q,)); returns shape (Q,) + coef.shape[1:].
    x(psi) = C_0 + 2 sum_j Re(C_j e^{i j psi}); the Nyquist term of an even sample count enters with
    half weight as cos(P/2 psi) (the real interpolant through the samples)."""
    psi = np.atleast_1d(np.asarray(psi, dtype=float))
    nh = coef.shape[0]
    wts = np.full(nh, 2.0)
    wts[0] = 1.0
    if n_samples % 2 == 0 and nh > 1:
        wts[-1] = 1.0
    e = np.exp(1j * np.outer(psi, np.arange(nh))) * wts
    flat = coef.reshape(nh, -1)
    out = (e.real @ flat.real) - (e.imag @ flat.imag)
    return out.reshape((psi.size,) + coef.shape[1:])
