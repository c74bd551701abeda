"""Classical Floquet analysis (METHODS.md, "Classical Floquet analysis").

Fundamental solution phi(t) over one period from the N unit initial conditions (phi(0) = I) with
the Magnus propagator (sixth order by default, engine.core.propagator) over 2^n steps, monodromy C = phi(T), multipliers rho_k =
eig(C), exponents lambda_p,k = ln(rho_k)/T (principal branch, omega_p in ]-Omega/2, Omega/2]),
periodic mode shapes u_k(t) = phi(t) v_k exp(-lambda_k t). The modal frequency is identified
afterwards from the harmonic content of u_k (engine.modal.results.build_modes).
"""
from __future__ import annotations

import numpy as np
import scipy.linalg

from engine.modal.results import ModalResult, first_order_mask, make_result, participation_factors
from engine.core.propagator import DEFAULT_ORDER, Propagator, shape_sample_count, step_count
from engine.core.system import PeriodicSystem
from engine.core.validation import require

__all__ = ["floquet_analysis", "floquet_exponents"]


def floquet_exponents(monodromy: np.ndarray, period: float, left: bool = False):
    """Multipliers, principal characteristic exponents ln(rho)/T and eigenvectors of a monodromy
    matrix (with ``left``: also the left eigenvectors, last)."""
    if left:
        rho, vl, vec = scipy.linalg.eig(monodromy, left=True)
        return rho, np.log(rho.astype(complex)) / period, vec, vl
    rho, vec = scipy.linalg.eig(monodromy)
    return rho, np.log(rho.astype(complex)) / period, vec


def floquet_analysis(system: PeriodicSystem, n_steps: int | None = None,
                     order: int = DEFAULT_ORDER) -> ModalResult:
    """Floquet analysis with ``n_steps`` Magnus steps of ``order`` (4 or 6) per period (default:
    automatic, :func:`engine.core.propagator.step_count`)."""
    require(system.rotor_speed > 0,
            f"rotor_speed must be > 0 rad/s for the floquet method, got {system.rotor_speed!r}")
    n = n_steps or step_count(system, order=order)
    prop = Propagator(system, n, order)
    n_samples = shape_sample_count(system, n)
    phi, mono = prop.fundamental_solution(n_samples)
    period = system.period
    part = None
    if first_order_mask(system).any():
        rho, lam, vec, vl = floquet_exponents(mono, period, left=True)
        part = participation_factors(vec, vl)
    else:
        rho, lam, vec = floquet_exponents(mono, period)
    t = period * np.arange(n_samples) / n_samples
    # u_k(t_m) = phi(t_m) v_k exp(-lambda_k t_m)  -> (K, P, N)
    u = np.einsum("pij,jk->kpi", phi, vec) * np.exp(-np.outer(lam, t))[:, :, None]
    return make_result(system, "floquet", lam, u, participation=part,
                       info={"n_steps": n, "order": order, "step_size": prop.step_size, "multipliers": rho,
                             "n_integrations": system.n_states})
