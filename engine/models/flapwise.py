"""Five-DOF flapwise turbine: rigid flap-hinged blades on a tilting and yawing nacelle.

MODELS.md section 1. Degrees of freedom ``u = [theta_1, theta_2, theta_3, theta_x, theta_z]``
(flap hinge angles of blades 1..3, nacelle tilt, nacelle yaw; rad), equations
``M(t) u'' + C(t) u' + K(t) u = 0`` with blade azimuth ``psi_j = Omega t + 2 pi (j-1)/3``
(zero pointing down).
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..system import Coordinate, PeriodicSystem, second_order_system
from ..validation import check_nonnegative, check_positive, require

__all__ = ["FlapwiseModel"]


@dataclass(frozen=True)
class FlapwiseModel:
    """Parameters of the five-DOF flapwise model (generic multi-MW turbine, MODELS.md table).

    Attributes
    ----------
    J_b : blade moment of inertia about the hinge, kg m^2
    J_x, J_z : nacelle/tower tilt and yaw inertia, kg m^2
    G_b : blade hinge stiffness, N m/rad; blade j has G_j = F_j G_b
    G_x, G_z : tilt and yaw stiffness, N m/rad
    c_b, c_x, c_z : blade, tilt and yaw damping, N m s/rad
    m_b : blade mass, kg
    L_s : tower top to hub distance, m
    blade_stiffness_factors : (F_1, F_2, F_3), dimensionless, > 0
    """

    J_b: float = 4e6
    J_x: float = 8e6
    J_z: float = 6e6
    G_b: float = 8e7
    G_x: float = 7e8
    G_z: float = 4e8
    c_b: float = 1e5
    c_x: float = 1e6
    c_z: float = 8e5
    m_b: float = 12e3
    L_s: float = 4.0
    blade_stiffness_factors: tuple = (1.0, 1.0, 1.0)

    def __post_init__(self):
        for name in ("J_b", "J_x", "J_z", "G_b", "G_x", "G_z", "m_b"):
            check_positive(name, getattr(self, name))
        for name in ("c_b", "c_x", "c_z", "L_s"):
            check_nonnegative(name, getattr(self, name))
        f = tuple(self.blade_stiffness_factors)
        require(len(f) == 3, f"blade_stiffness_factors needs 3 values (one per blade), got {len(f)}")
        for j, fj in enumerate(f, start=1):
            check_positive(f"blade_stiffness_factors[{j}]", fj)
        object.__setattr__(self, "blade_stiffness_factors", tuple(float(x) for x in f))

    @property
    def J_0(self) -> float:
        """J_0 = 3 m_b L_s^2, kg m^2."""
        return 3 * self.m_b * self.L_s ** 2

    @property
    def is_isotropic(self) -> bool:
        return len(set(self.blade_stiffness_factors)) == 1

    def standstill_symmetric_frequency_hz(self) -> float:
        """Hand-derived limit: at Omega = 0 the symmetric flap mode decouples from tilt and yaw
        (sum of c_j and s_j vanish), so f = sqrt(G_b / J_b) / (2 pi) (undamped), Hz."""
        return np.sqrt(self.G_b / self.J_b) / (2 * np.pi)

    def mck(self, psi: np.ndarray, rotor_speed: float):
        """M, C, K of MODELS.md section 1 at blade-1 azimuths ``psi`` (shape (P,)), each (P, 5, 5)."""
        om = float(rotor_speed)
        psi = np.asarray(psi, dtype=float)
        p = psi.size
        psij = psi[:, None] + 2 * np.pi * np.arange(3)[None, :] / 3
        c, s = np.cos(psij), np.sin(psij)
        jb = self.J_b
        g = self.G_b * np.asarray(self.blade_stiffness_factors)
        x, z = 3, 4
        m = np.zeros((p, 5, 5)); cm = np.zeros((p, 5, 5)); k = np.zeros((p, 5, 5))
        for j in range(3):
            m[:, j, j] = jb
            m[:, j, x] = m[:, x, j] = jb * c[:, j]
            m[:, j, z] = m[:, z, j] = -jb * s[:, j]
            cm[:, j, j] = self.c_b
            cm[:, j, x] = -2 * om * jb * s[:, j]
            cm[:, j, z] = -2 * om * jb * c[:, j]
            k[:, j, j] = g[j] + om ** 2 * jb
            k[:, x, j] = om ** 2 * jb * c[:, j]
            k[:, z, j] = -om ** 2 * jb * s[:, j]
        m[:, x, x] = self.J_x + 1.5 * jb + self.J_0
        m[:, z, z] = self.J_z + 1.5 * jb + self.J_0
        cm[:, x, x] = self.c_x
        cm[:, x, z] = -3 * om * jb
        cm[:, z, x] = 3 * om * jb
        cm[:, z, z] = self.c_z
        k[:, x, x] = self.G_x
        k[:, z, z] = self.G_z
        return m, cm, k

    def system(self, rotor_speed: float) -> PeriodicSystem:
        """Periodic system at rotor speed Omega (rad/s, >= 0)."""
        om = check_nonnegative("rotor_speed", rotor_speed, "rad/s")
        coords = [Coordinate(f"theta_{j}", "flap", j) for j in (1, 2, 3)]
        coords += [Coordinate("tilt", "tilt"), Coordinate("yaw", "yaw")]
        return second_order_system(
            "flapwise", coords, om, 3, lambda psi: self.mck(psi, om),
            parameters={"blade_stiffness_factors": list(self.blade_stiffness_factors)})
