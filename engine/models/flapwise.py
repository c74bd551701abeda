"""Five-DOF flapwise turbine: rigid flap-hinged blades on a tilting and yawing nacelle.

MODELS.md section 1. Degrees of freedom ``u = [theta_1, theta_2, theta_3, theta_x, theta_z]``
(flap hinge angles of blades 1..3, nacelle tilt, nacelle yaw; rad), equations
``M(t) u'' + C(t) u' + K(t) u = 0`` with blade azimuth ``psi_j = Omega t + 2 pi (j-1)/3``
(zero pointing down).
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import ClassVar

import numpy as np

from engine.core.system import Coordinate, PeriodicSystem, second_order_system
from engine.core.validation import check_nonnegative
from engine.models.parameters import ROTOR_SPEED, ModelBase, SweepAxis, parameter

__all__ = ["FlapwiseModel"]


_CONST = dict(group="constants", positive=True)


@dataclass(frozen=True)
class FlapwiseModel(ModelBase):
    """The five-DOF flapwise model (generic multi-MW turbine, MODELS.md table) at one rotor speed.

    Every field is a declared :func:`~engine.models.parameters.parameter` (unit, bounds, doc); the
    physical constants default to the MODELS.md values.
    """

    NAME: ClassVar[str] = "flapwise"
    TITLE: ClassVar[str] = "Flapwise reference model (5 DOF)"
    DESCRIPTION: ClassVar[str] = (
        "Three rigid flap-hinged blades on a tilting and yawing nacelle (MODELS.md section 1). "
        "Unequal blade stiffness factors make the rotor anisotropic.")
    SWEEP_AXES: ClassVar[tuple] = (SweepAxis("rotor_speed", "rpm", (1.0, 30.0, 25), "rotor speed"),)

    rotor_speed: float = parameter(1.4, unit="rad/s", bounds=(0.0, 50.0), role=ROTOR_SPEED, step=0.01,
                                   label="Rotor speed", doc="Mean rotor speed Omega of the operating point.")
    blade_stiffness_factors: tuple = parameter(
        (1.0, 1.0, 1.0), unit="-", bounds=(0.01, 100.0), positive=True, isotropic="mean", group="anisotropy",
        step=0.01, label="Blade stiffness factors",
        doc="G_j = F_j G_b: hinge stiffness of each blade relative to G_b; unequal factors make the rotor "
            "anisotropic (the classic case is 1.1, 0.95, 0.95).")
    J_b: float = parameter(4e6, unit="kg m^2", doc="Blade moment of inertia about the flap hinge.", **_CONST)
    J_x: float = parameter(8e6, unit="kg m^2", doc="Nacelle/tower tilt inertia.", **_CONST)
    J_z: float = parameter(6e6, unit="kg m^2", doc="Nacelle/tower yaw inertia.", **_CONST)
    G_b: float = parameter(8e7, unit="N m/rad", doc="Blade flap hinge stiffness.", **_CONST)
    G_x: float = parameter(7e8, unit="N m/rad", doc="Tilt stiffness.", **_CONST)
    G_z: float = parameter(4e8, unit="N m/rad", doc="Yaw stiffness.", **_CONST)
    c_b: float = parameter(1e5, unit="N m s/rad", bounds=(0.0, 1e12), group="constants", doc="Blade hinge damping.")
    c_x: float = parameter(1e6, unit="N m s/rad", bounds=(0.0, 1e12), group="constants", doc="Tilt damping.")
    c_z: float = parameter(8e5, unit="N m s/rad", bounds=(0.0, 1e12), group="constants", doc="Yaw damping.")
    m_b: float = parameter(12e3, unit="kg", doc="Blade mass.", **_CONST)
    L_s: float = parameter(4.0, unit="m", bounds=(0.0, 1e3), group="constants", doc="Tower top to hub distance.")

    def __post_init__(self):
        self.validate_parameters()

    @property
    def J_0(self) -> float:
        """J_0 = 3 m_b L_s^2, kg m^2."""
        return 3 * self.m_b * self.L_s ** 2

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

    def system(self, rotor_speed: float | None = None) -> PeriodicSystem:
        """Periodic system at rotor speed Omega (rad/s, >= 0; default: the model's ``rotor_speed``)."""
        om = self.rotor_speed if rotor_speed is None else check_nonnegative("rotor_speed", rotor_speed, "rad/s")
        coords = [Coordinate(f"theta_{j}", "flap", j) for j in (1, 2, 3)]
        coords += [Coordinate("tilt", "tilt"), Coordinate("yaw", "yaw")]
        return second_order_system(
            "flapwise", coords, om, 3, lambda psi: self.mck(psi, om),
            parameters={"blade_stiffness_factors": list(self.blade_stiffness_factors)})
