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
from engine.core.limits import MAX_DENSE_EIGEN_SIZE, check_memory
from engine.core.system import PeriodicSystem
from engine.core.validation import require

__all__ = ["hill_analysis", "hill_matrix", "sparse_hill_matrix", "MAX_HARMONICS"]

#: largest number of harmonics n accepted (the size of the expansion is also bounded by
#: :data:`engine.core.limits.MAX_DENSE_EIGEN_SIZE` for the dense eigenvalue problem)
MAX_HARMONICS = 1000


def _largest_harmonics(n_states: int, step: int) -> int:
    """The largest n whose dense hypermatrix (class r = 0 mod ``step``) fits MAX_DENSE_EIGEN_SIZE."""
    blocks = MAX_DENSE_EIGEN_SIZE // max(n_states, 1)  # 2 m + 1 <= blocks
    return max(0, (blocks - 1) // 2) * max(step, 1)


def hill_matrix(coefficients: dict, n_harmonics: int, rotor_speed: float, step: int = 1) -> np.ndarray:
    """Hypermatrix with blocks A_{r-c} - i r Omega I, r, c = -n..n (multiples of ``step`` only:
    the block of the harmonics r = 0 mod step, see :func:`harmonic_step`)."""
    n = coefficients[0].shape[0]
    r_vals = harmonic_orders(n_harmonics, step)
    size = r_vals.size
    hm = np.zeros((size * n, size * n), dtype=complex)
    for ri, r in enumerate(r_vals):
        for ci, c in enumerate(r_vals):
            hm[ri * n:(ri + 1) * n, ci * n:(ci + 1) * n] = coefficients[r - c]
        hm[ri * n:(ri + 1) * n, ri * n:(ri + 1) * n] -= 1j * r * rotor_speed * np.eye(n)
    return hm


def harmonic_orders(n_harmonics: int, step: int = 1) -> np.ndarray:
    """The harmonic orders r of the expansion: multiples of ``step`` in [-n, n]."""
    m = n_harmonics // step
    return step * np.arange(-m, m + 1)


def harmonic_step(coefficients: dict, drop: float = 1e-12) -> int:
    """The largest g such that A_l vanishes (below ``drop`` relative to the largest block) unless
    g divides l: the gcd of the orders of the non-zero blocks (e.g. 3 for a three-bladed rotor in
    shear or yaw in multi-blade coordinates: only multiples of 3P couple). Then the hypermatrix is
    block-diagonal in the classes r mod g; the class r = 0 mod g holds the basis copy of every
    mode (the copies in the other classes are shifted by multiples of i Omega), so only it is
    needed. Returns 0 when no block but A_0 is present (time-invariant)."""
    scale = max(float(np.abs(c).max()) for c in coefficients.values()) or 1.0
    orders = [abs(l) for l, c in coefficients.items() if l != 0 and float(np.abs(c).max()) > drop * scale]
    return int(np.gcd.reduce(orders)) if orders else 0


def sparse_hill_matrix(coefficients: dict, n_harmonics: int, rotor_speed: float, drop: float = 1e-14,
                       step: int = 1):
    """The hypermatrix as a scipy.sparse CSC matrix; Fourier blocks below ``drop`` (relative) are
    left out (``step`` as in :func:`hill_matrix`)."""
    n = coefficients[0].shape[0]
    scale = max(np.abs(c).max() for c in coefficients.values()) or 1.0
    r_vals = harmonic_orders(n_harmonics, step)
    blocks = [[None] * r_vals.size for _ in range(r_vals.size)]
    for ri, r in enumerate(r_vals):
        for ci, c in enumerate(r_vals):
            a = coefficients[r - c]
            if r == c:
                blocks[ri][ci] = scipy.sparse.csc_matrix(a - 1j * r * rotor_speed * np.eye(n))
            elif np.abs(a).max() > drop * scale:
                blocks[ri][ci] = scipy.sparse.csc_matrix(a)
    return scipy.sparse.bmat(blocks, format="csc")


def hill_analysis(system: PeriodicSystem, n_harmonics: int = 12, coleman: bool = True,
                  n_shape_samples: int = 64, shift: complex | None = None,
                  n_eigenvalues: int | None = None, decouple: bool = True) -> ModalResult:
    """Hill's method with ``n_harmonics`` harmonics (hypermatrix size (2n+1) N).

    At standstill (Omega = 0) the system is time-invariant and the method reduces to eig(A).
    With ``shift`` (1/s, e.g. ``2j*pi*f``) only the ``n_eigenvalues`` (default 12) eigenvalues
    nearest the shift are computed from the sparse hypermatrix (large systems); modes whose basis
    copy is not among them are not reported.

    With ``decouple`` (default) only the harmonics r = 0 mod g enter when the Fourier blocks A_l
    vanish unless g divides l (:func:`harmonic_step`; e.g. g = 3 for shear in multi-blade
    coordinates, so a third of the hypermatrix and about 1/27 of the dense eigenvalue work), and
    only r = 0 for a time-invariant expansion. The eigenvalues are those of the full
    hypermatrix's class that holds every basis copy (the other classes are shifted copies).
    """
    require(isinstance(n_harmonics, (int, np.integer)) and not isinstance(n_harmonics, bool) and n_harmonics >= 0,
            f"n_harmonics must be an integer >= 0, got {n_harmonics!r}")
    om = system.rotor_speed
    n = system.n_states
    if om == 0:
        n_harmonics = 0
    require(n_harmonics <= MAX_HARMONICS, f"n_harmonics must be <= {MAX_HARMONICS}, got {n_harmonics}")
    # the azimuth samples of A (8 n grid points, N x N each) before anything else is allocated
    check_memory(f"Hill's method with n_harmonics={n_harmonics}", 4.0 * max(64, 8 * n_harmonics) * n * n * 16,
                 "use fewer harmonics")
    n_grid = max(64, 8 * n_harmonics)
    psi = 2 * np.pi * np.arange(n_grid) / n_grid
    tr = ColemanTransform(system)
    a_samples = coleman_state_matrix(system, psi) if coleman else system.state_matrix(psi)
    coeffs = harmonic_coefficients(a_samples, 2 * n_harmonics)
    # only the class of harmonics r = 0 mod g (module docstring); g = 0: time-invariant, r = 0 only
    step = (harmonic_step(coeffs) or n_harmonics + 1) if decouple else 1
    r_vals = harmonic_orders(n_harmonics, step)
    if shift is None:
        require(r_vals.size * n <= MAX_DENSE_EIGEN_SIZE,
                f"n_harmonics={n_harmonics} gives a Hill hypermatrix of size {r_vals.size * n} for this "
                f"{n}-state system, more than the limit of {MAX_DENSE_EIGEN_SIZE} for a dense eigenvalue "
                f"problem; use at most n_harmonics={_largest_harmonics(n, step)} (or a shift for a partial spectrum)")
        hm = hill_matrix(coeffs, n_harmonics, om, step)
        vl = None
        if first_order_mask(system).any():
            lam, vl, vec = scipy.linalg.eig(hm, left=True)
        else:
            lam, vec = scipy.linalg.eig(hm)
        size_total = hm.shape[0]
    else:
        hs = sparse_hill_matrix(coeffs, n_harmonics, om, step=step)
        size_total = hs.shape[0]
        k = n_eigenvalues or 12
        require(1 <= k < size_total - 1, f"n_eigenvalues must be in [1, {size_total - 2}], got {k}")
        lam, vec = scipy.sparse.linalg.eigs(hs, k=k, sigma=complex(shift))
        vl = None
    size = r_vals.size
    x = vec.T.reshape(-1, size, n)  # (candidates, r, N): Fourier blocks X_r
    centre_index = int(np.flatnonzero(r_vals == 0)[0])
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
    centre = energy[:, centre_index] / np.maximum(energy.sum(axis=1), 1e-300)
    is_basis = np.argmax(energy, axis=1) == centre_index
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
                                  basis_candidates=int(is_basis.sum()), harmonic_step=int(step))
    part = None
    if vl is not None:  # participation summed over the harmonic blocks
        part = participation_factors(vec[:, chosen].reshape(size, n, -1), vl[:, chosen].reshape(size, n, -1))
    return make_result(system, "hill", lam[chosen], u_samples, multiblade_samples=z_samples, diagnostics=diagnostics,
                       participation=part)
