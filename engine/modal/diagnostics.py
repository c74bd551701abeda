"""Typed diagnostics of the modal methods (``ModalResult.diagnostics``): one frozen dataclass per
method, all with the time-invariance measure of the analysed system.

``time_invariance_error`` is max_psi |A_B(psi) - mean A_B| / |mean A_B| (Frobenius norms) of the
Coleman state matrix over azimuth (:func:`engine.core.coleman.time_invariance_error`): round-off
for an isotropic rotor.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

__all__ = ["Diagnostics", "ColemanDiagnostics", "FloquetDiagnostics", "ImplicitFloquetDiagnostics",
           "HillDiagnostics"]


@dataclass(frozen=True, kw_only=True)
class Diagnostics:
    """What every method reports."""

    time_invariance_error: float = math.nan


@dataclass(frozen=True, kw_only=True)
class ColemanDiagnostics(Diagnostics):
    """Coleman eigenanalysis of A_B (its azimuth average when anisotropic)."""


@dataclass(frozen=True, kw_only=True)
class FloquetDiagnostics(Diagnostics):
    """Classical Floquet analysis: ``n_steps`` Magnus steps of ``order`` per period (None for the
    closed-form factorisation of an isotropic rotor), ``step_size`` in s, the monodromy's
    ``multipliers`` rho_k, ``n_integrations`` (N integrations of the fundamental solution, 0 in
    closed form), ``multiblade``: integrated in multi-blade coordinates."""

    n_steps: int | None = None
    order: int = 6
    step_size: float | None = None
    multipliers: np.ndarray = field(default_factory=lambda: np.zeros(0, dtype=complex))
    n_integrations: int = 0
    closed_form: bool = False
    multiblade: bool = False


@dataclass(frozen=True, kw_only=True)
class ImplicitFloquetDiagnostics(Diagnostics):
    """Implicit (Arnoldi) Floquet analysis: one-period integrations used, exponents asked for,
    convergence and the largest exponent change of every Arnoldi step (1/s)."""

    n_steps: int = 0
    order: int = 6
    n_integrations: int = 0
    n_exponents: int = 0
    converged: bool = False
    eigenvalue_changes: tuple = ()


@dataclass(frozen=True, kw_only=True)
class HillDiagnostics(Diagnostics):
    """Hill's method: ``n_harmonics`` n (hypermatrix of size (2n+1) N), whether the expansion was
    in multi-blade (Coleman) coordinates, and how many eigenvalues qualified as basis copies;
    ``harmonic_step`` g: only the harmonics r = 0 mod g were expanded (hypermatrix of size
    (2 floor(n/g) + 1) N; engine.methods.hill.harmonic_step)."""

    n_harmonics: int = 0
    hypermatrix_size: int = 0
    coleman_form: bool = False
    basis_candidates: int = 0
    harmonic_step: int = 1
