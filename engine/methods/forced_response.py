"""Forced response of a periodic system to a harmonic input (harmonic transfer function).

METHODS.md, "Forced response of a periodic system". For ``x' = A(t) x + b(t) e^{i w t}`` the
steady response is ``x(t) = sum_j X_j e^{i (w + j Omega) t}``: one input frequency produces outputs
at ``w + j Omega`` for all j. Inserting the series gives, with the Hill hypermatrix ``A_hat``
(blocks ``A_{r-c} - i r Omega I``, engine.methods.hill) and the Fourier coefficients
``b_r`` of b(t),

.. math:: (i w I - \\hat A) \\hat X = \\hat b .

The hypermatrix is diagonalised once, ``A_hat = V diag(lambda) V^-1`` (its eigenvalues are the
characteristic exponents shifted by multiples of i Omega, its eigenvectors the Fourier series of
the periodic mode shapes), so the response at every excitation frequency is a modal sum
``X_hat = V diag(1/(i w - lambda)) V^-1 b_hat``, cheap over a frequency sweep, instead of a
brute-force time simulation. Peaks appear at the modal frequencies and, for an anisotropic rotor,
at side bands ``omega_k +/- n Omega``.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Callable, Mapping, Optional

import numpy as np
import scipy.linalg

from engine.core.fourier import harmonic_coefficients
from engine.methods.hill import hill_matrix
from engine.core.system import PeriodicSystem
from engine.core.validation import InputError, check_finite, require

__all__ = ["ForcedResponse", "forced_response", "force_input"]


@dataclass(frozen=True)
class ForcedResponse:
    """Harmonic response amplitudes.

    Attributes
    ----------
    excitation_frequencies : ndarray (F,)
        Input frequencies w, rad/s.
    harmonics : ndarray (J,)
        Harmonic indices j; output j is at w + j Omega.
    amplitudes : ndarray (F, J, N) complex
        X_j of every state per unit input amplitude.
    state_names : list of str
    rotor_speed : float
        Omega, rad/s.
    """

    excitation_frequencies: np.ndarray
    harmonics: np.ndarray
    amplitudes: np.ndarray
    state_names: list
    rotor_speed: float

    def response_frequencies(self) -> np.ndarray:
        """w + j Omega for every (excitation, harmonic), rad/s, shape (F, J)."""
        return self.excitation_frequencies[:, None] + self.harmonics[None, :] * self.rotor_speed

    def rms(self) -> np.ndarray:
        """RMS of the real response to a unit cosine input per state, shape (F, N):
        x = Re(sum_j X_j e^{i(w + j Omega)t}) has mean square sum_j |X_j|^2 / 2."""
        return np.sqrt(0.5 * np.sum(np.abs(self.amplitudes) ** 2, axis=1))

    def state(self, name: str) -> np.ndarray:
        """Amplitudes (F, J) of one state."""
        try:
            return self.amplitudes[:, :, self.state_names.index(name)]
        except ValueError:
            raise InputError(f"unknown state {name!r}; choose one of {', '.join(self.state_names)}") from None


def force_input(system: PeriodicSystem, forces: Mapping[str, float]) -> Callable:
    """Input vector b(psi) of a generalised force on position coordinates of a second-order system:
    ``b = [0; M(psi)^-1 f]`` with ``f`` the force per coordinate (N or N m per unit input)."""
    require(system.mck_function is not None, "force_input needs a second-order system (M, C, K)")
    names = [c.name for c in system.coordinates]
    f = np.zeros(len(names))
    for name, value in forces.items():
        if name not in names:
            raise InputError(f"unknown coordinate {name!r} for a force; choose one of {', '.join(names)}")
        f[names.index(name)] = check_finite(f"force on {name}", value)
    n = len(names)

    def b(psi):
        m, _, _ = system.mck_function(psi)
        out = np.zeros((psi.size, 2 * n))
        out[:, n:] = np.linalg.solve(m, np.broadcast_to(f, (psi.size, n))[..., None])[..., 0]
        return out

    return b


def forced_response(system: PeriodicSystem, input_vector: Callable, excitation_frequencies,
                    n_harmonics: int = 12, output_harmonics: Optional[int] = None) -> ForcedResponse:
    """Harmonic transfer function of ``system`` for the input ``b(psi) e^{i w t}``.

    Parameters
    ----------
    input_vector : callable
        ``psi -> b`` of shape (P, N) (e.g. from :func:`force_input`).
    excitation_frequencies : array
        Input frequencies w in rad/s.
    n_harmonics : int
        Truncation of the Hill expansion (+/- n).
    output_harmonics : int, optional
        Largest |j| returned (default n_harmonics).
    """
    w = np.atleast_1d(np.asarray(excitation_frequencies, dtype=float))
    require(np.all(np.isfinite(w)), "excitation frequencies must be finite")
    om = system.rotor_speed
    if om == 0:
        n_harmonics = 0
    n = system.n_states
    n_grid = max(64, 8 * n_harmonics)
    psi = 2 * np.pi * np.arange(n_grid) / n_grid
    a_hat = hill_matrix(harmonic_coefficients(system.state_matrix(psi), 2 * n_harmonics), n_harmonics, om)
    b_samples = np.asarray(input_vector(psi), dtype=float)
    require(b_samples.shape == (n_grid, n), f"input_vector must return shape (P, {n}), got {b_samples.shape}")
    b_coef = harmonic_coefficients(b_samples, n_harmonics)
    b_hat = np.concatenate([b_coef[r] for r in range(-n_harmonics, n_harmonics + 1)])
    lam, vec = scipy.linalg.eig(a_hat)
    modal_input = np.linalg.solve(vec, b_hat)
    x_hat = (modal_input[None, :] / (1j * w[:, None] - lam[None, :])) @ vec.T
    x = x_hat.reshape(w.size, 2 * n_harmonics + 1, n)
    j = np.arange(-n_harmonics, n_harmonics + 1)
    keep = np.abs(j) <= (n_harmonics if output_harmonics is None else output_harmonics)
    return ForcedResponse(excitation_frequencies=w, harmonics=j[keep], amplitudes=x[:, keep],
                          state_names=system.state_names, rotor_speed=om)
