"""Hill's method (METHODS.md, "Hill's method").

Fourier series A(t) = sum_l A_l exp(i l Omega t); truncated at +/- n harmonics, the hypermatrix
has blocks (row r, column c) ``A_{r-c} - i r Omega delta_rc I``, from inserting
x(t) = exp(lambda t) sum_r X_r exp(i r Omega t) into x' = A x. Its (2n+1) N eigenvalues contain
each mode 2n+1 times, shifted by multiples of i Omega. For each mode the basis eigenvalue is kept,
whose eigenvector has its largest Fourier component at r = 0 in the inertial-frame coordinates
(support and multi-blade): the most accurate copy, and its frequency is the modal frequency.
By default the Coleman-transformed system is expanded (exactly time-invariant for an isotropic
rotor, fewer harmonics needed otherwise).

Large systems: with ``shift`` given, the hypermatrix is assembled sparse (only the Fourier blocks
that are not zero) and ``n_eigenvalues`` eigenvalues nearest the shift are found by shift-invert
Arnoldi (scipy.sparse.linalg.eigs), i.e. only the frequency band of interest is computed.
"""
from __future__ import annotations

import numpy as np
import scipy.linalg
import scipy.sparse
import scipy.sparse.linalg

from engine.core.coleman import ColemanTransform, coleman_state_matrix
from engine.modal.diagnostics import HillDiagnostics
from engine.modal.results import ModalResult, first_order_mask, make_result, participation_factors
from engine.core.fourier import fourier_coefficients, harmonic_coefficients
from engine.core.system import PeriodicSystem
from engine.core.validation import require

__all__ = ["hill_analysis", "hill_matrix", "sparse_hill_matrix"]


def hill_matrix(coefficients: dict, n_harmonics: int, rotor_speed: float) -> np.ndarray:
    """Hypermatrix with blocks A_{r-c} - i r Omega I, r, c = -n..n."""
    n = coefficients[0].shape[0]
    size = 2 * n_harmonics + 1
    hm = np.zeros((size * n, size * n), dtype=complex)
    for ri, r in enumerate(range(-n_harmonics, n_harmonics + 1)):
        for ci, c in enumerate(range(-n_harmonics, n_harmonics + 1)):
            hm[ri * n:(ri + 1) * n, ci * n:(ci + 1) * n] = coefficients[r - c]
        hm[ri * n:(ri + 1) * n, ri * n:(ri + 1) * n] -= 1j * r * rotor_speed * np.eye(n)
    return hm


def sparse_hill_matrix(coefficients: dict, n_harmonics: int, rotor_speed: float, drop: float = 1e-14):
    """The hypermatrix as a scipy.sparse CSC matrix; Fourier blocks below ``drop`` (relative) are
    left out."""
    n = coefficients[0].shape[0]
    scale = max(np.abs(c).max() for c in coefficients.values()) or 1.0
    blocks = [[None] * (2 * n_harmonics + 1) for _ in range(2 * n_harmonics + 1)]
    for ri, r in enumerate(range(-n_harmonics, n_harmonics + 1)):
        for ci, c in enumerate(range(-n_harmonics, n_harmonics + 1)):
            a = coefficients[r - c]
            if r == c:
                blocks[ri][ci] = scipy.sparse.csc_matrix(a - 1j * r * rotor_speed * np.eye(n))
            elif np.abs(a).max() > drop * scale:
                blocks[ri][ci] = scipy.sparse.csc_matrix(a)
    return scipy.sparse.bmat(blocks, format="csc")


