"""Periodic state matrix A(psi) of an OpenFAST model from linearisations at several azimuths.

OpenFAST's own post-processing keeps only the azimuth average of the multi-blade matrix
(:mod:`.mbc`). Here the multi-blade matrix of every file (MBC3, Bir 2008 eq. 29, at the set's mean
rotor speed, steady rotor: Omega' = 0) is fitted over azimuth by least squares,

.. math:: A_{NR}(\\psi) \\approx C_0 + \\sum_{n=1}^{H} (C_n \\cos n\\psi + S_n \\sin n\\psi),

and transformed back to the blade coordinates, ``A(psi) = (L A_NR + L') L^-1`` (``X = L X_NR``,
``L' = dL/dt``), which is the periodic system an OpenFAST model linearises to. Fitting in
multi-blade coordinates is what makes few azimuths enough: an isotropic rotor has a constant
``A_NR`` (H = 0 is exact), whereas ``A`` in blade coordinates has a second harmonic already.

``H`` needs ``2H + 1 <= P`` files; uneven azimuths make the fit ill-conditioned. The condition
number of the least-squares design matrix is reported (sqrt 2 for P >= 2H + 1 equally spaced
azimuths); above :data:`CONDITION_WARNING` a :class:`AzimuthSamplingWarning` is issued and above
:data:`CONDITION_LIMIT` the fit is refused.

How much the azimuth average loses is measured twice: the relative size of the harmonics,
``sqrt(sum_n |C_n|^2 + |S_n|^2) / |C_0|`` (0 for a time-invariant multi-blade system), and the
second-order perturbation estimate of the shift of each eigenvalue from the average to the
periodic system (Hill's hypermatrix, perturbation about the block diagonal),

.. math:: \\Delta\\lambda_k = \\sum_{n \\ne 0} \\sum_m
          \\frac{(w_k^T F_{-n} v_m)(w_m^T F_n v_k)}{\\lambda_k - \\lambda_m + i n \\Omega},

``F_n`` the complex Fourier coefficients of ``A_NR`` (``A_NR = sum F_n e^{i n psi}``), ``v, w``
right and left eigenvectors of ``F_0`` (``w_k^T v_k = 1``).

Azimuth convention: OpenFAST's blade-1 azimuth is zero with blade 1 pointing up (ElastoDyn), the
engine's with blade 1 pointing down, so the engine system is ``A_engine(psi) = A(psi - pi)``.
Eigenvalues and whirl amplitudes do not depend on this choice of origin.
"""
from __future__ import annotations

import math
import warnings
from dataclasses import dataclass, field
from typing import Optional

import numpy as np

from engine.core.coleman import time_invariance_error
from engine.core.system import PeriodicSystem
from engine.core.validation import InputError, require
from engine.models.openfast_lin.lin_set import LinSet
from engine.models.openfast_lin.mbc import mbc3_state_matrix, mbc3_transform_matrix

__all__ = ["PeriodicFit", "periodic_fit", "periodic_system", "AzimuthSamplingWarning",
           "averaging_eigenvalue_shift", "AveragingShift", "RESONANCE_LIMIT", "CONDITION_WARNING", "CONDITION_LIMIT"]

#: design-matrix condition number above which the azimuth sampling is called uneven (warning):
#: three times that of evenly spaced azimuths (sqrt 2), i.e. errors in the files amplified 3x more
CONDITION_WARNING = 3 * np.sqrt(2)
#: above this the fit is refused
CONDITION_LIMIT = 1e6
#: resonance measure of :class:`AveragingShift` below which the perturbation estimate is reliable
RESONANCE_LIMIT = 0.1


class AzimuthSamplingWarning(UserWarning):
    """The azimuths of a linearisation set are too uneven for the requested harmonics."""


def _design(psi: np.ndarray, h: int) -> np.ndarray:
    cols = [np.ones_like(psi)]
    for n in range(1, h + 1):
        cols += [np.cos(n * psi), np.sin(n * psi)]
    return np.stack(cols, axis=1)


