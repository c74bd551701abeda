"""Implicit Floquet analysis: Arnoldi iteration on the one-period transition matrix.

METHODS.md, "Implicit Floquet analysis" (after Bauchau & Nikishkov 2001). The product of the
monodromy Phi(T, 0) with a vector is one integration over a period (the same Magnus propagator as
the classical analysis, applied to the vector). With p_1 a unit vector, for n = 1..m:
a = Phi p_n, Gram-Schmidt against p_1..p_n (twice: explicit re-orthogonalisation) gives the
Hessenberg column h_{.,n} and p_{n+1} = b/|b|. The eigenvalues of H_m approximate the multipliers
of largest modulus (the least damped modes); mode shapes u_k(t) = [phi(t) p_1 ... phi(t) p_m] w_k
exp(-lambda_k t). Iteration stops when the requested exponents are unchanged within ``tol``
(1/s) over three successive steps, or when the Krylov space becomes invariant.

scipy.sparse.linalg.eigs (ARPACK) would hide the individual steps, so neither the per-step
convergence test of the method nor the trajectories needed for the mode shapes would be available;
hence the short hand-written loop.
"""
from __future__ import annotations

import numpy as np
import scipy.linalg

from engine.modal.diagnostics import ImplicitFloquetDiagnostics
from engine.modal.results import ModalResult, first_order_mask, make_result, participation_factors
from engine.core.propagator import DEFAULT_ORDER, Propagator, shape_sample_count, step_count
from engine.core.system import PeriodicSystem
from engine.core.validation import require

__all__ = ["implicit_floquet_analysis"]

#: below this many states the step propagators are formed once (cheap); above, expm_multiply
DENSE_STATE_LIMIT = 64


def _match_change(current: np.ndarray, previous: np.ndarray) -> float:
    """Largest distance from each current exponent to the nearest previous one (1/s)."""
    if previous is None or previous.size < current.size:
        return np.inf
    return float(np.max(np.min(np.abs(current[:, None] - previous[None, :]), axis=1)))


def implicit_floquet_analysis(system: PeriodicSystem, n_exponents: int | None = None,
                              n_steps: int | None = None, tol: float = 1e-10,
                              max_iterations: int | None = None, n_shape_samples: int | None = None,
                              seed: int = 0, order: int = DEFAULT_ORDER) -> ModalResult:
    """Arnoldi-based Floquet analysis of the ``n_exponents`` least damped exponents.

    Parameters
    ----------
    n_exponents : int, optional
        Number of exponents (both members of a conjugate pair count) to converge; default all
        states for systems up to 24 states, else 12.
    n_steps : int, optional
        Magnus steps per period (default automatic, as the classical analysis).
    tol : float
        Convergence tolerance on the exponents, 1/s, over three successive Arnoldi steps.
    max_iterations : int, optional
        Maximum Krylov dimension (period integrations), default N.
    n_shape_samples : int, optional
        Azimuth samples stored per trajectory for the approximate periodic mode shapes (default
        enough to resolve the harmonics of the fastest dynamics, at most 1024).
    """
    require(system.rotor_speed > 0,
            f"rotor_speed must be > 0 rad/s for the implicit-floquet method, got {system.rotor_speed!r}")
    n = system.n_states
    n_exp = n_exponents or (n if n <= 24 else 12)
    require(1 <= n_exp <= n, f"n_exponents must be in [1, {n}], got {n_exp}")
    m_max = min(max_iterations or n, n)
    steps = n_steps or step_count(system, order=order)
    prop = Propagator(system, steps, order)
    n_shape_samples = min(n_shape_samples or min(shape_sample_count(system, steps, minimum=64), 1024), steps)
    step_mats = prop.step_matrices() if n <= DENSE_STATE_LIMIT else None
    period = system.period

    rng = np.random.default_rng(seed)
    p = np.zeros((n, m_max + 1))
    traj = np.zeros((m_max, n_shape_samples, n))
    h = np.zeros((m_max + 1, m_max))
    v = rng.standard_normal(n)
    p[:, 0] = v / np.linalg.norm(v)
    history = []
    changes = []  # largest change of the requested exponents per step, 1/s
    stable = 0
    converged = False
    m_used = 0
    lam = vec_h = None
    for k in range(m_max):
        a, samples = prop.apply(p[:, k], n_samples=n_shape_samples, step_matrices=step_mats)
        traj[k] = samples
        for _ in range(2):  # classical Gram-Schmidt with one explicit re-orthogonalisation
            c = p[:, :k + 1].T @ a
            a = a - p[:, :k + 1] @ c
            h[:k + 1, k] += c
        h[k + 1, k] = np.linalg.norm(a)
        m_used = k + 1
        rho, w = scipy.linalg.eig(h[:m_used, :m_used])
        rank = np.argsort(-np.abs(rho))
        rho, w = rho[rank], w[:, rank]
        lam_all = np.log(rho.astype(complex)) / period
        current = lam_all[:n_exp] if m_used >= n_exp else None
        invariant = h[k + 1, k] <= 1e-13 * np.abs(h[:m_used, :m_used]).max()
        if current is not None:
            change = _match_change(current, history[-1] if history else None)
            stable = stable + 1 if change <= tol else 0
            history.append(current)
            changes.append(change)
        lam, vec_h = lam_all, w
        if invariant or stable >= 3:
            converged = True
            break
        p[:, k + 1] = a / h[k + 1, k]
    keep = min(n_exp, m_used)
    part = None
    if first_order_mask(system).any():
        # left eigenvectors of H approximate those of the monodromy in the Krylov space
        rho, yl, w = scipy.linalg.eig(h[:m_used, :m_used], left=True)
        rank = np.argsort(-np.abs(rho))[:keep]
        lam, vec_h = np.log(rho[rank].astype(complex)) / period, w[:, rank]
        basis = p[:, :m_used]
        part = participation_factors(basis @ vec_h, basis @ yl[:, rank])
    else:
        lam, vec_h = lam[:keep], vec_h[:, :keep]
    t = period * np.arange(n_shape_samples) / n_shape_samples
    u = np.einsum("kpi,kq->qpi", traj[:m_used], vec_h) * np.exp(-np.outer(lam, t))[:, :, None]
    msg = "" if converged else (f"implicit Floquet did not converge {n_exp} exponents to {tol:g} 1/s "
                                f"within {m_used} period integrations")
    return make_result(system, "implicit-floquet", lam, u, success=converged, message=msg, participation=part,
                       diagnostics=ImplicitFloquetDiagnostics(n_steps=steps, order=order, n_integrations=m_used,
                                                              n_exponents=n_exp, converged=converged,
                                                              eigenvalue_changes=tuple(changes)))
