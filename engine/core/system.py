"""Linear periodic systems of rotor dynamics.

A linearised rotor about a steady state with mean rotor speed ``Omega`` (rad/s) is

.. math:: \\dot x = A(t) x, \\qquad A(t + T) = A(t), \\qquad T = 2\\pi/\\Omega,

written here as a function of the azimuth ``psi = Omega t`` of blade 1 (rad). Models give either a
second-order structural part ``M(psi) y'' + C(psi) y' + K(psi) y = 0`` (state ``x = [y, y']``),
optionally with extra first-order states, or the first-order matrix ``A(psi)`` directly. Every state
is tagged with the coordinate it belongs to (blade number and local name, or inertial) and its
derivative order, so the Coleman transformation, frequency identification and mode naming work on
any model unchanged (METHODS.md, "Coleman transformation").

All matrices are in physical time (seconds). Models written in non-dimensional time psi are
converted by the model (``d/dt = Omega d/dpsi``).
"""
from __future__ import annotations

from dataclasses import dataclass, field
from typing import Callable, Optional, Sequence

import numpy as np

from engine.core.validation import check_finite, require

__all__ = ["Coordinate", "State", "PeriodicSystem", "second_order_system"]


@dataclass(frozen=True)
class Coordinate:
    """One generalised coordinate.

    Attributes
    ----------
    name : str
        Unique name of the coordinate in the system, e.g. ``"theta_1"`` or ``"tilt"``.
    local : str
        Blade-local name shared by the same coordinate on every blade (``"flap"``), or the name of an
        inertial coordinate (``"tilt"``).
    blade : int or None
        Blade number 1..B for a coordinate in the rotating frame of one blade; ``None`` for a
        coordinate observed in the inertial frame (tower, nacelle, drivetrain, ...).
    """

    name: str
    local: str
    blade: Optional[int] = None

    @property
    def is_blade(self) -> bool:
        return self.blade is not None


@dataclass(frozen=True)
class State:
    """One entry of the first-order state vector: a coordinate and its derivative order.

    ``order`` is 0 for a position, 1 for a velocity, and ``None`` for a genuinely first-order state
    (e.g. an aerodynamic lag or dynamic stall state), which is never a mode-shape "position".
    """

    coordinate: Coordinate
    order: Optional[int] = 0

    @property
    def name(self) -> str:
        if self.order == 1:
            return self.coordinate.name + "_dot"
        return self.coordinate.name

    @property
    def is_position(self) -> bool:
        return self.order == 0


MatrixFunction = Callable[[np.ndarray], np.ndarray]