@dataclass(frozen=True)
class PeriodicFit:
    """Least-squares Fourier fit of the multi-blade state matrix over azimuth.

    Attributes
    ----------
    n_harmonics : int
        H.
    coefficients : ndarray (2H + 1, N, N)
        ``C_0, C_1, S_1, ..., C_H, S_H`` (1/s), azimuth in OpenFAST's convention.
    mbc_matrices : ndarray (P, N, N)
        ``A_NR`` of every file (at the mean rotor speed, Omega' = 0).
    azimuths : ndarray (P,)
        OpenFAST azimuths of the files, rad.
    rotor_speed : float
        rad/s.
    condition_number : float
        Of the (P, 2H + 1) design matrix.
    residual : float
        ``|A_NR - fit|_F / |A_NR|_F`` over all files (0 when P = 2H + 1: interpolation).
    harmonic_ratio : float
        ``sqrt(sum_n |C_n|^2 + |S_n|^2) / |C_0|``: size of the time-variation of the multi-blade
        system relative to its average.
    time_variation : float
        ``max_files |A_NR - mean| / |mean|`` directly from the files (as :class:`MBCResult`).
    """

    n_harmonics: int
    coefficients: np.ndarray = field(repr=False)
    mbc_matrices: np.ndarray = field(repr=False)
    azimuths: np.ndarray
    rotor_speed: float
    condition_number: float
    residual: float
    harmonic_ratio: float
    time_variation: float

    def mbc_matrix(self, psi) -> np.ndarray:
        """Fitted ``A_NR`` at OpenFAST azimuths ``psi`` (P,), shape (P, N, N)."""
        psi = np.atleast_1d(np.asarray(psi, dtype=float))
        return np.einsum("pk,kij->pij", _design(psi, self.n_harmonics), self.coefficients)

    def fourier_coefficient(self, n: int) -> np.ndarray:
        """Complex ``F_n`` with ``A_NR(psi) = sum_n F_n exp(i n psi)``."""
        if n == 0:
            return self.coefficients[0].astype(complex)
        m = abs(n)
        if m > self.n_harmonics:
            return np.zeros_like(self.coefficients[0], dtype=complex)
        c, s = self.coefficients[2 * m - 1], self.coefficients[2 * m]
        return (c - 1j * s) / 2 if n > 0 else (c + 1j * s) / 2


def _choose_harmonics(psi: np.ndarray, requested: Optional[int]):
    p = psi.size
    if requested is not None:
        h = int(requested)
        require(h >= 0, f"n_harmonics must be >= 0, got {requested!r}")
        require(2 * h + 1 <= p, f"n_harmonics = {h} needs at least {2 * h + 1} linearisation files at "
                                f"different azimuths; the set has {p}")
        cond = float(np.linalg.cond(_design(psi, h)))
        if cond > CONDITION_LIMIT:
            raise InputError(f"the {p} azimuths {np.round(psi, 4).tolist()} rad are too uneven to fit "
                             f"{h} harmonic(s) (condition number {cond:.3g} > {CONDITION_LIMIT:g}); use fewer "
                             "harmonics or linearise at evenly spaced azimuths")
        return h, cond
    h_max = h = (p - 1) // 2
    while h > 0 and np.linalg.cond(_design(psi, h)) > CONDITION_WARNING:
        h -= 1
    if h < h_max:
        warnings.warn(f"azimuths {np.round(psi, 4).tolist()} rad are too uneven for {h_max} harmonic(s) "
                      f"(condition number {np.linalg.cond(_design(psi, h_max)):.3g}); fitting {h} harmonic(s)"
                      + (" - the constant average, as OpenFAST's MBC3" if h == 0 else ""),
                      AzimuthSamplingWarning, stacklevel=3)
    return h, float(np.linalg.cond(_design(psi, h)))


def periodic_fit(linset: LinSet, n_harmonics: Optional[int] = None) -> PeriodicFit:
    """Fit ``A_NR(psi)`` over the azimuths of ``linset`` with ``n_harmonics`` harmonics.

    By default the largest H with ``2H + 1 <= P`` whose design matrix is well conditioned
    (condition number <= :data:`CONDITION_WARNING`). A requested H beyond what the files support
    raises :class:`InputError`; uneven azimuths give an :class:`AzimuthSamplingWarning`.
    """
    om = float(linset.rotor_speed)
    psi = linset.azimuths
    h, cond = _choose_harmonics(psi, n_harmonics)
    if cond > CONDITION_WARNING:
        warnings.warn(f"azimuths {np.round(psi, 4).tolist()} rad are uneven for {h} harmonic(s): the "
                      f"least-squares fit has condition number {cond:.3g} (sqrt(2) for even spacing); "
                      "higher harmonics of A(psi) are poorly determined", AzimuthSamplingWarning, stacklevel=2)
    a_nr = mbc3_state_matrix(linset.state_matrices, linset.layout, psi, om, 0.0)
    p, n, _ = a_nr.shape
    design = _design(psi, h)
    coef, *_ = np.linalg.lstsq(design, a_nr.reshape(p, n * n), rcond=None)
    coef = coef.reshape(-1, n, n)
    fit = np.einsum("pk,kij->pij", design, coef)
    scale = max(np.linalg.norm(a_nr), np.finfo(float).tiny)
    c0 = max(np.linalg.norm(coef[0]), np.finfo(float).tiny)
    return PeriodicFit(n_harmonics=h, coefficients=coef, mbc_matrices=a_nr, azimuths=psi, rotor_speed=om,
                       condition_number=cond, residual=float(np.linalg.norm(a_nr - fit) / scale),
                       harmonic_ratio=float(np.linalg.norm(coef[1:]) / c0),
                       time_variation=time_invariance_error(a_nr))


