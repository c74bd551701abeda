"""OpenFAST's multi-blade coordinate transformation (MBC3) and azimuth-averaged eigenanalysis.

Bir, "Multi-Blade Coordinate Transformation and its Application to Wind Turbine Analysis",
NREL/CP-500-42553 (2008), as implemented by openfast_toolbox (``linearization/mbc.py``,
``fx_mbc3`` and ``eiganalysis``), so results can be compared one to one with OpenFAST users'.

Blade coordinates of the B = 3 blades at azimuths ``psi_j = psi + 2 pi (j-1)/3`` (eq. 1; ``psi``
is the azimuth of the file, OpenFAST's convention) are written as ``q_j = q_0 + q_c cos psi_j +
q_s sin psi_j`` (eq. 4), i.e. ``q = T1 q_NR`` with ``t~ = [1, cos psi_j, sin psi_j]`` (eq. 9).
With ``T2 = dT1/dpsi`` (eq. 14/16a), ``T3 = d^2T1/dpsi^2`` (eq. 15/16b) and the state
``X = [q2, q2-dot, q1]`` the non-rotating state matrix is (eq. 29)

.. math::
    A_{NR} = \\mathrm{diag}(T_1^{-1}, T_1^{-1}, T_{1q}^{-1}) \\left( A
        \\begin{bmatrix} T_1 & 0 & 0 \\\\ \\Omega T_2 & T_1 & 0 \\\\ 0 & 0 & T_{1q} \\end{bmatrix} -
        \\begin{bmatrix} \\Omega T_2 & 0 & 0 \\\\ \\Omega^2 T_3 + \\dot\\Omega T_2 & 2 \\Omega T_2 & 0 \\\\
        0 & 0 & \\Omega T_{2q} \\end{bmatrix} \\right)

evaluated for every file at its azimuth and rotor speed, then averaged over the files
(``MBC.AvgA``, a plain mean whatever the azimuth spacing). The eigenvalues of the average with
positive imaginary part are the modes; OpenFAST reports the natural frequency ``|lambda|/(2 pi)``
(Hz), the damped frequency ``Im(lambda)/(2 pi)`` and the damping ratio ``-Re(lambda)/|lambda|``,
sorted by natural frequency.

In the non-rotating state the triplet of blade 1, 2, 3 holds the collective, cosine and sine
components (``q_0, q_c, q_s``) in that order, and the velocity states hold their time derivatives.
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from engine.core.coleman import time_invariance_error
from engine.core.validation import InputError
from engine.models.openfast_lin.lin_set import LinSet
from engine.models.openfast_lin.states import StateLayout

__all__ = ["mbc3_matrices", "mbc3_state_matrix", "mbc3_transform_matrix", "MBCTransform", "OpenFastMode",
           "MBCResult", "mbc_average", "eigen_analysis", "multiblade_names"]


def _blade_blocks(psi: np.ndarray, n_blades: int):
    """t~, its inverse, d t~/dpsi and d^2 t~/dpsi^2 for each azimuth: arrays (P, 3, 3)."""
    if n_blades != 3:
        raise InputError(f"OpenFAST's MBC3 transformation needs 3 blades; the states describe {n_blades}")
    az = psi[:, None] + 2 * np.pi * np.arange(3)[None, :] / 3  # eq. 1
    c, s = np.cos(az), np.sin(az)
    one, zero = np.ones_like(c), np.zeros_like(c)
    tt = np.stack([one, c, s], axis=-1)          # eq. 9: rows blades, columns (0, c, s)
    ttv = np.stack([one / 3, 2 * c / 3, 2 * s / 3], axis=-2)  # exact inverse for equal spacing
    tt2 = np.stack([zero, -s, c], axis=-1)       # eq. 16a
    tt3 = np.stack([zero, -c, -s], axis=-1)      # eq. 16b
    return tt, ttv, tt2, tt3


def _place(n: int, triplets: np.ndarray, block: np.ndarray, identity: bool) -> np.ndarray:
    """(P, n, n) matrix: identity (or zero) on non-rotating states, ``block`` on every triplet."""
    p = block.shape[0]
    out = np.zeros((p, n, n))
    if identity:
        out[:, np.arange(n), np.arange(n)] = 1.0
    for trip in triplets:
        out[:, trip[:, None], trip[None, :]] = block
    return out


@dataclass(frozen=True)
class MBCTransform:
    """The state transformation of Bir (2008) eq. 29 at P azimuths, arrays (P, N, N):
    ``X = matrix X_NR`` and ``X' = matrix X_NR' + R X_NR`` with ``R = r0 + Omega_dot r1``;
    ``inverse`` is the block-diagonal inverse of the position/velocity blocks."""

    matrix: np.ndarray
    inverse: np.ndarray
    r0: np.ndarray
    r1: np.ndarray


def mbc3_transform_matrix(layout: StateLayout, psi, omega) -> MBCTransform:
    """The :class:`MBCTransform` of eq. 29 at azimuths ``psi`` (rad, OpenFAST convention) and
    rotor speed ``omega`` (rad/s, scalar or per azimuth)."""
    psi = np.atleast_1d(np.asarray(psi, dtype=float))
    omega = np.broadcast_to(np.asarray(omega, dtype=float), psi.shape)[:, None, None]
    n2, n1 = layout.n_dof2, layout.n_dof1
    n = 2 * n2 + n1
    tt, ttv, tt2, tt3 = _blade_blocks(psi, layout.n_blades) if layout.n_blades else (None,) * 4
    p = psi.size
    t2r = layout.triplets2
    t1r = layout.triplets1 - 2 * n2 if layout.triplets1.size else layout.triplets1
    if layout.n_blades == 0:
        eye = np.broadcast_to(np.eye(n), (p, n, n)).copy()
        return MBCTransform(eye, eye.copy(), np.zeros((p, n, n)), np.zeros((p, n, n)))
    T1 = _place(n2, t2r, tt, True)
    T1v = _place(n2, t2r, ttv, True)
    T2 = _place(n2, t2r, tt2, False)
    T3 = _place(n2, t2r, tt3, False)
    T1q = _place(n1, t1r, tt, True)
    T1qv = _place(n1, t1r, ttv, True)
    T2q = _place(n1, t1r, tt2, False)
    a, b, c = slice(0, n2), slice(n2, 2 * n2), slice(2 * n2, n)
    L = np.zeros((p, n, n))
    L[:, a, a] = T1
    L[:, b, a] = omega * T2
    L[:, b, b] = T1
    L[:, c, c] = T1q
    Linv = np.zeros((p, n, n))
    Linv[:, a, a] = T1v
    Linv[:, b, b] = T1v
    Linv[:, c, c] = T1qv
    R0 = np.zeros((p, n, n))
    R0[:, a, a] = omega * T2
    R0[:, b, a] = omega ** 2 * T3
    R0[:, b, b] = 2 * omega * T2
    R0[:, c, c] = omega * T2q
    R1 = np.zeros((p, n, n))
    R1[:, b, a] = T2
    return MBCTransform(L, Linv, R0, R1)


def mbc3_state_matrix(a: np.ndarray, layout: StateLayout, psi, omega, omega_dot=0.0) -> np.ndarray:
    """Non-rotating ``A_NR`` of eq. 29 for state matrices ``a`` (P, N, N) in layout order at blade-1
    azimuths ``psi`` (P,) (rad, OpenFAST convention), rotor speeds ``omega`` (rad/s) and rotor
    accelerations ``omega_dot`` (rad/s^2)."""
    a = np.asarray(a, dtype=float)
    psi = np.atleast_1d(np.asarray(psi, dtype=float))
    tr = mbc3_transform_matrix(layout, psi, omega)
    L, Linv, R0, R1 = tr.matrix, tr.inverse, tr.r0, tr.r1
    od = np.broadcast_to(np.asarray(omega_dot, dtype=float), psi.shape)[:, None, None]
    return Linv @ (a @ L - (R0 + od * R1))


def mbc3_matrices(linset: LinSet) -> np.ndarray:
    """``A_NR`` of every file of ``linset`` with openfast_toolbox's rotor speed and acceleration
    (:meth:`LinSet.toolbox_rotor_speeds`), shape (P, N, N), 1/s."""
    speeds = linset.toolbox_rotor_speeds()
    om, omd = speeds.omega, speeds.omega_dot
    return mbc3_state_matrix(linset.state_matrices, linset.layout, linset.azimuths, om, omd)


def multiblade_names(layout: StateLayout) -> list:
    """Names of the non-rotating states: ``<local>:a0|a1|b1`` for collective/cosine/sine of a blade
    coordinate (engine's component names, OpenFAST's azimuth), ``_dot`` for velocities."""
    names = list(layout.state_names)
    comp = ["a0", "a1", "b1"]
    n2 = layout.n_dof2
    for trip in layout.triplets2:
        local = layout.states[trip[0]].coordinate.local
        for k, i in enumerate(trip):
            names[i] = f"{local}:{comp[k]}"
            names[i + n2] = f"{local}:{comp[k]}_dot"
    for trip in layout.triplets1:
        local = layout.states[trip[0]].coordinate.local
        for k, i in enumerate(trip):
            names[i] = f"{local}:{comp[k]}"
    return names


@dataclass(frozen=True)
class OpenFastMode:
    """One mode as openfast_toolbox's ``eiganalysis`` reports it.

    Attributes
    ----------
    eigenvalue : complex
        lambda of the averaged non-rotating matrix, 1/s (Im > 0).
    natural_frequency_hz : float
        |lambda| / (2 pi), Hz (OpenFAST's "NaturalFreq_Hz").
    damped_frequency_hz : float
        Im(lambda) / (2 pi), Hz.
    damping_ratio : float
        -Re(lambda) / |lambda|.
    shape : ndarray (N,) complex
        Eigenvector in non-rotating coordinates (layout order; see :func:`multiblade_names`).
    """

    eigenvalue: complex
    natural_frequency_hz: float
    damped_frequency_hz: float
    damping_ratio: float
    shape: np.ndarray = field(repr=False)


def eigen_analysis(a: np.ndarray) -> tuple:
    """Modes of ``a`` as openfast_toolbox's ``eiganalysis``: eigenvalues with Im > 0, sorted by
    natural frequency. Returns ``(modes, n_rigid_body)`` with ``n_rigid_body`` the number of
    eigenvalue pairs without oscillation (N/2-ish minus the oscillating modes, as the toolbox's
    ``NumRigidBodyModes`` for a purely second-order system)."""
    lam, vec = np.linalg.eig(np.asarray(a, dtype=float))
    keep = np.flatnonzero(lam.imag > 0)
    modes = []
    for k in keep:
        mag = abs(lam[k])
        modes.append(OpenFastMode(eigenvalue=complex(lam[k]), natural_frequency_hz=float(mag / (2 * np.pi)),
                                  damped_frequency_hz=float(lam[k].imag / (2 * np.pi)),
                                  damping_ratio=float(-lam[k].real / mag), shape=vec[:, k]))
    modes.sort(key=lambda m: m.natural_frequency_hz)
    return tuple(modes), int(np.sum(np.abs(lam.imag) <= 0))


@dataclass(frozen=True)
class MBCResult:
    """Azimuth-averaged MBC3 eigenanalysis of a linearisation set (OpenFAST's convention).

    Attributes
    ----------
    mbc_matrices : ndarray (P, N, N)
        ``A_NR`` of every file, 1/s.
    averaged_matrix : ndarray (N, N)
        Their plain mean (``MBC.AvgA``).
    modes : tuple of OpenFastMode
    names : list of str
        Non-rotating state names (:func:`multiblade_names`).
    rotor_speed : float
        Mean rotor speed (toolbox convention), rad/s.
    time_variation : float
        ``max_files |A_NR - mean| / |mean|`` (Frobenius): how far the multi-blade system is from
        time-invariant over the files (0 for an isotropic rotor).
    transformed : bool
        False if the states have no blade triplets (then A is averaged untransformed, as the toolbox).
    """

    mbc_matrices: np.ndarray = field(repr=False)
    averaged_matrix: np.ndarray = field(repr=False)
    modes: tuple
    names: list
    rotor_speed: float
    wind_speed: float
    azimuths: np.ndarray
    time_variation: float
    transformed: bool
    n_rigid_body: int

    @property
    def natural_frequencies_hz(self) -> np.ndarray:
        return np.array([m.natural_frequency_hz for m in self.modes])

    @property
    def damping_ratios(self) -> np.ndarray:
        return np.array([m.damping_ratio for m in self.modes])


def mbc_average(linset: LinSet) -> MBCResult:
    """MBC3 of every file, average over the files, eigenanalysis (openfast_toolbox ``fx_mbc3``)."""
    a_nr = mbc3_matrices(linset)
    avg = a_nr.mean(axis=0)
    modes, n_rigid = eigen_analysis(avg)
    variation = time_invariance_error(a_nr)
    om = linset.toolbox_rotor_speeds().omega
    return MBCResult(mbc_matrices=a_nr, averaged_matrix=avg, modes=modes, names=multiblade_names(linset.layout),
                     rotor_speed=float(np.mean(om)), wind_speed=linset.wind_speed, azimuths=linset.azimuths,
                     time_variation=variation, transformed=linset.layout.n_blades > 0, n_rigid_body=n_rigid)
