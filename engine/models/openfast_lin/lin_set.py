"""A set of OpenFAST linearisation files of one operating point (one file per azimuth).

The files must describe the same model: the same continuous states (descriptions, rotating-frame
flags, derivative orders) and the same rotor speed and wind speed; their azimuths must differ.
State matrices are reordered to the MBC3 layout ``[q2, q2-dot, q1]`` (:mod:`.states`) and the files
sorted by azimuth, as openfast_toolbox's ``get_Mats`` does.
"""
from __future__ import annotations

import math
import os
from dataclasses import dataclass
from typing import Optional, Sequence

import numpy as np

from engine.core.validation import InputError, require
from engine.io.lin_file import LinFile, read_lin_file
from engine.models.openfast_lin.states import StateLayout, state_layout

__all__ = ["LinSet", "RotorSpeeds", "load_lin_set", "lin_set_from_files", "ROTOR_SPEED_TOLERANCE", "STANDSTILL_SPEED"]

#: rotor speeds of one set may differ by this much (rad/s; the header prints 4 decimals)
ROTOR_SPEED_TOLERANCE = 1e-3
#: wind speeds of one set may differ by this much (m/s)
WIND_SPEED_TOLERANCE = 1e-3
#: rotor speeds below this (rad/s) are standstill (trim noise, e.g. 0.0002 rad/s in a parked file)
STANDSTILL_SPEED = 1e-3
#: two files closer in azimuth than this (rad) are duplicates
AZIMUTH_TOLERANCE = 1e-6
#: largest |entry| of a state matrix A accepted, 1/s^2 in the stiffness blocks (real files have up
#: to about 3e4; 1e12 1/s^2 is a natural frequency of 160 kHz)
MAX_STATE_MATRIX_ENTRY = 1e12


@dataclass(frozen=True)
class RotorSpeeds:
    """Rotor speed ``omega`` (rad/s) and acceleration ``omega_dot`` (rad/s^2) per file, arrays (P,)."""

    omega: np.ndarray
    omega_dot: np.ndarray


@dataclass(frozen=True)
class LinSet:
    """Linearisations of one operating point at several azimuths.

    Attributes
    ----------
    files : tuple of LinFile
        Sorted by azimuth.
    layout : StateLayout
        State tags and MBC3 ordering (shared by all files).
    state_matrices : ndarray (P, N, N)
        ``A`` of every file in layout order, 1/s.
    azimuths : ndarray (P,)
        Blade-1 azimuth of every file in OpenFAST's convention (zero with blade 1 up), rad in [0, 2 pi).
    rotor_speed : float
        Mean header rotor speed, rad/s.
    wind_speed : float
        Mean header wind speed, m/s (NaN when the files do not give it).
    """

    files: tuple
    layout: StateLayout
    state_matrices: np.ndarray
    azimuths: np.ndarray
    rotor_speed: float
    wind_speed: float

    @property
    def n_files(self) -> int:
        return len(self.files)

    @property
    def n_states(self) -> int:
        return self.layout.n_states

    @property
    def paths(self) -> list:
        return [f.path for f in self.files]

    @property
    def is_standstill(self) -> bool:
        """Rotor speed below :data:`STANDSTILL_SPEED` (a parked rotor: no period, no whirl)."""
        return abs(self.rotor_speed) < STANDSTILL_SPEED

    @property
    def warnings(self) -> tuple:
        return self.layout.warnings

    def _op(self, table: str) -> np.ndarray:
        """Operating points (P, N) of ``states`` or ``state_derivatives`` in layout order."""
        return np.array([getattr(f, table).operating_point[self.layout.order] for f in self.files])

    def toolbox_rotor_speeds(self):
        """Rotor speed and acceleration per file as openfast_toolbox's ``get_Mats`` takes them.

        The header rotor speed, replaced by the derivative operating point of ElastoDyn's generator
        azimuth ``DOF_GeAz`` if present, plus that of the drivetrain twist ``DOF_DrTr`` if present;
        the acceleration from the derivative operating points of the corresponding velocities.
        Returns :class:`RotorSpeeds` (``omega``, ``omega_dot``: arrays (P,) in rad/s and rad/s^2).
        """
        omega = np.array([f.rotor_speed for f in self.files], dtype=float)
        omega_dot = np.zeros_like(omega)
        n2 = self.layout.n_dof2
        xdot = self._op("state_derivatives")
        desc = self.layout.descriptions
        for tag, replace in (("DOF_GeAz", True), ("DOF_DrTr", False)):
            for i in range(n2):
                if tag in desc[i]:
                    if np.all(np.isfinite(xdot[:, i])) and np.all(np.isfinite(xdot[:, i + n2])):
                        omega = xdot[:, i].copy() if replace else omega + xdot[:, i]
                        omega_dot = xdot[:, i + n2].copy() if replace else omega_dot + xdot[:, i + n2]
                    break
        return RotorSpeeds(omega, omega_dot)


def _same(a, b) -> bool:
    return tuple(a) == tuple(b)


