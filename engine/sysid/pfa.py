"""Partial Floquet analysis: modal identification of a free response from Hankel matrices.

METHODS.md, "Partial Floquet analysis". Signals ``h_s`` (s = 1..N_h) sampled at dt are arranged in
columns of ``m`` consecutive samples (rows ``i N_h + s`` hold ``h_s(t_{c_l + i})``), one column
per sample (time-invariant system) or per rotor period (periodic system, ``c_l = l P`` with P
samples per period). With ``H_0`` the columns 0..n-1 and ``H_1`` the columns 1..n, ``H_1 ~ Q H_0``:

.. math:: H_0 = U S V^T, \\qquad Q_r = U_r^T H_1 V_r S_r^{-1} \\quad (r \\times r),

and the eigenvalues ``rho_k`` of ``Q_r`` give ``lambda_k = ln(rho_k) / dt_col``. For the periodic
(once-per-period) case the frequency is only known modulo Omega; the harmonic index is chosen as
for the classical Floquet analysis (METHODS.md, "Identifying the modal frequency"): the eigenvector
``phi_k = U_r w_k`` is the mode shape over the first period times ``exp(lambda_p t)``; removing that
factor gives the periodic shape, whose blade signals are put into multi-blade coordinates and
Fourier expanded together with the inertial signals; the harmonic with the largest (RMS-weighted)
magnitude fixes ``j_k`` and ``omega_k = omega_p + j_k Omega``.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.linalg

from engine.core.coleman import multiblade_inverse
from engine.core.fourier import fourier_coefficients, harmonic_indices
from engine.core.limits import check_memory
from engine.core.validation import check_choice, require
from engine.sysid.signals import SignalRecord

__all__ = ["check_rank", "PFAResult", "HankelMatrices", "hankel_matrices", "partial_floquet_analysis",
           "oscillating_modes", "default_block_rows", "SAMPLING"]

#: ``time-invariant``: one Hankel column per sample; ``periodic``: one column per rotor period.
SAMPLING = ("time-invariant", "periodic")


@dataclass(frozen=True)
class PFAResult:
    """Eigenvalues identified by one partial Floquet analysis.

    Attributes
    ----------
    eigenvalues : ndarray of complex, shape (r,)
        All identified characteristic exponents lambda_k = sigma_k + i omega_k in 1/s (for the
        periodic sampling with the harmonic index applied), in the order of ``Q_r``'s eigenvalues.
    principal_eigenvalues : ndarray of complex, shape (r,)
        ``ln(rho_k) / dt_col`` before any harmonic shift, 1/s.
    harmonic_indices : ndarray of int, shape (r,)
        j_k with lambda = lambda_p + i j_k Omega (all zero for time-invariant sampling).
    multipliers : ndarray of complex, shape (r,)
        Eigenvalues rho_k of Q_r.
    singular_values : ndarray, shape (min(rows, columns),)
        All singular values of H_0 (descending), for choosing the rank.
    rank : int
    sampling : str
        ``time-invariant`` or ``periodic``.
    block_rows : int
        Samples per Hankel column m.
    n_columns : int
        Columns of H_0 (n).
    column_interval : float
        Time between columns dt_col, s.
    signal_names : tuple of str
    start_time : float
        Time of the first sample, s (exponentials are referred to it).
    """

    eigenvalues: np.ndarray
    principal_eigenvalues: np.ndarray
    harmonic_indices: np.ndarray
    multipliers: np.ndarray
    singular_values: np.ndarray
    rank: int
    sampling: str
    block_rows: int
    n_columns: int
    column_interval: float
    signal_names: tuple
    start_time: float

    @property
    def relative_singular_values(self) -> np.ndarray:
        """Singular values divided by the largest one."""
        s = self.singular_values
        return s / s[0] if s.size and s[0] > 0 else s


@dataclass(frozen=True)
class HankelMatrices:
    """The shifted Hankel pair of the partial Floquet analysis: ``h0`` (columns 0..n-1) and ``h1``
    (columns 1..n), shape (block_rows N_h, n)."""

    h0: np.ndarray
    h1: np.ndarray


def hankel_matrices(values: np.ndarray, block_rows: int, column_step: int) -> HankelMatrices:
    """``H_0`` (columns 0..n-1) and ``H_1`` (columns 1..n) of the signals ``values`` (N_h, N).

    Column l holds samples ``l*column_step .. l*column_step + block_rows - 1`` of every signal,
    ordered sample-major (row ``i * N_h + s``).
    """
    n_h, n = values.shape
    windows = np.lib.stride_tricks.sliding_window_view(values, block_rows, axis=1)  # (N_h, N-m+1, m)
    windows = windows[:, ::column_step, :]                                          # (N_h, n+1, m)
    big = np.ascontiguousarray(windows.transpose(2, 0, 1)).reshape(block_rows * n_h, -1)
    return HankelMatrices(big[:, :-1], big[:, 1:])


def default_block_rows(n_samples: int, n_signals: int, rank: int, sampling: str, spr: int) -> int:
    """Time-invariant: a near-square H_0 (m N_h ~ n), at most 64 samples per column but enough rows
    for the rank. Periodic: one period per column (needed for the harmonic identification)."""
    if sampling == "periodic":
        return spr
    m = n_samples // (n_signals + 1)
    return int(max(min(m, 64), -(-rank // n_signals)))


def check_rank(record: SignalRecord, rank: int, sampling: str = "time-invariant",
               block_rows: int | None = None) -> tuple:
    """Validate that the record supports ``rank`` with ``sampling`` and ``block_rows`` (the Hankel
    matrix H_0 needs at least ``rank`` rows and columns) and that H_0 and H_1 fit in memory, before
    they are built. Returns ``(block_rows m, column step, columns of H_0)``."""
    check_choice("sampling", sampling, SAMPLING)
    require(isinstance(rank, (int, np.integer)) and rank >= 1, f"rank must be an integer >= 1, got {rank!r}")
    n_h, n = record.values.shape
    spr_float = record.samples_per_revolution
    spr = int(round(spr_float))
    if sampling == "periodic":
        require(abs(spr_float - spr) <= 1e-6 * spr and spr >= 2,
                f"periodic sampling needs an integer number of samples per revolution, got {spr_float:.6g}")
    m = default_block_rows(n, n_h, rank, sampling, spr) if block_rows is None else int(block_rows)
    require(m >= 1, f"block_rows must be >= 1, got {block_rows!r}")
    if sampling == "periodic":
        require(m >= spr, f"block_rows must cover one revolution ({spr} samples) for periodic sampling, got {m}")
    step = spr if sampling == "periodic" else 1
    n_cols = (n - m) // step  # columns of H_0
    if sampling == "periodic":
        need = f"{(m + rank * step) / spr:.3g} revolutions"
    else:
        need = f"{m + rank} samples"
    require(n_cols >= rank and m * n_h >= rank,
            f"rank {rank} too large for the record: H_0 is {m * n_h} x {max(n_cols, 0)} "
            f"({n} samples of {n_h} signals, {m} samples per column, {sampling} sampling); "
            f"use a lower rank or a record of at least {need}")
    # H_0, H_1 and the SVD's left factor, each (m N_h) x columns
    check_memory(f"the Hankel matrices ({m * n_h} x {n_cols})", 3.0 * m * n_h * n_cols * 8,
                 "analyse a shorter record or fewer samples per revolution, or give fewer block_rows")
    return m, step, n_cols


def partial_floquet_analysis(record: SignalRecord, rank: int, sampling: str = "time-invariant",
                             block_rows: int | None = None) -> PFAResult:
    """Identify ``rank`` eigenvalues of the free response in ``record`` (METHODS.md).

    Parameters
    ----------
    record : SignalRecord
        Free response (after the excitation has stopped). For ``sampling="periodic"`` the record
        must have an integer number of samples per rotor revolution.
    rank : int
        Number of singular values kept (r >= 1); twice the number of oscillating modes.
    sampling : {"time-invariant", "periodic"}
        One Hankel column per sample (time-invariant system, e.g. after Coleman post-processing)
        or per rotor period (periodic system).
    block_rows : int, optional
        Samples per column m (default: see :func:`default_block_rows`; for periodic sampling
        at least one period).

    Returns
    -------
    PFAResult

    Raises
    ------
    InputError
        If the rank exceeds what the record supports or the sampling is not per-revolution integer.
    """
    values = record.values
    n_h, n = values.shape
    m, step, n_cols = check_rank(record, rank, sampling, block_rows)
    spr = int(round(record.samples_per_revolution))

    hankel = hankel_matrices(values[:, : m + n_cols * step], m, step)
    h0, h1 = hankel.h0, hankel.h1
    u, s, vt = scipy.linalg.svd(h0, full_matrices=False)
    require(s[rank - 1] > s[0] * 1e-14,
            f"rank {rank} exceeds the numerical rank of the signals (singular value {rank} is "
            f"{s[rank - 1] / s[0]:.2e} of the largest)" if s[0] > 0 else "the signals are all zero")
    ur, sr, vr = u[:, :rank], s[:rank], vt[:rank].T
    q = ur.T @ h1 @ vr / sr[None, :]
    rho, w = scipy.linalg.eig(q)
    dt_col = step * record.dt
    with np.errstate(divide="ignore"):
        lam_p = np.log(rho.astype(complex)) / dt_col

    j = np.zeros(rank, dtype=int)
    if sampling == "periodic":
        shapes = (ur @ w).reshape(m, n_h, rank)[:spr]  # first revolution, (P, N_h, r)
        j = _harmonic_indices(record, shapes, lam_p)
    lam = lam_p + 1j * j * record.rotor_speed
    return PFAResult(lam, lam_p, j, rho, s, int(rank), sampling, m, n_cols, dt_col, record.names,
                     float(record.time[0]))


def _harmonic_indices(record: SignalRecord, shapes: np.ndarray, lam_p: np.ndarray) -> np.ndarray:
    """Harmonic index of every identified mode from its periodic shape over one revolution.

    ``shapes`` (P, N_h, r): eigenvector samples ``u_p(t_i) exp(lambda_p t_i)``. Blade signals are
    transformed to multi-blade coordinates at the recorded azimuths, every signal is weighted by
    the inverse of its RMS over the record (so channels in different units count alike), and the
    harmonic with the largest summed power in these inertial-frame signals is chosen.
    """
    p = shapes.shape[0]
    t = record.time[:p] - record.time[0]
    periodic = shapes * np.exp(-np.outer(t, lam_p))[:, None, :]
    rms = np.sqrt(np.mean(record.values ** 2, axis=1))
    rms = np.where(rms > 0, rms, 1.0)
    periodic = periodic / rms[None, :, None]
    if record.blade_names:
        idx = [record.names.index(n) for n in record.blade_names]
        inertial = [i for i in range(record.n_signals) if i not in idx]
        binv = multiblade_inverse(record.psi[:p], len(idx))                     # (P, B, B)
        mb = binv @ periodic[:, idx, :]                                         # (P, B, r)
        periodic = np.concatenate([mb, periodic[:, inertial, :]], axis=1)
    spectrum = fourier_coefficients(periodic, axis=0)                           # index j mod P
    power = np.sum(np.abs(spectrum) ** 2, axis=1)                               # (P, r)
    harmonics = harmonic_indices(p)
    return harmonics[np.argmax(power, axis=0)]


def oscillating_modes(eigenvalues: np.ndarray):
    """Indices of one eigenvalue per complex-conjugate pair (omega >= 0), sorted by frequency.

    Real eigenvalues (omega = 0) are kept; of a pair the member with omega > 0 is kept.
    """
    lam = np.asarray(eigenvalues)
    keep = np.flatnonzero(lam.imag >= 0)
    return keep[np.argsort(lam.imag[keep], kind="stable")]
