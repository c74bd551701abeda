"""Whirl of rotor motion (METHODS.md): whirl amplitudes of a mode and the whirl direction of one
blade harmonic. The one definition of the classification; the CLI and the dashboard show it.

Convention: blade b sits at azimuth psi_b = Omega t + 2 pi (b-1)/B. A multi-blade (inertial)
pattern ``a_1 cos psi + b_1 sin psi`` oscillating as exp(i omega t) splits into

.. math:: a_1 \\cos\\psi_b + b_1 \\sin\\psi_b
          = \\tfrac12 (a_1 - i b_1)\\, e^{i \\psi_b} + \\tfrac12 (a_1 + i b_1)\\, e^{-i \\psi_b},

a backward whirl (the disc pattern cos(omega t + psi) turns against the rotor) of amplitude
A_BW = |a_1 - i b_1|/2 and a forward whirl (cos(omega t - psi), turns with the rotor) of amplitude
A_FW = |a_1 + i b_1|/2. Seen by the blades, the BW part is the harmonic exp(i (omega + Omega) t)
with blade phases phi_b = phi_1 + 2 pi (b-1)/B and the FW part the harmonic
exp(i (omega - Omega) t) with phi_b = phi_1 - 2 pi (b-1)/B, whatever the sign of omega - Omega.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

__all__ = ["WhirlAmplitudes", "blade_harmonic_whirl", "whirl_amplitudes"]


@dataclass(frozen=True)
class WhirlAmplitudes:
    """Symmetric A_0, backward A_BW and forward A_FW whirl amplitudes of a blade coordinate."""

    symmetric: float
    backward: float
    forward: float


def whirl_amplitudes(a0: complex, a1: complex, b1: complex) -> WhirlAmplitudes:
    """Symmetric, backward and forward whirl amplitudes (METHODS.md, B = 3):

    A_0 = |a_0|, A_BW = |a_1 - i b_1| / 2, A_FW = |a_1 + i b_1| / 2, which is
    0.5 sqrt((Re a1 + Im b1)^2 + (Re b1 - Im a1)^2) and 0.5 sqrt((Re a1 - Im b1)^2 + (Re b1 + Im a1)^2).
    """
    return WhirlAmplitudes(float(abs(a0)), float(0.5 * abs(a1 - 1j * b1)), float(0.5 * abs(a1 + 1j * b1)))


def blade_harmonic_whirl(blade_coefficients: np.ndarray) -> str:
    """Whirl direction of one harmonic of a blade coordinate from its complex coefficients U_b of
    exp(i w t) on the B blades (METHODS.md: blade b written as cos(w t + phi_b), phi_b = arg U_b):
    ``S`` if the blades move in phase, ``BW`` if phi_b = phi_1 + 2 pi (b-1)/B, ``FW`` if
    phi_b = phi_1 - 2 pi (b-1)/B; for B = 2, ``S`` or ``alt`` (alternating); "" if all vanish.

    Decided by the largest discrete Fourier component across the blades
    sum_b U_b exp(-i k 2 pi (b-1)/B), k = 0 (S), 1 (BW), -1 (FW).

    The response frequency w of the harmonic keeps its sign: a negative w is not rewritten as the
    conjugate motion at |w|. By the identity in the module docstring, the FW part of an inertial
    whirl at omega appears in the blades at w = omega - Omega with the FW phase order also when
    omega < Omega (w < 0); conjugating would call that forward-turning pattern BW.
    """
    u = np.asarray(blade_coefficients, dtype=complex)
    b = u.size
    ph = 2 * np.pi * np.arange(b) / b
    if b >= 3:
        comps = {"S": abs(u.sum()), "BW": abs((u * np.exp(-1j * ph)).sum()),
                 "FW": abs((u * np.exp(1j * ph)).sum())}
    else:
        comps = {"S": abs(u.sum()), "alt": abs((u * np.exp(-1j * ph)).sum()) if b == 2 else 0.0}
    best = max(comps, key=comps.get)
    return best if comps[best] > 0 else ""
