"""Four-DOF edgewise turbine: rigid edgewise-hinged blades on a laterally moving tower top.

MODELS.md section 2. The model is non-dimensional in time psi_1 = Omega t (rotor period 2 pi).
Degrees of freedom ``u = [theta_1, theta_2, theta_3, ubar_t]`` with ``ubar_t = u_t / H``.
With ``d/dt = Omega d/dpsi`` the dimensional matrices for a given Omega (rad/s) are
``(M, Omega C, Omega^2 K)``, so every eigenvalue per unit psi is multiplied by Omega.

Nonlinear variant: ``M u'' + C u' + K u + C_nl u'^3 + K_nl u^3 = f`` (element-wise cubes, in psi
time), with ``C_nl = diag(g_b c_b (x3), g_t c_t)`` and ``K_nl = diag(d_b k_b (x3), d_t k_t)``.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..system import Coordinate, PeriodicSystem, second_order_system
from ..validation import check_finite, check_nonnegative, check_positive

__all__ = ["EdgewiseModel"]


@dataclass(frozen=True)
class EdgewiseModel:
    """Non-dimensional parameters of the edgewise model (MODELS.md section 2).

    Attributes
    ----------
    e : hub radius / tower height H
    J_t : (3 m_b + m_t) H^2 / J_b
    S_b : H S_b / J_b (blade static moment, scaled)
    k_t, c_t : tower stiffness and damping, k_t H^2/(J_b Omega^2), c_t H^2/(J_b Omega)
    k_b, c_b : blade hinge stiffness and damping, k_b/(J_b Omega^2), c_b/(J_b Omega)
    g_t, g_b : cubic damping factors of tower and blades (nonlinear variant; 0 = linear)
    d_t, d_b : cubic stiffness factors of tower and blades (nonlinear variant; 0 = linear)
    """

    e: float = 0.04
    J_t: float = 400.0
    S_b: float = 2.0
    k_t: float = 600.0
    c_t: float = 8.0
    k_b: float = 15.0
    c_b: float = 0.1
    g_t: float = 0.0
    g_b: float = 0.0
    d_t: float = 0.0
    d_b: float = 0.0

    def __post_init__(self):
        for name in ("J_t", "k_t", "k_b"):
            check_positive(name, getattr(self, name))
        for name in ("e", "S_b", "c_t", "c_b"):
            check_nonnegative(name, getattr(self, name))
        for name in ("g_t", "g_b", "d_t", "d_b"):
            check_finite(name, getattr(self, name))

    @property
    def is_linear(self) -> bool:
        return self.g_t == self.g_b == self.d_t == self.d_b == 0.0

    def mck_nondimensional(self, psi: np.ndarray):
        """M, C, K per unit psi (MODELS.md section 2) at blade-1 azimuths ``psi``; each (P, 4, 4)."""
        psi = np.asarray(psi, dtype=float)
        p = psi.size
        psij = psi[:, None] + 2 * np.pi * np.arange(3)[None, :] / 3
        c, s = np.cos(psij), np.sin(psij)
        t = 3
        m = np.zeros((p, 4, 4)); cm = np.zeros((p, 4, 4)); k = np.zeros((p, 4, 4))
        for j in range(3):
            m[:, j, j] = 1.0
            m[:, j, t] = m[:, t, j] = self.S_b * c[:, j]
            cm[:, j, j] = self.c_b
            cm[:, t, j] = -2 * self.S_b * s[:, j]
            k[:, j, j] = self.k_b + self.e * self.S_b
            k[:, t, j] = -self.S_b * c[:, j]
        m[:, t, t] = self.J_t
        cm[:, t, t] = self.c_t
        k[:, t, t] = self.k_t
        return m, cm, k

    def nonlinear_coefficients(self):
        """Diagonals of C_nl and K_nl (per unit psi), each of shape (4,)."""
        c_nl = np.array([self.g_b * self.c_b] * 3 + [self.g_t * self.c_t])
        k_nl = np.array([self.d_b * self.k_b] * 3 + [self.d_t * self.k_t])
        return c_nl, k_nl

    def mck(self, psi: np.ndarray, rotor_speed: float):
        """Dimensional (M, Omega C, Omega^2 K) for rotor speed Omega in rad/s."""
        m, c, k = self.mck_nondimensional(psi)
        return m, rotor_speed * c, rotor_speed ** 2 * k

    def system(self, rotor_speed: float = 1.0) -> PeriodicSystem:
        """Linear periodic system at rotor speed Omega (rad/s, > 0; default 1 rad/s)."""
        om = check_positive("rotor_speed", rotor_speed, "rad/s (the edgewise model is scaled by it)")
        coords = [Coordinate(f"theta_{j}", "edge", j) for j in (1, 2, 3)] + [Coordinate("tower", "tower")]
        return second_order_system("edgewise", coords, om, 3, lambda psi: self.mck(psi, om),
                                   parameters={"nondimensional": True})