def hill_analysis(system: PeriodicSystem, n_harmonics: int = 12, coleman: bool = True,
                  n_shape_samples: int = 64, shift: complex | None = None,
                  n_eigenvalues: int | None = None) -> ModalResult:
    """Hill's method with ``n_harmonics`` harmonics (hypermatrix size (2n+1) N).

    At standstill (Omega = 0) the system is time-invariant and the method reduces to eig(A).
    With ``shift`` (1/s, e.g. ``2j*pi*f``) only the ``n_eigenvalues`` (default 12) eigenvalues
    nearest the shift are computed from the sparse hypermatrix (large systems); modes whose basis
    copy is not among them are not reported.
    """
    require(isinstance(n_harmonics, (int, np.integer)) and n_harmonics >= 0,
            f"n_harmonics must be an integer >= 0, got {n_harmonics!r}")
    om = system.rotor_speed
    n = system.n_states
    if om == 0:
        n_harmonics = 0
    n_grid = max(64, 8 * n_harmonics)
    psi = 2 * np.pi * np.arange(n_grid) / n_grid
    tr = ColemanTransform(system)
    a_samples = coleman_state_matrix(system, psi) if coleman else system.state_matrix(psi)
    coeffs = harmonic_coefficients(a_samples, 2 * n_harmonics)
    if shift is None:
        hm = hill_matrix(coeffs, n_harmonics, om)
        vl = None
        if first_order_mask(system).any():
            lam, vl, vec = scipy.linalg.eig(hm, left=True)
        else:
            lam, vec = scipy.linalg.eig(hm)
        size_total = hm.shape[0]
    else:
        hs = sparse_hill_matrix(coeffs, n_harmonics, om)
        size_total = hs.shape[0]
        k = n_eigenvalues or 12
        require(1 <= k < size_total - 1, f"n_eigenvalues must be in [1, {size_total - 2}], got {k}")
        lam, vec = scipy.sparse.linalg.eigs(hs, k=k, sigma=complex(shift))
        vl = None
    size = 2 * n_harmonics + 1
    x = vec.T.reshape(-1, size, n)  # (candidates, r, N): Fourier blocks X_r
    r_vals = np.arange(-n_harmonics, n_harmonics + 1)
    ps = 2 * np.pi * np.arange(n_shape_samples) / n_shape_samples
    e = np.exp(1j * np.outer(ps, r_vals))  # (P, R): w(psi_m) = sum_r X_r exp(i r psi_m)
    if coleman:
        z_harm = x  # the expansion is already in multi-blade coordinates
    else:
        z_all = tr.to_multiblade(np.einsum("pr,krn->kpn", e, x), ps)
        z_harm = fourier_coefficients(z_all, axis=1)[:, r_vals % n_shape_samples, :]
    weights = np.zeros(n)
    weights[system.position_indices] = 1.0
    if not weights.any():
        weights[:] = 1.0
    energy = (np.abs(z_harm) ** 2 * weights).sum(axis=2)  # (candidates, R)
    centre = energy[:, n_harmonics] / np.maximum(energy.sum(axis=1), 1e-300)
    is_basis = np.argmax(energy, axis=1) == n_harmonics
    # the N basis eigenvalues: centred ones first, most concentrated at r = 0 first
    chosen = np.lexsort((-centre, ~is_basis))[:n]
    if shift is not None:  # partial spectrum: keep only genuine basis copies
        chosen = chosen[is_basis[chosen]]
    w = np.einsum("pr,krn->kpn", e, x[chosen])
    if coleman:
        z_samples, u_samples = w, np.einsum("pij,kpj->kpi", tr.matrix(ps), w)
    else:
        u_samples, z_samples = w, tr.to_multiblade(w, ps)
    diagnostics = HillDiagnostics(n_harmonics=n_harmonics, hypermatrix_size=size_total, coleman_form=coleman,
                                  basis_candidates=int(is_basis.sum()))
    part = None
    if vl is not None:  # participation summed over the harmonic blocks
        part = participation_factors(vec[:, chosen].reshape(size, n, -1), vl[:, chosen].reshape(size, n, -1))
    return make_result(system, "hill", lam[chosen], u_samples, multiblade_samples=z_samples, diagnostics=diagnostics,
                       participation=part)
