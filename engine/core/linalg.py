"""Dense linear algebra on stacks of small matrices (..., N, N), N of order 10 to 100.

``numpy.linalg.inv`` and ``numpy.linalg.solve`` accept stacks, but for the turbine's 70 x 70 state
matrices they took 2 to 3 times as long as calling LAPACK once per matrix (``dgetrf``/``dgetri``
and ``dgesv`` of scipy.linalg.lapack: 48 inverses 3.6 ms against 9.4 ms, one BLAS thread). The
functions below are those loops, for real double-precision stacks; anything else (complex,
single precision, empty) goes to numpy. Same results to round-off (tests/core/test_linalg.py).
"""
from __future__ import annotations

import numpy as np
from scipy.linalg.lapack import dgesv, dgetrf, dgetri

__all__ = ["stacked_inv", "stacked_solve"]


def _lapack_ok(*arrays) -> bool:
    return all(a.dtype == np.float64 and a.size for a in arrays)


def stacked_inv(a) -> np.ndarray:
    """Inverses of a stack (..., N, N); LinAlgError for a singular matrix, as numpy."""
    a = np.asarray(a)
    if not _lapack_ok(a) or a.ndim < 2:
        return np.linalg.inv(a)
    flat = a.reshape(-1, *a.shape[-2:])
    out = np.empty_like(flat)
    for i, m in enumerate(flat):
        # the transpose of a C-ordered matrix is Fortran-ordered: LAPACK takes it without a copy,
        # and inv(m^T)^T = inv(m)
        lu, piv, info = dgetrf(m.T)
        if info == 0:
            inv, info = dgetri(lu, piv, overwrite_lu=1)
        if info != 0:
            raise np.linalg.LinAlgError("Singular matrix")
        out[i] = inv.T
    return out.reshape(a.shape)


def stacked_solve(a, b) -> np.ndarray:
    """Solutions x of a x = b for stacks a (..., N, N) and b (..., N, K) of the same leading
    shape (numpy's broadcasting is not needed here); LinAlgError for a singular matrix."""
    a = np.asarray(a)
    b = np.asarray(b)
    if not _lapack_ok(a, b) or a.ndim < 3 or b.ndim != a.ndim or a.shape[:-2] != b.shape[:-2]:
        return np.linalg.solve(a, b)
    fa = a.reshape(-1, *a.shape[-2:])
    fb = b.reshape(-1, *b.shape[-2:])
    out = np.empty(fb.shape)
    for i in range(fa.shape[0]):
        _, _, x, info = dgesv(fa[i], fb[i])
        if info != 0:
            raise np.linalg.LinAlgError("Singular matrix")
        out[i] = x
    return out.reshape(b.shape)