@dataclass(frozen=True)
class PeriodicSystem:
    """First-order linear periodic system ``x' = A(psi(t)) x`` with tagged states.

    Attributes
    ----------
    name : str
        Model name, e.g. ``"flapwise"``.
    states : tuple of State
        Description of every entry of ``x`` (length N).
    rotor_speed : float
        Mean rotor speed Omega in rad/s (>= 0). The period is ``T = 2 pi / Omega``.
    n_blades : int
        Number of blades B.
    state_matrix_function : callable
        ``psi -> A`` with ``psi`` an array of shape (P,) of blade-1 azimuths (rad) and ``A`` of shape
        (P, N, N) in 1/s. Must be 2 pi-periodic in psi.
    mck_function : callable, optional
        ``psi -> (M, C, K)`` each of shape (P, n, n) for a purely second-order system (SI units in
        physical time); kept for Coleman's second-order form and energy checks.
    parameters : dict
        Model parameters for reporting (JSON-serialisable values).
    mass_function : callable, optional
        ``psi -> M`` of shape (P, n, n), kg (or kg m^2), for a system whose structural part is second
        order but which has extra first-order states (no ``mck_function``): the mass matrix that
        multiplies y'' of the position coordinates, so a generalised force f enters the velocity
        rows as ``M^-1 f`` (:meth:`mass_matrix`).
    """

    name: str
    states: tuple
    rotor_speed: float
    n_blades: int
    state_matrix_function: MatrixFunction
    mck_function: Optional[Callable] = None
    parameters: dict = field(default_factory=dict)
    mass_function: Optional[Callable] = None

    def __post_init__(self):
        check_finite("rotor_speed", self.rotor_speed)
        require(self.rotor_speed >= 0, f"rotor_speed must be >= 0 rad/s, got {self.rotor_speed!r}")
        require(self.n_blades >= 1, f"n_blades must be >= 1, got {self.n_blades!r}")
        names = [s.name for s in self.states]
        require(len(set(names)) == len(names), f"state names must be unique, got {names}")
        for s in self.states:
            if s.coordinate.blade is not None:
                require(1 <= s.coordinate.blade <= self.n_blades,
                        f"state {s.name!r}: blade must be in 1..{self.n_blades}, got {s.coordinate.blade}")

    # ----------------------------------------------------------------------------------------------
    def cached(self, key: str, compute: Callable):
        """``compute()`` once per system and ``key`` (derived quantities such as the isotropy check
        or the spectral radius, which several methods and the result assembly need)."""
        cache = self.__dict__.setdefault("_derived_cache", {})  # frozen: bypass __setattr__
        if key not in cache:
            cache[key] = compute()
        return cache[key]

    @property
    def n_states(self) -> int:
        return len(self.states)

    @property
    def period(self) -> float:
        """Rotor period T = 2 pi / Omega in s (inf at standstill)."""
        return np.inf if self.rotor_speed == 0 else 2 * np.pi / self.rotor_speed

    @property
    def state_names(self) -> list:
        return [s.name for s in self.states]

    @property
    def position_indices(self) -> np.ndarray:
        return np.array([i for i, s in enumerate(self.states) if s.is_position], dtype=int)

    @property
    def coordinates(self) -> list:
        """Position coordinates in state order."""
        return [s.coordinate for s in self.states if s.is_position]

    def kinetic_weights(self) -> Optional[dict]:
        """Generalised mass per local coordinate name (azimuth-mean diagonal of M; None without
        ``mck_function``), the default weights of :class:`engine.modal.labels.Labelling`."""
        return self.cached("kinetic_weights", self._kinetic_weights)

    def _kinetic_weights(self) -> Optional[dict]:
        if self.mck_function is None:
            return None
        m = np.asarray(self.mck_function(2 * np.pi * np.arange(3) / 3)[0]).mean(axis=0)
        weights = {}
        for i, c in enumerate(self.coordinates):
            weights.setdefault(c.local, float(m[i, i]))
        return weights

    def mass_matrix(self, psi) -> Optional[np.ndarray]:
        """M(psi) of the position coordinates, shape (P, n, n) (from ``mck_function`` or
        ``mass_function``), or None when the system has neither."""
        psi = np.atleast_1d(np.asarray(psi, dtype=float))
        if self.mck_function is not None:
            return np.asarray(self.mck_function(psi)[0])
        if self.mass_function is not None:
            return np.asarray(self.mass_function(psi))
        return None

    def state_matrix(self, psi) -> np.ndarray:
        """A(psi) of shape (P, N, N) in 1/s for azimuths ``psi`` (rad); scalar psi gives (N, N)."""
        psi_arr = np.asarray(psi, dtype=float)
        scalar = psi_arr.ndim == 0
        a = np.asarray(self.state_matrix_function(np.atleast_1d(psi_arr)))
        n = self.n_states
        require(a.shape == (np.atleast_1d(psi_arr).size, n, n),
                f"state_matrix_function must return shape (P, {n}, {n}), got {a.shape}")
        return a[0] if scalar else a

    def state_matrix_at_time(self, t) -> np.ndarray:
        """A at time(s) t in s, azimuth psi = Omega t."""
        return self.state_matrix(self.rotor_speed * np.asarray(t, dtype=float))


def second_order_system(name: str, coordinates: Sequence[Coordinate], rotor_speed: float,
                        n_blades: int, mck: Callable, parameters: Optional[dict] = None,
                        ) -> PeriodicSystem:
    """Build the first-order system of ``M y'' + C y' + K y = 0``.

    .. math:: A = \\begin{bmatrix} 0 & I \\\\ -M^{-1}K & -M^{-1}C \\end{bmatrix}

    ``mck(psi)`` returns ``(M, C, K)`` with shapes (P, n, n) in physical time.
    """
    coords = tuple(coordinates)
    n = len(coords)
    states = tuple(State(c, 0) for c in coords) + tuple(State(c, 1) for c in coords)

    def state_matrix(psi):
        m, c, k = mck(psi)
        p = m.shape[0]
        a = np.zeros((p, 2 * n, 2 * n))
        a[:, :n, n:] = np.eye(n)
        minv_kc = np.linalg.solve(m, np.concatenate([k, c], axis=2))
        a[:, n:, :n] = -minv_kc[:, :, :n]
        a[:, n:, n:] = -minv_kc[:, :, n:]
        return a

    return PeriodicSystem(name=name, states=states, rotor_speed=float(rotor_speed), n_blades=n_blades,
                          state_matrix_function=state_matrix, mck_function=mck,
                          parameters=dict(parameters or {}))