def lin_set_from_files(files: Sequence[LinFile]) -> LinSet:
    """Check that ``files`` form one operating point and build the :class:`LinSet`."""
    files = list(files)
    require(len(files) >= 1, "a linearisation set needs at least one .lin file, got none")
    ref = files[0]
    if ref.n_states == 0:
        raise InputError(f"{ref.path}: the linearisation has no continuous states (nothing to analyse)")
    for f in files:
        for attr in ("rotor_speed", "azimuth"):
            if not math.isfinite(getattr(f, attr)):
                header = "Rotor Speed" if attr == "rotor_speed" else "Azimuth"
                raise InputError(f"{f.path}: the header has no '{header}:' line; it is needed to combine "
                                 "linearisations")
        a = f.A
        if a is not None and a.size and not np.abs(a).max() <= MAX_STATE_MATRIX_ENTRY:
            r, c = np.unravel_index(int(np.argmax(np.abs(a))), a.shape)
            raise InputError(f"{f.path}: matrix A, row {r + 1}, column {c + 1}: {a[r, c]:.4g} is beyond any physical "
                             f"rate (|A| entries up to {MAX_STATE_MATRIX_ENTRY:g}, natural frequencies up to about "
                             f"{MAX_STATE_MATRIX_ENTRY ** 0.5 / (2 * math.pi):.3g} Hz); is the file corrupt?")
        if f.rotor_speed < 0:
            raise InputError(f"{f.path}: 'Rotor Speed:' is {f.rotor_speed:g} rad/s (negative: the rotor turns "
                             "backwards); the analysis needs a rotor speed >= 0")
    for f in files[1:]:
        if f.n_states != ref.n_states:
            raise InputError(f"{f.path} has {f.n_states} continuous states but {ref.path} has {ref.n_states}; "
                             "the files are not one operating point of one model")
        for attr, label in (("descriptions", "state descriptions"), ("rotating", "'Rotating Frame?' flags"),
                            ("derivative_order", "derivative orders")):
            a, b = getattr(ref.states, attr), getattr(f.states, attr)
            if not _same(a, b):
                k = next(i for i, (x, y) in enumerate(zip(a, b)) if x != y)
                raise InputError(f"{f.path} and {ref.path} differ in their {label} (state {k + 1}: {b[k]!r} vs "
                                 f"{a[k]!r}); the files are not one model")
        tol = ROTOR_SPEED_TOLERANCE * (1 + abs(ref.rotor_speed))
        if abs(f.rotor_speed - ref.rotor_speed) > tol:
            raise InputError(f"{f.path} has rotor speed {f.rotor_speed:g} rad/s but {ref.path} has "
                             f"{ref.rotor_speed:g} rad/s; files of one operating point must share the rotor speed")
        if math.isfinite(f.wind_speed) and math.isfinite(ref.wind_speed) and \
                abs(f.wind_speed - ref.wind_speed) > WIND_SPEED_TOLERANCE * (1 + abs(ref.wind_speed)):
            raise InputError(f"{f.path} has wind speed {f.wind_speed:g} m/s but {ref.path} has "
                             f"{ref.wind_speed:g} m/s; files of one operating point must share the wind speed")
    files.sort(key=lambda f: f.azimuth)
    az = np.array([f.azimuth for f in files])
    for k in range(1, len(files)):
        if az[k] - az[k - 1] < AZIMUTH_TOLERANCE:
            raise InputError(f"{files[k].path} and {files[k - 1].path} have the same azimuth "
                             f"{az[k]:.6g} rad; each file of a set must be at its own azimuth")
    if len(files) > 1 and (az[0] + 2 * np.pi) - az[-1] < AZIMUTH_TOLERANCE:
        raise InputError(f"{files[0].path} and {files[-1].path} are at the same azimuth (0 and 2 pi)")
    layout = state_layout(ref.states.descriptions, ref.states.rotating, ref.states.derivative_order, ref.path)
    o = layout.order
    a = np.array([f.A[np.ix_(o, o)] for f in files])
    ws = np.array([f.wind_speed for f in files])
    return LinSet(files=tuple(files), layout=layout, state_matrices=a, azimuths=az,
                  rotor_speed=float(np.mean([f.rotor_speed for f in files])),
                  wind_speed=float(np.mean(ws)) if np.all(np.isfinite(ws)) else math.nan)


def load_lin_set(paths, overflow_value: Optional[float] = None) -> LinSet:
    """Read ``.lin`` files of one operating point (a path, a sequence of paths, or a directory).

    A directory gives all its ``*.lin`` files. Bad files raise :class:`InputError` naming file and
    line; files that do not belong together are refused.
    """
    if isinstance(paths, (str, os.PathLike)):
        p = os.fspath(paths)
        if os.path.isdir(p):
            names = sorted(os.path.join(p, n) for n in os.listdir(p) if n.lower().endswith(".lin"))
            require(bool(names), f"directory {p!r} contains no .lin files")
            paths = names
        else:
            paths = [p]
    paths = list(paths)
    require(len(paths) >= 1, "no .lin files given")
    return lin_set_from_files([read_lin_file(p, overflow_value=overflow_value) for p in paths])
