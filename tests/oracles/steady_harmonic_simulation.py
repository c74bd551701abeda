"""Brute-force steady harmonic response of a linear periodic system by time integration.

Independent of the harmonic transfer function: ``x' = A(Omega t) x + b(Omega t) cos(w t)`` with
``b = [0; M^-1 f]`` is integrated with scipy's DOP853 from rest until the transients have decayed,
for excitation frequencies commensurate with the rotor speed, ``w = (a / q) Omega`` (a, q
integers, 2a not a multiple of q), so the steady response is periodic with ``P = q T`` and its
harmonics ``w + j Omega`` fall on distinct DFT bins ``a + q j`` of a window of length P (the
negative-frequency images land on ``-a - q j`` and never collide). The last window is Fourier
analysed; the window before it is returned too, so a caller can check that the transients have
decayed (the two agree).
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.integrate import solve_ivp


@dataclass(frozen=True)
class SimulatedHarmonics:
    """X_j (harmonic j at w + j Omega) per excitation (A,), harmonic (J,) and position coordinate (n,)."""

    harmonics: np.ndarray
    last: np.ndarray       # (A, J, n) complex, last window
    previous: np.ndarray   # (A, J, n) complex, the window before


def simulate_harmonics(system, forces: dict, numerators, q: int, n_windows: int, max_harmonic: int = 8,
                       samples_per_window: int = 2048, rtol: float = 1e-11) -> SimulatedHarmonics:
    """Integrate from rest for ``n_windows`` windows of ``q`` rotor periods, all excitation
    frequencies ``w = (a / q) Omega`` (a in ``numerators``) at once; return the harmonics of the
    last two windows of every position coordinate."""
    om = system.rotor_speed
    names = [c.name for c in system.coordinates]
    n = len(names)
    n_states = system.n_states
    f = np.zeros(n)
    for k, v in forces.items():
        f[names.index(k)] = v
    a = np.asarray(numerators, dtype=float)
    w = a / q * om
    n_exc = a.size

    def rhs(t, y):
        psi = np.array([om * t])
        amat = system.state_matrix(psi)[0]
        m = system.mck_function(psi)[0][0]
        b = np.concatenate([np.zeros(n), np.linalg.solve(m, f)])
        x = y.reshape(n_exc, n_states)
        return (x @ amat.T + np.cos(w * t)[:, None] * b[None, :]).ravel()

    period = q * 2 * np.pi / om
    t_end = n_windows * period
    dt = period / samples_per_window
    t_eval = t_end - 2 * period + dt * np.arange(2 * samples_per_window)
    sol = solve_ivp(rhs, (0.0, t_end), np.zeros(n_exc * n_states), method="DOP853", rtol=rtol,
                    atol=1e-14 * max(1.0, float(np.abs(f).max())), t_eval=t_eval)
    assert sol.success, sol.message
    x = sol.y.reshape(n_exc, n_states, -1)[:, :n, :]  # positions
    j = np.arange(-max_harmonic, max_harmonic + 1)
    windows = []
    for start in (0, samples_per_window):
        seg = x[:, :, start:start + samples_per_window]
        spec = np.fft.fft(seg, axis=2) / samples_per_window  # bin k: X_j / 2 at k = a + q j
        bins = (a.astype(int)[:, None] + q * j[None, :]) % samples_per_window  # (A, J)
        windows.append(2 * np.take_along_axis(spec, bins[:, None, :], axis=2).transpose(0, 2, 1))
    return SimulatedHarmonics(harmonics=j, last=windows[1], previous=windows[0])
