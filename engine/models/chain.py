"""A chain of flapwise rotors: a large periodic test system for the implicit Floquet analysis.

``n_rotors`` copies of the five-DOF flapwise turbine of MODELS.md section 1 (engine.models.flapwise)
turn at the same rotor speed and azimuth. Rotor r (r = 1..R) has its own blade coordinates with the
local name ``flap_r<r>`` (so the Coleman transformation treats each rotor separately) and inertial
nacelle coordinates ``tilt_r<r>``, ``yaw_r<r>``. Neighbouring nacelles are coupled by weak tilt and
yaw springs

.. math:: V_c = \\tfrac12 k_{c,x} (\\theta_{x,r+1} - \\theta_{x,r})^2 + \\tfrac12 k_{c,z}
          (\\theta_{z,r+1} - \\theta_{z,r})^2, \\qquad k_{c,x} = \\kappa G_x,\\; k_{c,z} = \\kappa G_z,

added to K. The damping of rotor r (c_b, c_x, c_z) is scaled by ``1 + damping_growth (r - 1)`` so the
least damped modes (those of the first rotors) are well separated in Floquet-multiplier modulus,
and the nacelle stiffnesses by ``1 + stiffness_spread (r - 1)/(R - 1)`` (detuning, so the nacelle
modes stay localised). Arnoldi on the monodromy converges at a rate set by the modulus ratio
|rho_unwanted| / |rho_wanted| = exp((sigma_u - sigma_w) T); with the default growth 5 the blade modes of
rotor 2 (sigma about -0.07 1/s) are six times as damped as those of rotor 1 (-0.0125 1/s), a
modulus ratio of about 0.5 per period at Omega = 0.5 rad/s. With equal blade stiffness factors on
the three blades of every rotor the chain is isotropic and the Coleman analysis is exact;
``blade_stiffness_factors`` (the same for every rotor) gives the anisotropic variant. N = 10 R
states (R = 30: 300 states).

Units as in MODELS.md (kg m^2, N m/rad, N m s/rad); matrices in physical time.
"""
from __future__ import annotations

from dataclasses import dataclass, field, replace

import numpy as np

from engine.core.system import Coordinate, PeriodicSystem, State
from engine.core.validation import check_nonnegative, require
from engine.models.flapwise import FlapwiseModel

__all__ = ["RotorChainModel"]

_DOF = 5  # per rotor: three flap angles, tilt, yaw


