"""Classical Floquet analysis (METHODS.md, "Classical Floquet analysis").

Fundamental solution phi(t) over one period from the N unit initial conditions (phi(0) = I) with
the Magnus propagator (sixth order by default, engine.core.propagator) over 2^n steps, monodromy
C = phi(T), multipliers rho_k = eig(C), exponents lambda_p,k = ln(rho_k)/T (principal branch,
omega_p in ]-Omega/2, Omega/2]), periodic mode shapes u_k(t) = phi(t) v_k exp(-lambda_k t). The
modal frequency is identified afterwards from the harmonic content of u_k
(engine.modal.results.build_modes).

Isotropic rotor (:func:`engine.core.coleman.isotropy_check`: A_B constant to round-off): the
Floquet factorisation is known in closed form, ``phi(t) = T(psi(t)) exp(A_B t) T(0)^-1`` with the
Coleman transformation T, so C = T(0) exp(A_B T) T(0)^-1, rho_k = exp(mu_k T) for the eigenvalues
mu_k of A_B, v_k = T(0) w_k and u_k(t) = T(psi(t)) w_k exp((mu_k - lambda_k) t). No integration is
needed (opt-in ``closed_form=True``; the result equals the integrated one to the propagator's
accuracy, tests/methods/test_floquet_fast_paths.py; ``diagnostics.closed_form``).

Multi-blade integration (opt-in ``multiblade=True``): the same factorisation without isotropy.
The fundamental solution of ``z' = A_B(psi) z`` (:func:`engine.core.coleman.coleman_state_matrix`)
gives ``phi(t) = T(psi(t)) phi_B(t) T(0)^-1``, so C = T(0) phi_B(T) T(0)^-1 has the same
multipliers, v_k = T(0) w_k for the eigenvectors w_k of phi_B(T), and the multi-blade shapes are
``z_k(t) = phi_B(t) w_k exp(-lambda_k t)``. For a nearly isotropic rotor A_B varies only by the
anisotropy, while A varies at 1P to 3P by the blade-tower coupling itself; the Magnus error,
which vanishes for constant A, is then 10 to 1000 times smaller for the same steps (the
turbine's step count, :func:`engine.models.turbine.model.floquet_step_count`).
"""
from __future__ import annotations

import dataclasses
from dataclasses import dataclass

import numpy as np
import scipy.linalg

from engine.core.coleman import ColemanTransform, coleman_state_matrix, isotropy_check
from engine.modal.diagnostics import FloquetDiagnostics
from engine.modal.results import ModalResult, first_order_mask, make_result, participation_factors
from engine.core.propagator import DEFAULT_ORDER, Propagator, shape_sample_count, step_count
from engine.core.system import PeriodicSystem
from engine.core.validation import require

__all__ = ["floquet_analysis", "floquet_exponents", "FloquetExponents"]


@dataclass(frozen=True)
class FloquetExponents:
    """Eigen-decomposition of a monodromy matrix C: multipliers rho_k, principal characteristic
    exponents ln(rho_k)/T (1/s), right eigenvectors (columns) and, when asked, left ones."""

    multipliers: np.ndarray
    exponents: np.ndarray
    right: np.ndarray
    left: np.ndarray | None = None


def floquet_exponents(monodromy: np.ndarray, period: float, left: bool = False) -> FloquetExponents:
    """:class:`FloquetExponents` of a monodromy matrix over ``period`` T (s); ``left`` also
    computes the left eigenvectors (for participation factors)."""
    if left:
        rho, vl, vec = scipy.linalg.eig(monodromy, left=True)
    else:
        (rho, vec), vl = scipy.linalg.eig(monodromy), None
    return FloquetExponents(rho, np.log(rho.astype(complex)) / period, vec, vl)


def _periodic_samples(phi: np.ndarray, vec: np.ndarray, lam: np.ndarray, t: np.ndarray) -> np.ndarray:
    """Periodic shape samples ``phi(t_m) v_k exp(-lambda_k t_m)``, (K, P, N), of fundamental-matrix
    samples ``phi`` (P, N, N), real, and eigenvectors ``vec`` (N, K): one real product per part of
    ``vec`` with the samples' rows, laid out as make_result takes them (no transposed copy)."""
    p_n, n, _ = phi.shape
    rows = phi.reshape(p_n * n, n).T
    out = np.empty((vec.shape[1], p_n * n), dtype=complex)
    out.real = vec.real.T @ rows
    out.imag = vec.imag.T @ rows
    out = out.reshape(vec.shape[1], p_n, n)
    out *= np.exp(-np.outer(lam, t))[:, :, None]
    return out


def _shapes(transform: ColemanTransform, phi: np.ndarray, vec: np.ndarray, lam: np.ndarray, t: np.ndarray):
    """Periodic shapes u_k(t_m) = phi(t_m) v_k exp(-lambda_k t_m) and their multi-blade form
    z = T(psi_m)^-1 u, both (K, P, N)."""
    u = _periodic_samples(phi, vec, lam, t)
    return u, transform.to_multiblade(u, transform.system.rotor_speed * t)


