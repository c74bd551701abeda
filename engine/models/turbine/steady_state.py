"""Steady state of the aeroelastic turbine (MODELS.md section 3; METHODS.md "Periodic steady state
by finite differences").

Isotropic conditions (axisymmetric inflow, no gravity, isotropic rotor): the deflection is constant
in the blade frames, so one azimuth suffices. With q' = 0 and f' = 0 the equations of
:mod:`engine.models.turbine.aeroelastic` reduce to

.. math:: K(0) q - F_s(0) - Q_a(0, q, 0, f) = 0, \\qquad g(0, q, 0, f) = 0,

solved by Newton's method with the analytic structural and numerical aerodynamic Jacobians.

Anisotropic conditions (shear, yaw, tilt, gravity, icing, stiffness or pitch imbalance): the
periodic solution y(t + T) = y(t) of y' = F(t, y) on m equal intervals of the period T with the
central difference at the interval midpoints (trapezoidal rule) and y_0 = y_m:

.. math:: R_i = y_i - y_{i-1} - \\frac h2 \\left(F(t_{i-1}, y_{i-1}) + F(t_i, y_i)\\right) = 0,
    \\quad i = 1..m,

one block-bidiagonal cyclic system of size mN. Newton's method with the blocks
``I - h/2 A_i`` (diagonal) and ``-I - h/2 A_{i-1}`` (sub-diagonal, cyclic), solved by condensation
to one period (:class:`CyclicTrapezoidSolver`, m batched N x N solves and one N x N
factorisation instead of a sparse LU of size mN). This finds the periodic state directly, also
where it is unstable (a time simulation would diverge), in a handful of iterations.
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
import scipy.linalg

from engine.core.linalg import stacked_inv
from engine.core.validation import require
from engine.core.fourier import real_fourier_coefficients, real_fourier_evaluate
from engine.models.turbine.aeroelastic import AeroelasticModel

__all__ = ["SteadyState", "isotropic_steady_state", "periodic_steady_state", "solve_steady_state",
           "SteadyStateError", "CyclicTrapezoidSolver"]


class SteadyStateError(RuntimeError):
    """Newton iteration of the steady state did not converge."""


@dataclass(frozen=True, eq=False)
class SteadyState:
    """Steady (constant or periodic) solution of the aeroelastic equations.

    Attributes
    ----------
    azimuths : ndarray (m,)
        Blade-1 azimuths of the nodes, rad (one node for a constant state).
    states : ndarray (m, N)
        y = (q, q', f) at the nodes.
    periodic : bool
        False: constant in the blade frames (isotropic); True: periodic over one revolution.
    residual : float
        Max-norm of the discrete equations at the solution (scaled like y).
    iterations : int
        Newton iterations.
    """

    azimuths: np.ndarray
    states: np.ndarray
    periodic: bool
    residual: float
    iterations: int
    _coef: np.ndarray = field(default=None, repr=False)

    def at(self, psi) -> np.ndarray:
        """States at azimuths psi (P,), (P, N): constant, or the trigonometric interpolant."""
        psi = np.atleast_1d(np.asarray(psi, dtype=float))
        if not self.periodic:
            return np.broadcast_to(self.states[0], (psi.size, self.states.shape[1])).copy()
        return real_fourier_evaluate(self._coef, self.azimuths.size, psi)


class CyclicTrapezoidSolver:
    """Solver of the Newton equations of the periodic trapezoidal discretisation,

    .. math:: (I - \\tfrac h2 A_i)\\, d_i - (I + \\tfrac h2 A_{i-1})\\, d_{i-1} = r_i,
        \\quad i = 1..m, \\quad d_0 = d_m,

    by condensation: with ``L_i = (I - h/2 A_i)^-1`` and the one-step maps
    ``P_i = L_i (I + h/2 A_{i-1})``, ``d_i = P_i d_{i-1} + L_i r_i``, so
    ``(I - P_m ... P_1) d_m = s_m`` where ``s`` is the recursion from zero. The trapezoidal maps are
    A-stable (|P_i| <= 1 for damped dynamics), so the recursion is well conditioned; the system for
    ``d_m`` is singular exactly where the sparse block system is (a Floquet multiplier of the
    discretisation equal to 1). Same solution as a sparse LU of the whole (m N) system
    (tests/models/turbine/test_fast_paths.py), at the cost of m batched N x N inverses.

    ``a``: the state matrices A_i at the nodes, (m, N, N), 1/s; ``h``: the interval, s.
    """

    def __init__(self, a: np.ndarray, h: float):
        n = a.shape[1]
        eye = np.eye(n)
        self.inv = stacked_inv(eye - 0.5 * h * a)                         # L_i
        self.maps = self.inv @ (eye + 0.5 * h * np.roll(a, 1, axis=0))    # P_i (node i-1 -> i)
        period_map = eye
        for p_i in self.maps:
            period_map = p_i @ period_map
        self.lu = scipy.linalg.lu_factor(eye - period_map)

    def _sweep(self, start, s):
        d = np.empty_like(s)
        x = start
        for i in range(s.shape[0]):
            x = self.maps[i] @ x + s[i]
            d[i] = x
        return d

    def solve(self, rhs: np.ndarray) -> np.ndarray:
        """The correction d (m N,) for the residual ``rhs`` (m N,), node-major like the states."""
        m, n = self.maps.shape[0], self.maps.shape[1]
        s = (self.inv @ rhs.reshape(m, n, 1))[..., 0]
        d_end = scipy.linalg.lu_solve(self.lu, self._sweep(np.zeros(n), s)[-1])
        return self._sweep(d_end, s).ravel()


def _newton(residual_jacobian, x0, tol, max_iter, what):
    """Newton's method with backtracking on the residual max-norm. The factorised Jacobian is
    kept while the residual falls by at least 10x per step (chord steps: the Jacobian of the
    aerodynamic loads is the expensive part), and refreshed otherwise (at the new iterate when it
    still lowered the residual). ``residual_jacobian(x, want_jac[, known])`` returns the residual
    (``known`` when given: the residual at x, already evaluated) and, with ``want_jac``, the
    Jacobian or a solver of it."""
    x = x0.copy()
    r, jac = residual_jacobian(x, True)
    norm = np.abs(r).max()
    fresh = True
    for it in range(1, max_iter + 1):
        dx = jac(r) if callable(jac) else scipy.linalg.solve(jac, r)
        lam = 1.0
        while True:
            x_new = x - lam * dx
            r_new, _ = residual_jacobian(x_new, False)
            n_new = np.abs(r_new).max()
            if n_new < norm or lam < 1e-3:
                break
            lam *= 0.5
        step = lam * np.abs(dx).max()
        if not fresh and n_new > 0.1 * norm:
            # slow progress with an old Jacobian: refresh it at the better of x and x_new (whose
            # residuals are known), retry
            if n_new < norm:
                x, r = x_new, r_new
            r, jac = residual_jacobian(x, True, r)
            norm = np.abs(r).max()
            fresh = True
            continue
        x = x_new
        bound = tol * (1.0 + np.abs(x).max())
        if step <= bound and n_new <= 1e3 * tol * (1 + norm):
            return x, float(n_new), it
        # the next (chord) step shrinks like the residual: when it is predicted below the
        # tolerance and the residual is already below it, x is converged without taking it
        if n_new <= tol and step * n_new / max(norm, 1e-300) <= bound:
            return x, float(n_new), it
        r, norm, fresh = r_new, n_new, False
    raise SteadyStateError(f"{what}: Newton iteration did not converge in {max_iter} iterations "
                           f"(residual {norm:.3g})")


def isotropic_steady_state(model: AeroelasticModel, psi: float = 0.0, tol: float = 1e-11,
                           max_iter: int = 30) -> SteadyState:
    """Constant deflection in the blade frames (q' = 0, f' = 0) at one azimuth (module docstring).

    Also the starting point of the periodic solution in anisotropic conditions.
    """
    n, nf = model.n, model.nf
    p = np.array([psi], dtype=float)
    m, c, k = model.structure.mck(p)
    fs = model.structure.steady_load(p)[0]
    k0 = k[0]

    def full(x):
        y = np.zeros((1, model.n_states))
        y[0, :n] = x[:n]
        y[0, 2 * n:] = x[n:]
        return y

    def res_jac(x, want_jac, known=None):  # one call gives the residual and its Jacobian
        t = model.aero_terms(p, full(x), derivatives=want_jac)
        r = np.concatenate([k0 @ x[:n] - fs - t.force[0], t.separation_rate[0]])
        if not want_jac:
            return r, None
        jac = np.zeros((n + nf, n + nf))
        jac[:n, :n] = k0 - t.d_force_q[0]
        jac[:n, n:] = -t.d_force_f[0]
        jac[n:, :n] = t.d_rate_q[0]
        jac[n:, n:] = t.d_rate_f[0]
        return r, jac

    x0 = np.concatenate([np.zeros(n), model.static_separation(p)[0]])
    x, res, it = _newton(res_jac, x0, tol, max_iter, "isotropic steady state")
    return SteadyState(azimuths=p, states=full(x), periodic=False, residual=res, iterations=it)


def periodic_steady_state(model: AeroelasticModel, n_intervals: int = 48, tol: float = 1e-10,
                          max_iter: int = 30, initial: SteadyState | None = None,
                          jacobian_nodes: int | None = 16) -> SteadyState:
    """Periodic steady state by finite differences over one revolution with Newton (module
    docstring). ``initial`` (default: the single-azimuth solution) gives the starting guess."""
    mi = int(n_intervals)
    require(mi >= 4, f"n_intervals must be >= 4, got {n_intervals}")
    nstate = model.n_states
    om = model.rotor_speed
    h = 2 * np.pi / om / mi
    psi = 2 * np.pi * np.arange(mi) / mi
    start = initial if initial is not None else isotropic_steady_state(model)
    y0 = start.at(psi)
    prev = np.roll(np.arange(mi), 1)                      # node i-1 (cyclic)
    stride = mi // jacobian_nodes if jacobian_nodes and mi % jacobian_nodes == 0 else 1

    def res_jac(x, want_jac, known=None):  # known: the residual at x, when already evaluated
        y = x.reshape(mi, nstate)
        if known is None:
            f = model.derivative(psi, y)
            r = (y - y[prev]) - 0.5 * h * (f + f[prev])
        else:
            r = known.reshape(mi, nstate)
        if not want_jac:
            return r.ravel(), None
        if stride > 1:  # Newton matrix from the Jacobian at every stride-th node, interpolated
            coarse = model.jacobian(psi[::stride], y[::stride])
            a = real_fourier_evaluate(real_fourier_coefficients(coarse), coarse.shape[0], psi)
        else:
            a = model.jacobian(psi, y)
        return r.ravel(), CyclicTrapezoidSolver(a, h).solve

    x, res, it = _newton(res_jac, y0.ravel(), tol, max_iter, "periodic steady state")
    y = x.reshape(mi, nstate)
    coef = real_fourier_coefficients(y)
    return SteadyState(azimuths=psi, states=y, periodic=True, residual=res, iterations=it,
                       _coef=coef)


def solve_steady_state(model: AeroelasticModel, isotropic: bool, n_intervals: int = 48) -> SteadyState:
    """The single-azimuth solution for isotropic conditions, else the periodic one."""
    start = isotropic_steady_state(model)
    if isotropic:
        return start
    return periodic_steady_state(model, n_intervals=n_intervals, initial=start)