@dataclass(frozen=True)
class RotorChainModel:
    """Parameters of the rotor chain.

    Attributes
    ----------
    n_rotors : int
        Number of rotors R (>= 1); the system has 10 R states.
    coupling : float
        kappa, coupling spring between neighbouring nacelles as a fraction of G_x (tilt) and G_z
        (yaw) of the base rotor, dimensionless, >= 0.
    damping_growth : float
        Damping of rotor r is (1 + damping_growth (r - 1)) times the base damping, >= 0.
    stiffness_spread : float
        Nacelle stiffness of rotor r is (1 + stiffness_spread (r - 1)/(R - 1)) times the base, >= 0.
    blade_stiffness_factors : (F_1, F_2, F_3)
        Blade stiffness factors of every rotor (unequal: anisotropic variant).
    base : FlapwiseModel
        The rotor (MODELS.md section 1 parameters by default).
    """

    n_rotors: int = 30
    coupling: float = 0.02
    damping_growth: float = 5.0
    stiffness_spread: float = 0.05
    blade_stiffness_factors: tuple = (1.0, 1.0, 1.0)
    base: FlapwiseModel = field(default_factory=FlapwiseModel)

    def __post_init__(self):
        require(isinstance(self.n_rotors, (int, np.integer)) and self.n_rotors >= 1,
                f"n_rotors must be an integer >= 1, got {self.n_rotors!r}")
        check_nonnegative("coupling", self.coupling)
        check_nonnegative("damping_growth", self.damping_growth)
        check_nonnegative("stiffness_spread", self.stiffness_spread)
        # validates the factors (3 values, each > 0)
        factors = tuple(self.blade_stiffness_factors)
        object.__setattr__(self, "base", replace(self.base, blade_stiffness_factors=factors))
        object.__setattr__(self, "blade_stiffness_factors", self.base.blade_stiffness_factors)

    @property
    def n_dof(self) -> int:
        return _DOF * self.n_rotors

    @property
    def is_isotropic(self) -> bool:
        return self.base.is_isotropic

    def rotor(self, r: int) -> FlapwiseModel:
        """The flapwise model of rotor r (1..R) with its damping and nacelle stiffness."""
        require(1 <= r <= self.n_rotors, f"rotor index must be in 1..{self.n_rotors}, got {r}")
        d = 1.0 + self.damping_growth * (r - 1)
        s = 1.0 + (self.stiffness_spread * (r - 1) / (self.n_rotors - 1) if self.n_rotors > 1 else 0.0)
        b = self.base
        return replace(b, c_b=d * b.c_b, c_x=d * b.c_x, c_z=d * b.c_z, G_x=s * b.G_x, G_z=s * b.G_z)

    def coordinates(self) -> list:
        coords = []
        for r in range(1, self.n_rotors + 1):
            coords += [Coordinate(f"theta_{j}_r{r}", f"flap_r{r}", j) for j in (1, 2, 3)]
            coords += [Coordinate(f"tilt_r{r}", f"tilt_r{r}"), Coordinate(f"yaw_r{r}", f"yaw_r{r}")]
        return coords

    def mck(self, psi: np.ndarray, rotor_speed: float):
        """Block matrices of the chain at blade-1 azimuths psi (P,): M, C, K of shape (P, 5R, 5R)."""
        psi = np.atleast_1d(np.asarray(psi, dtype=float))
        p, n = psi.size, self.n_dof
        m = np.zeros((p, n, n)); c = np.zeros((p, n, n)); k = np.zeros((p, n, n))
        for r in range(1, self.n_rotors + 1):
            sl = slice(_DOF * (r - 1), _DOF * r)
            m[:, sl, sl], c[:, sl, sl], k[:, sl, sl] = self.rotor(r).mck(psi, rotor_speed)
        self._add_coupling(k)
        return m, c, k

    def _add_coupling(self, k: np.ndarray) -> None:
        kc = (self.coupling * self.base.G_x, self.coupling * self.base.G_z)
        for r in range(self.n_rotors - 1):
            for off, kval in zip((3, 4), kc):  # tilt, yaw entries of the rotor block
                i, j = _DOF * r + off, _DOF * (r + 1) + off
                k[:, i, i] += kval
                k[:, j, j] += kval
                k[:, i, j] -= kval
                k[:, j, i] -= kval

    def state_matrix(self, psi: np.ndarray, rotor_speed: float) -> np.ndarray:
        """A = [[0, I], [-M^-1 K, -M^-1 C]] (1/s), shape (P, 10R, 10R).

        M is block diagonal (one 5 x 5 block per rotor), so M^-1 is formed blockwise instead of
        solving with the full 5R x 5R matrix at every azimuth (R^2 times cheaper)."""
        psi = np.atleast_1d(np.asarray(psi, dtype=float))
        p, n, big_r = psi.size, self.n_dof, self.n_rotors
        m, c, k = self.mck(psi, rotor_speed)
        blocks = np.stack([m[:, _DOF * r:_DOF * (r + 1), _DOF * r:_DOF * (r + 1)] for r in range(big_r)], axis=1)
        minv = np.linalg.inv(blocks)  # (P, R, 5, 5)
        mk = np.einsum("prij,prjk->prik", minv, k.reshape(p, big_r, _DOF, n)).reshape(p, n, n)
        mc = np.einsum("prij,prjk->prik", minv, c.reshape(p, big_r, _DOF, n)).reshape(p, n, n)
        a = np.zeros((p, 2 * n, 2 * n))
        a[:, :n, n:] = np.eye(n)
        a[:, n:, :n] = -mk
        a[:, n:, n:] = -mc
        return a

    def system(self, rotor_speed: float) -> PeriodicSystem:
        """Periodic system of the chain at rotor speed Omega (rad/s, >= 0)."""
        om = check_nonnegative("rotor_speed", rotor_speed, "rad/s")
        coords = self.coordinates()
        states = tuple(State(cd, 0) for cd in coords) + tuple(State(cd, 1) for cd in coords)
        return PeriodicSystem(
            name="rotor-chain", states=states, rotor_speed=om, n_blades=3,
            state_matrix_function=lambda psi: self.state_matrix(psi, om),
            mck_function=lambda psi: self.mck(psi, om),
            parameters={"n_rotors": int(self.n_rotors), "coupling": self.coupling,
                        "damping_growth": self.damping_growth, "stiffness_spread": self.stiffness_spread,
                        "blade_stiffness_factors": list(self.blade_stiffness_factors)})