def _closed_form(system: PeriodicSystem, iso, n_samples: int, first_order: bool):
    """Isotropic rotor: multipliers, exponents, multi-blade shapes and participation from A_B (module
    docstring)."""
    tr = ColemanTransform(system)
    period = system.period
    if first_order:
        mu, wl, w = scipy.linalg.eig(iso.mean, left=True)
    else:
        mu, w = scipy.linalg.eig(iso.mean)
    rho = np.exp(mu * period)
    lam = np.log(rho.astype(complex)) / period
    t = period * np.arange(n_samples) / n_samples
    z = w.T[:, None, :] * np.exp(np.outer(mu - lam, t))[:, :, None]      # (K, P, N), multi-blade
    part = None
    if first_order:  # of the monodromy's eigenvectors T(0) w and T(0)^-T w_l, as when integrated
        part = participation_factors(tr.matrix(0.0)[0] @ w, tr.inverse(0.0)[0].T @ wl)
    return rho, lam, z, part


def floquet_analysis(system: PeriodicSystem, n_steps: int | None = None,
                     order: int = DEFAULT_ORDER, closed_form: bool = False, multiblade: bool = False,
                     n_samples: int | None = None) -> ModalResult:
    """Floquet analysis with ``n_steps`` Magnus steps of ``order`` (4 or 6) per period (default:
    automatic, :func:`engine.core.propagator.step_count`). With ``closed_form`` an isotropic rotor
    uses the closed-form factorisation (module docstring) instead of the integration; with
    ``multiblade`` the integration runs in multi-blade coordinates (module docstring).
    ``n_samples``: azimuth samples of the mode shapes, a power of two (default
    :func:`engine.core.propagator.shape_sample_count`; more than ``n_steps``: see
    :meth:`engine.core.propagator.Propagator.fundamental_solution`)."""
    require(system.rotor_speed > 0,
            f"rotor_speed must be > 0 rad/s for the floquet method, got {system.rotor_speed!r}")
    if n_samples is not None:
        require(isinstance(n_samples, (int, np.integer)) and n_samples >= 1 and (n_samples & (n_samples - 1)) == 0,
                f"n_samples must be a power of two >= 1, got {n_samples!r}")
    first_order = bool(first_order_mask(system).any())
    period = system.period
    iso = isotropy_check(system)
    if closed_form and iso.isotropic:
        n_samples = shape_sample_count(system, n_steps or 2 ** 30)  # as many as when integrated
        rho, lam, z, part = _closed_form(system, iso, n_samples, first_order)
        return make_result(system, "floquet", lam, None, multiblade_samples=z, participation=part, isotropy=iso,
                           diagnostics=FloquetDiagnostics(closed_form=True, order=order, multipliers=rho,
                                                          n_integrations=0))
    n = n_steps or step_count(system, order=order)
    n_samples = n_samples or shape_sample_count(system, n)
    if multiblade and ColemanTransform(system).blade_groups:
        return _multiblade(system, n, order, n_samples, first_order, iso)
    prop = Propagator(system, n, order)
    phi, mono = prop.fundamental_solution(n_samples)
    fe = floquet_exponents(mono, period, left=first_order)
    rho, lam, vec = fe.multipliers, fe.exponents, fe.right
    part = participation_factors(vec, fe.left) if first_order else None
    t = period * np.arange(n_samples) / n_samples
    u, z = _shapes(ColemanTransform(system), phi, vec, lam, t)
    return make_result(system, "floquet", lam, u, multiblade_samples=z, participation=part, isotropy=iso,
                       diagnostics=FloquetDiagnostics(n_steps=n, order=order, step_size=prop.step_size,
                                                      multipliers=rho, n_integrations=system.n_states))


def _multiblade(system: PeriodicSystem, n: int, order: int, n_samples: int, first_order: bool, iso) -> ModalResult:
    """Floquet analysis integrated in multi-blade coordinates (module docstring)."""
    tr = ColemanTransform(system)
    period = system.period
    coleman = dataclasses.replace(system, name=system.name + " (multi-blade)",
                                  state_matrix_function=_ColemanMatrix(system), mck_function=None,
                                  mass_function=None)
    prop = Propagator(coleman, n, order)
    phi_b, mono_b = prop.fundamental_solution(n_samples)
    fe = floquet_exponents(mono_b, period, left=first_order)
    rho, lam, w = fe.multipliers, fe.exponents, fe.right
    part = None
    if first_order:  # of the monodromy's eigenvectors T(0) w and T(0)^-T w_l
        part = participation_factors(tr.matrix(0.0)[0] @ w, tr.inverse(0.0)[0].T @ fe.left)
    t = period * np.arange(n_samples) / n_samples
    z = _periodic_samples(phi_b, w, lam, t)      # multi-blade shapes (the physical ones: make_result)
    return make_result(system, "floquet", lam, None, multiblade_samples=z, participation=part, isotropy=iso,
                       diagnostics=FloquetDiagnostics(n_steps=n, order=order, step_size=prop.step_size,
                                                      multipliers=rho, n_integrations=system.n_states,
                                                      multiblade=True))


@dataclass(frozen=True)
class _ColemanMatrix:
    """Picklable ``psi -> A_B(psi)`` of a system (:func:`engine.core.coleman.coleman_state_matrix`)."""

    system: PeriodicSystem

    def __call__(self, psi) -> np.ndarray:
        return coleman_state_matrix(self.system, psi)