@dataclass(frozen=True)
class AveragingShift:
    """What the azimuth average loses, per eigenvalue of the average (module docstring).

    Attributes
    ----------
    eigenvalues : ndarray (N,)
        Eigenvalues lambda_k of the averaged multi-blade matrix F_0, 1/s.
    shift : ndarray (N,)
        Second-order estimate of (periodic exponent - lambda_k), 1/s.
    resonance : ndarray (N,)
        Largest ``sqrt(|coupling product|) / |lambda_k - lambda_m + i n Omega|`` over the terms. Below
        :data:`RESONANCE_LIMIT` the estimate is good to ~15 % (checked on the anisotropic flapwise
        model); above it the mode is near a combination resonance with another one (e.g. BW and FW
        flap 2 Omega apart), the modes interact strongly and only Floquet tells the shift.
    """

    eigenvalues: np.ndarray
    shift: np.ndarray
    resonance: np.ndarray


def averaging_eigenvalue_shift(fit: PeriodicFit) -> AveragingShift:
    """Second-order estimate of how far the periodic system's exponents lie from the eigenvalues
    of the azimuth average ``F_0`` (module docstring)."""
    f0 = fit.fourier_coefficient(0)
    lam, v = np.linalg.eig(f0)
    w = np.linalg.inv(v)  # rows: left eigenvectors with w_k v_k = 1
    om = fit.rotor_speed
    delta = np.zeros_like(lam)
    reso = np.zeros(lam.size)
    for n in range(1, fit.n_harmonics + 1):
        for k in (n, -n):
            fp = w @ fit.fourier_coefficient(k) @ v    # fp[m, j] = w_m F_k v_j
            fm = w @ fit.fourier_coefficient(-k) @ v   # fm[j, m] = w_j F_-k v_m
            den = lam[:, None] - lam[None, :] + 1j * k * om   # den[j, m]
            prod = fm * fp.T
            delta += np.sum(prod / den, axis=1)
            reso = np.maximum(reso, np.max(np.sqrt(np.abs(prod)) / np.maximum(np.abs(den), 1e-300), axis=1))
    return AveragingShift(eigenvalues=lam, shift=delta, resonance=reso)


def periodic_system(linset: LinSet, n_harmonics: Optional[int] = None, name: str = "openfast") -> PeriodicSystem:
    """The engine :class:`PeriodicSystem` of a linearisation set (see module docstring).

    States are tagged from the descriptions (:mod:`.states`): blade coordinates with blade number
    and shared local name, inertial ones with ``blade=None``; q-dot states have order 1, first-order
    states order None. At standstill (rotor speed below ``STANDSTILL_SPEED``) the system is the
    file's time-invariant ``A`` with rotor speed 0; a single rotating file gives ``H = 0``.
    ``parameters`` record the files and the fit measures. Its modes are named by
    :func:`engine.models.openfast_lin.modes.lin_labelling` (OpenFAST's vocabulary).
    """
    layout = linset.layout
    om = float(linset.rotor_speed)
    params = {"source": "openfast", "files": linset.paths, "wind_speed": linset.wind_speed,
              "azimuths": [float(a) for a in linset.azimuths]}
    if linset.is_standstill:
        om = 0.0
        if linset.n_files > 1:
            raise InputError(f"at standstill (rotor speed 0) the {linset.n_files} files are separate "
                             "configurations, not one periodic system; analyse one file at a time")
        a_const = linset.state_matrices[0].copy()
        params.update(n_harmonics=0, harmonic_ratio=math.nan, time_variation=math.nan)

        def state_matrix(psi):
            return np.broadcast_to(a_const, (np.size(psi),) + a_const.shape).copy()

        return PeriodicSystem(name=name, states=layout.states, rotor_speed=om,
                              n_blades=max(layout.n_blades, 1), state_matrix_function=state_matrix,
                              parameters=params)
    fit = periodic_fit(linset, n_harmonics)
    params.update(n_harmonics=fit.n_harmonics, condition_number=fit.condition_number,
                  fit_residual=fit.residual, harmonic_ratio=fit.harmonic_ratio,
                  time_variation=fit.time_variation)

    def state_matrix(psi):
        psi_of = np.atleast_1d(np.asarray(psi, dtype=float)) - np.pi
        a_nr = fit.mbc_matrix(psi_of)
        tr = mbc3_transform_matrix(layout, psi_of, om)
        L, r0 = tr.matrix, tr.r0
        # dL/dt: eq. 29's R has 2 Omega T2 in the velocity block where dL/dt has Omega T2
        n2 = layout.n_dof2
        ldot = r0.copy()
        ldot[:, n2:2 * n2, n2:2 * n2] *= 0.5
        return np.linalg.solve(np.swapaxes(L, 1, 2), np.swapaxes(L @ a_nr + ldot, 1, 2)).swapaxes(1, 2)

    return PeriodicSystem(name=name, states=layout.states, rotor_speed=om, n_blades=max(layout.n_blades, 1),
                          state_matrix_function=state_matrix, parameters=params)
