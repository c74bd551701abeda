"""Linearisation of the aeroelastic turbine about its steady state into an engine PeriodicSystem.

With the state ``x = (q, q', f)`` (structural coordinates, their rates, Oye separation states)
and the steady state y*(psi) of :mod:`engine.models.turbine.steady_state`:

.. math::
    A(\\psi) = \\begin{bmatrix} 0 & I & 0 \\\\
        M^{-1}(Q_q - K) & M^{-1}(Q_{\\dot q} - C) & M^{-1} Q_f \\\\
        g_q & g_{\\dot q} & g_f \\end{bmatrix}

M, C, K from the structural model (analytic, at any azimuth), C with the Coriolis coupling of
the steady blade deflection (:meth:`TurbineStructure.deflection_coriolis`, carried in the
``Q_q'`` samples); the aerodynamic matrices
``Q_q, Q_q', Q_f, g_q, g_q', g_f`` by central differences of the section inputs
(:meth:`AeroelasticModel.aero_terms`), sampled on a uniform azimuth grid and represented by their
truncated Fourier series, so ``A(psi)`` is available at arbitrary azimuths, vectorised over psi.

- Isotropic conditions: the aerodynamic matrices are trigonometric polynomials of degree <= 4 in
  psi (Jacobians of degree 1, section derivative matrices rotating with the blade, degree 2), so
  16 samples represent them exactly and the Coleman-transformed system is time-invariant to
  round-off.
- Anisotropic conditions: sampled at the nodes of the periodic steady state (truncation at
  harmonic m/2).

States are tagged: blade coordinates (blade number, local names ``flap1``, ``edge1``, ``flap2``;
separation states ``f_sKK`` with order None, KK the 1-based aerodynamic section index), inertial
tower and drivetrain coordinates.
"""
from __future__ import annotations

import dataclasses

import numpy as np

from engine.core.system import PeriodicSystem
from engine.core.fourier import real_fourier_coefficients, real_fourier_evaluate
from engine.models.turbine.aeroelastic import AeroelasticModel
from engine.models.turbine.steady_state import SteadyState

__all__ = ["AeroelasticLinearization", "linearize"]


@dataclasses.dataclass(frozen=True, eq=False)
class AeroelasticLinearization:
    """Picklable ``psi -> A(psi)`` of the linearised aeroelastic system (module docstring)."""

    structure: object
    n: int
    nf: int
    n_samples: int
    force_coef: np.ndarray    # Fourier coefficients of [Q_q, Q_q', Q_f], (H, n, 2n + nf)
    rate_coef: np.ndarray     # of [g_q, g_q', g_f], (H, nf, 2n + nf)

    def aero_matrices(self, psi):
        """``([Q_q, Q_q', Q_f], [g_q, g_q', g_f])`` at azimuths psi."""
        return (real_fourier_evaluate(self.force_coef, self.n_samples, psi),
                real_fourier_evaluate(self.rate_coef, self.n_samples, psi))

    def __call__(self, psi) -> np.ndarray:
        psi = np.atleast_1d(np.asarray(psi, dtype=float))
        n, nf = self.n, self.nf
        m, c, k = self.structure.mck(psi)
        fq, gq = self.aero_matrices(psi)
        a = np.zeros((psi.size, 2 * n + nf, 2 * n + nf))
        a[:, :n, n:2 * n] = np.eye(n)
        rhs = fq.copy()
        rhs[:, :, :n] -= k
        rhs[:, :, n:2 * n] -= c
        a[:, n:2 * n, :] = np.linalg.inv(m) @ rhs   # M symmetric positive definite, n x n small
        if nf:
            a[:, 2 * n:, :] = gq
        return a

    def mass(self, psi) -> np.ndarray:
        """Structural mass matrix M(psi), (P, n, n): the only matrix multiplying q'' (aerodynamic
        forces depend on q, q' and the separation states only)."""
        return self.structure.mck(np.atleast_1d(np.asarray(psi, dtype=float)))[0]

    def mck(self, psi):
        """(M, C - Q_q', K - Q_q) for the quasi-steady model (no separation states)."""
        n = self.n
        m, c, k = self.structure.mck(psi)
        fq, _ = self.aero_matrices(psi)
        return m, c - fq[:, :, n:2 * n], k - fq[:, :, :n]


def linearize(model: AeroelasticModel, steady: SteadyState, name: str = "turbine",
              n_samples: int = 16, parameters: dict | None = None) -> PeriodicSystem:
    """PeriodicSystem of the aeroelastic model linearised about ``steady``.

    Parameters
    ----------
    n_samples : int
        Azimuth samples of the aerodynamic matrices for a constant (isotropic) steady state; a
        periodic steady state uses its own nodes.
    """
    if steady.periodic:
        psi = steady.azimuths
    else:
        psi = 2 * np.pi * np.arange(int(n_samples)) / int(n_samples)
    y = steady.at(psi)
    tower_ref = None
    if model.conditions.inflow_follows_tower_top:
        tower_ref = np.zeros(model.n)
        tower = [i for i, c in enumerate(model.structure.coordinates) if not c.is_blade]
        tower_ref[tower] = steady.states[:, tower].mean(axis=0)
    t = model.aero_terms(psi, y, derivatives=True, tower_reference=tower_ref)
    # the Coriolis coupling of the deflected blades (structural, but of the steady state)
    coriolis = model.structure.deflection_coriolis(y[:, :model.n])
    force = np.concatenate([t.d_force_q, t.d_force_qdot - coriolis, t.d_force_f], axis=2)
    rate = np.concatenate([t.d_rate_q, t.d_rate_qdot, t.d_rate_f], axis=2)
    lin = AeroelasticLinearization(structure=model.structure, n=model.n, nf=model.nf, n_samples=psi.size,
                                   force_coef=real_fourier_coefficients(force),
                                   rate_coef=real_fourier_coefficients(rate))
    mck = lin.mck if model.nf == 0 else None
    return PeriodicSystem(name=name, states=model.states, rotor_speed=model.rotor_speed,
                          n_blades=model.n_blades, state_matrix_function=lin, mck_function=mck,
                          parameters=dict(parameters or {}), mass_function=lin.mass)
