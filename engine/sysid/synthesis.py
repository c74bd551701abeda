"""Signal synthesis: least-squares modal amplitudes of identified modes in every signal.

METHODS.md, "Partial Floquet analysis": with identified exponents ``lambda_k`` the signals are fitted
by

.. math:: h_s(t) \\approx \\sum_k \\sum_{j=-J}^{J} c_{skj}\\, e^{(\\lambda_k + i j \\Omega)(t - t_0)},

(J = 0 for a time-invariant system, e.g. Coleman post-processed signals; J >= 1 for the harmonics of
the periodic mode shapes seen in rotating-frame signals). The basis contains every mode and its
complex conjugate, so the least-squares coefficients of real data are conjugate-symmetric and the
reconstruction is real. The amplitude of mode k in signal s is the amplitude of the sinusoid with
the same RMS as the mode's contribution at ``t_0``,
``A_sk = sqrt(2 sum_j |c_skj|^2)`` summed over the mode and its conjugate (a pure
``A cos(omega t)`` gives ``A``); for a real exponent (no conjugate) ``A_sk = sqrt(sum_j |c_skj|^2)``
(a pure ``A exp(sigma t)`` gives ``A``). The fit error is ``||h - h_fit|| / ||h||``.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.linalg

from engine.core.validation import require
from engine.sysid.signals import SignalRecord

__all__ = ["SynthesisResult", "synthesize"]


@dataclass(frozen=True)
class SynthesisResult:
    """Least-squares modal decomposition of a record.

    Attributes
    ----------
    eigenvalues : ndarray of complex, shape (K,)
        One exponent per mode (omega >= 0), 1/s, in the order of ``amplitudes``.
    harmonics : ndarray of int
        Harmonic indices j of the basis (``[0]`` for a time-invariant fit).
    amplitudes : ndarray, shape (K, N_h)
        Amplitude of mode k in signal s at ``start_time`` (units of the signal).
    phases : ndarray, shape (K, N_h)
        Phase (rad) of the dominant harmonic term of mode k in signal s at ``start_time``.
    reconstructed : ndarray, shape (N_h, N)
        Fitted signals.
    fit_error : float
        ``||h - h_fit||_F / ||h||_F`` over all signals.
    fit_error_per_signal : ndarray, shape (N_h,)
    signal_names : tuple of str
    start_time : float
        Reference time t_0 (first sample), s.
    coefficients : ndarray of complex, shape (K, 2J+1, N_h)
        c_skj of the non-conjugated terms ``exp((lambda_k + i j Omega)(t - t_0))`` (the conjugate
        terms carry the complex conjugates).
    rotor_speed : float
        Omega of the harmonic terms, rad/s.
    """

    eigenvalues: np.ndarray
    harmonics: np.ndarray
    amplitudes: np.ndarray
    phases: np.ndarray
    reconstructed: np.ndarray
    fit_error: float
    fit_error_per_signal: np.ndarray
    signal_names: tuple
    start_time: float
    coefficients: np.ndarray = None
    rotor_speed: float = 0.0

    def complex_contribution(self, mode: int, time: np.ndarray) -> np.ndarray:
        """``sum_j c_skj exp((lambda_k + i j Omega)(t - t_0))`` of mode ``mode`` at ``time`` (s),
        shape (N_h, len(time)); twice its real part is the mode's share of the (real) signals
        (for an oscillating mode)."""
        tau = np.asarray(time, dtype=float) - self.start_time
        lam = self.eigenvalues[mode] + 1j * self.harmonics * self.rotor_speed          # (J,)
        return np.einsum("js,jn->sn", self.coefficients[mode], np.exp(np.outer(lam, tau)))

    def amplitude_dict(self, mode: int) -> dict:
        """Signal name -> amplitude of mode ``mode``."""
        return {n: float(a) for n, a in zip(self.signal_names, self.amplitudes[mode])}

    @property
    def mode_amplitudes(self) -> np.ndarray:
        """Overall amplitude of each mode, sqrt(sum_s A_sk^2), shape (K,)."""
        return np.sqrt(np.sum(self.amplitudes ** 2, axis=1))


def synthesize(record: SignalRecord, eigenvalues, harmonics: int = 0) -> SynthesisResult:
    """Least-squares fit of the signals of ``record`` with the modes ``eigenvalues``.

    Parameters
    ----------
    record : SignalRecord
    eigenvalues : array of complex
        One exponent per mode (1/s); conjugates are added internally.
    harmonics : int
        J >= 0: harmonic terms ``exp(i j Omega t)``, ``|j| <= J``, per mode.
    """
    lam = np.atleast_1d(np.asarray(eigenvalues, dtype=complex))
    require(int(harmonics) == harmonics and harmonics >= 0, f"harmonics must be an integer >= 0, got {harmonics!r}")
    j = np.arange(-int(harmonics), int(harmonics) + 1)
    t = record.time - record.time[0]
    # basis exponents: mode k, conjugate flag c (0: lambda, 1: conj lambda), harmonic j
    terms = []
    for k, lk in enumerate(lam):
        for conj in (False, True):
            if conj and lk.imag == 0:
                continue
            base = np.conj(lk) if conj else lk
            for jj in j:
                terms.append((k, base + 1j * jj * record.rotor_speed))
    n_terms = len(terms)
    require(n_terms <= record.n_samples,
            f"synthesis needs at least {n_terms} samples for {lam.size} modes and {len(j)} harmonics, "
            f"got {record.n_samples}")
    exponents = np.array([e for _, e in terms])
    owner = np.array([k for k, _ in terms])
    with np.errstate(over="ignore", invalid="ignore"):
        basis = np.exp(np.outer(t, exponents))
    require(np.all(np.isfinite(basis)), "identified exponents grow too fast over the record for a synthesis")
    h = record.values.T.astype(complex)
    coef, *_ = scipy.linalg.lstsq(basis, h, lapack_driver="gelsd")     # (terms, N_h)
    recon = (basis @ coef).real.T
    amps = np.zeros((lam.size, record.n_signals))
    phases = np.zeros((lam.size, record.n_signals))
    own_coef = np.zeros((lam.size, len(j), record.n_signals), dtype=complex)
    for k in range(lam.size):
        sel = owner == k
        power = np.sum(np.abs(coef[sel]) ** 2, axis=0)
        amps[k] = np.sqrt(power if lam[k].imag == 0 else 2 * power)
        # phase of the dominant non-conjugated term
        own = np.flatnonzero(sel)[: len(j)]
        own_coef[k] = coef[own]
        dom = own[np.argmax(np.abs(coef[own]), axis=0)]
        phases[k] = np.angle(coef[dom, np.arange(record.n_signals)])
    norm = np.linalg.norm(record.values)
    err = np.linalg.norm(record.values - recon) / norm if norm > 0 else 0.0
    per = np.linalg.norm(record.values - recon, axis=1) / np.maximum(np.linalg.norm(record.values, axis=1), 1e-300)
    return SynthesisResult(lam, j, amps, phases, recon, float(err), per, record.names, float(record.time[0]),
                           own_coef, float(record.rotor_speed))
