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
from typing import ClassVar

import numpy as np

from engine.core.system import Coordinate, PeriodicSystem, second_order_system
from engine.core.validation import check_positive
from engine.models.parameters import ROTOR_SPEED, ModelBase, SweepAxis, parameter

__all__ = ["EdgewiseModel"]


_CONST = dict(group="constants")


@dataclass(frozen=True)
class EdgewiseModel(ModelBase):
    """The non-dimensional edgewise model (MODELS.md section 2) at one rotor speed.

    The non-dimensional constants (MODELS.md names; per unit psi = Omega t) default to the MODELS.md
    values; ``g_*``, ``d_*`` are the cubic factors of the nonlinear variant (0: linear), used by the
    time simulations of the identification.
    """

    NAME: ClassVar[str] = "edgewise"
    TITLE: ClassVar[str] = "Edgewise reference model (4 DOF, non-dimensional)"
    DESCRIPTION: ClassVar[str] = (
        "Three rigid edgewise-hinged blades on a laterally moving tower top (MODELS.md section 2). "
        "The model is non-dimensional in time, so every frequency scales with the rotor speed: the "
        "Campbell lines are straight rays.")
    SWEEP_AXES: ClassVar[tuple] = (SweepAxis("rotor_speed", "rpm", (1.0, 30.0, 25), "rotor speed"),)

    rotor_speed: float = parameter(1.0, unit="rad/s", bounds=(1e-3, 50.0), positive=True, role=ROTOR_SPEED,
                                   step=0.01, label="Rotor speed",
                                   doc="Mean rotor speed Omega (> 0): the model's time scale.")
    e: float = parameter(0.04, unit="-", bounds=(0.0, 10.0), doc="Hub radius / tower height H.", **_CONST)
    J_t: float = parameter(400.0, unit="-", bounds=(0.0, 1e9), positive=True,
                           doc="(3 m_b + m_t) H^2 / J_b.", **_CONST)
    S_b: float = parameter(2.0, unit="-", bounds=(0.0, 1e9), doc="H S_b / J_b (blade static moment, scaled).", **_CONST)
    k_t: float = parameter(600.0, unit="-", bounds=(0.0, 1e9), positive=True,
                           doc="Tower stiffness k_t H^2 / (J_b Omega^2).", **_CONST)
    c_t: float = parameter(8.0, unit="-", bounds=(0.0, 1e9), doc="Tower damping c_t H^2 / (J_b Omega).", **_CONST)
    k_b: float = parameter(15.0, unit="-", bounds=(0.0, 1e9), positive=True,
                           doc="Blade hinge stiffness k_b / (J_b Omega^2).", **_CONST)
    c_b: float = parameter(0.1, unit="-", bounds=(0.0, 1e9), doc="Blade hinge damping c_b / (J_b Omega).", **_CONST)
    g_t: float = parameter(0.0, unit="-", doc="Cubic damping factor of the tower (nonlinear variant).", **_CONST)
    g_b: float = parameter(0.0, unit="-", doc="Cubic damping factor of the blades (nonlinear variant).", **_CONST)
    d_t: float = parameter(0.0, unit="-", doc="Cubic stiffness factor of the tower (nonlinear variant).", **_CONST)
    d_b: float = parameter(0.0, unit="-", doc="Cubic stiffness factor of the blades (nonlinear variant).", **_CONST)

    def __post_init__(self):
        self.validate_parameters()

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

    def system(self, rotor_speed: float | None = None) -> PeriodicSystem:
        """Linear periodic system at rotor speed Omega (rad/s, > 0; default: the model's ``rotor_speed``)."""
        om = self.rotor_speed if rotor_speed is None else check_positive(
            "rotor_speed", rotor_speed, "rad/s (the edgewise model is scaled by it)")
        coords = [Coordinate(f"theta_{j}", "edge", j) for j in (1, 2, 3)] + [Coordinate("tower", "tower")]
        return second_order_system("edgewise", coords, om, 3, lambda psi: self.mck(psi, om),
                                   parameters={"nondimensional": True})
