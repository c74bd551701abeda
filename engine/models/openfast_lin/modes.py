"""Engine :class:`~engine.modal.results.ModalResult` for OpenFAST linearisation sets.

``mbc-average`` is OpenFAST's own answer (:func:`engine.models.openfast_lin.mbc.mbc_average`): eigenvalues of
the azimuth-averaged MBC3 matrix. Its eigenvector ``z`` (non-rotating coordinates) gives the
periodic physical shape ``u(psi) = L(psi) z`` (``X = L X_NR``, Bir 2008 eq. 29), from which the
engine's shared identification (:func:`engine.modal.results.make_result`) derives the whirl amplitudes,
harmonic spectra and labels exactly as for its own Coleman analysis. Frequencies in the result are
the engine's (damped, ``Im(lambda)/(2 pi)``); OpenFAST's natural frequencies ``|lambda|/(2 pi)``
are in ``diagnostics.natural_frequencies_hz`` in the same order.

The periodic methods (``floquet``, ``implicit-floquet``, ``hill``, ``coleman``) run on
:func:`engine.models.openfast_lin.periodic.periodic_system`.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, replace

import numpy as np

from engine.methods.registry import analyze
from engine.core.coleman import ISOTROPY_TOLERANCE, IsotropyCheck
from engine.modal.diagnostics import Diagnostics
from engine.modal.labels import Labelling
from engine.modal.results import ModalResult, make_result
from engine.core.system import PeriodicSystem
from engine.modal.openfast_labels import openfast_labeler
from engine.models.openfast_lin.lin_set import LinSet
from engine.models.openfast_lin.mbc import MBCResult, mbc3_transform_matrix, mbc_average
from engine.models.openfast_lin.periodic import periodic_system

__all__ = ["mbc_average_modes", "lin_modes", "lin_labelling", "LIN_METHODS", "MBCAverageDiagnostics"]

#: methods available for linearisation sets (``mbc-average`` plus the engine's)
LIN_METHODS = ("mbc-average", "floquet", "implicit-floquet", "hill", "coleman")

_SHAPE_SAMPLES = 64


@dataclass(frozen=True, kw_only=True)
class MBCAverageDiagnostics(Diagnostics):
    """OpenFAST's MBC3 average: files and azimuths (rad) of the set, its wind speed (m/s, nan if
    unknown), the rigid-body (zero) eigenvalues dropped, and OpenFAST's natural frequencies
    |lambda| / (2 pi) in Hz, in the order of the result's modes."""

    n_files: int = 0
    azimuths: tuple = ()
    wind_speed: float = math.nan
    n_rigid_body: int = 0
    natural_frequencies_hz: tuple = ()


def _averaged_system(linset: LinSet, mbc: MBCResult) -> PeriodicSystem:
    """Periodic system whose multi-blade matrix is the constant average (the Coleman approximation)."""
    layout = linset.layout
    om = mbc.rotor_speed
    avg = mbc.averaged_matrix
    n2 = layout.n_dof2

    def state_matrix(psi):
        psi_of = np.atleast_1d(np.asarray(psi, dtype=float)) - np.pi
        tr = mbc3_transform_matrix(layout, psi_of, om)
        L, r0 = tr.matrix, tr.r0
        ldot = r0.copy()
        ldot[:, n2:2 * n2, n2:2 * n2] *= 0.5
        return np.linalg.solve(np.swapaxes(L, 1, 2), np.swapaxes(L @ avg + ldot, 1, 2)).swapaxes(1, 2)

    return PeriodicSystem(name="openfast", states=layout.states, rotor_speed=om, n_blades=max(layout.n_blades, 1),
                          state_matrix_function=state_matrix,
                          parameters={"source": "openfast", "files": linset.paths})


def lin_labelling(linset: LinSet) -> Labelling:
    """Mode labels of a linearisation set: OpenFAST's vocabulary (``1st flap BW``); at standstill
    (no rotation, no whirl) the standing patterns ``1st flap tilt``, ``1st edge vertical``, ..."""
    return Labelling(labeler=openfast_labeler, standstill=linset.is_standstill)


def mbc_average_modes(linset: LinSet) -> ModalResult:
    """OpenFAST's azimuth-averaged MBC3 modes as an engine ``ModalResult`` (method ``mbc-average``).

    ``exact`` is False unless the files' multi-blade matrices agree to round-off (then the
    average is the time-invariant system itself); ``diagnostics`` (:class:`MBCAverageDiagnostics`)
    carries OpenFAST's natural frequencies, the number of files, azimuths and the time variation of
    ``A_NR`` (``time_invariance_error``).
    """
    mbc = mbc_average(linset)
    system = _averaged_system(linset, mbc)
    lam = np.array([m.eigenvalue for m in mbc.modes], dtype=complex)
    vec = np.array([m.shape for m in mbc.modes]).T if mbc.modes else np.zeros((linset.n_states, 0))
    psi = 2 * np.pi * np.arange(_SHAPE_SAMPLES) / _SHAPE_SAMPLES
    L = mbc3_transform_matrix(linset.layout, psi - np.pi, mbc.rotor_speed).matrix
    u = np.einsum("pij,jk->kpi", L, vec)
    iso = IsotropyCheck(coleman_matrices=mbc.mbc_matrices, variation=mbc.time_variation,
                        tolerance=ISOTROPY_TOLERANCE)
    exact = bool(iso.isotropic)
    msg = "" if exact else (
        f"OpenFAST convention: MBC3 of {linset.n_files} file(s) averaged over azimuth; A_NR varies by "
        f"{mbc.time_variation:.3g} (relative) between the files, so this is the azimuth-averaged "
        "approximation of the periodic system")
    diagnostics = MBCAverageDiagnostics(n_files=linset.n_files, azimuths=tuple(float(a) for a in linset.azimuths),
                                        wind_speed=linset.wind_speed, n_rigid_body=mbc.n_rigid_body)
    result = make_result(system, "mbc-average", lam, u, exact=exact, message=msg, isotropy=iso,
                         diagnostics=diagnostics, labelling=lin_labelling(linset))
    natural = tuple(abs(m.eigenvalue) / (2 * np.pi) for m in result.modes)
    return replace(result, diagnostics=replace(result.diagnostics, natural_frequencies_hz=natural))


def lin_modes(linset: LinSet, method: str = "mbc-average", fit_harmonics=None, **options) -> ModalResult:
    """Modes of a linearisation set with ``method`` (one of :data:`LIN_METHODS`); ``fit_harmonics``
    is the H of the azimuth fit (:func:`periodic_system`), ``options`` go to the engine method."""
    from engine.core.validation import check_choice, require
    check_choice("method", method, LIN_METHODS)
    if method == "mbc-average":
        require(fit_harmonics is None and not options,
                "fit harmonics and method options apply to the periodic methods, not to mbc-average")
        return mbc_average_modes(linset)
    if linset.is_standstill:
        require(method == "hill", f"method {method!r} needs a rotating rotor; the files are at standstill "
                                  "(use mbc-average, exact at standstill, or hill)")
    system = periodic_system(linset, n_harmonics=fit_harmonics)
    if method in ("floquet", "implicit-floquet"):
        require(system.rotor_speed > 0, f"method {method!r} needs a rotating rotor; the files are at standstill "
                                        "(use mbc-average or coleman)")
    return analyze(system, method=method, labelling=lin_labelling(linset), **options)
