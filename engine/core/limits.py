"""Resource limits: what the engine refuses before it allocates or computes.

Every size-like input (steps per period, harmonics, samples, revolutions, file sizes) is bounded
by what one machine can do in minutes, and the bound is checked before the memory is allocated or
the work started, so a mistyped number is a one-line :class:`~engine.core.validation.InputError`
naming the input and the limit (CLI exit code 2), never an out-of-memory crash or an endless run.

- :data:`MAX_ARRAY_BYTES`: the largest single working array, bytes (2 GiB);
- :data:`MAX_DENSE_EIGEN_SIZE`: the largest dense (non-symmetric, complex) eigenvalue problem,
  e.g. Hill's hypermatrix (3000: about a minute and 0.6 GB with left eigenvectors);
- :data:`MAX_TEXT_FILE_BYTES`: the largest text input file (.lin, CSV), bytes.

The limits are module constants so a deployment (or a test) can change them in one place.
"""
from __future__ import annotations

from engine.core.validation import InputError

__all__ = ["MAX_ARRAY_BYTES", "MAX_DENSE_EIGEN_SIZE", "MAX_TEXT_FILE_BYTES", "check_memory", "format_bytes"]

#: largest single working array, bytes
MAX_ARRAY_BYTES = 2 * 1024 ** 3
#: largest dense eigenvalue problem (matrix dimension)
MAX_DENSE_EIGEN_SIZE = 3000
#: largest text input file (.lin, CSV), bytes
MAX_TEXT_FILE_BYTES = 200 * 1024 ** 2


def format_bytes(n: float) -> str:
    """``n`` bytes as ``"1.5 GiB"`` (B, KiB, MiB, GiB, TiB)."""
    for unit in ("B", "KiB", "MiB", "GiB"):
        if abs(n) < 1024:
            return f"{n:.3g} {unit}"
        n /= 1024
    return f"{n:.3g} TiB"


def check_memory(what: str, n_bytes: float, hint: str = "", limit: float | None = None) -> None:
    """InputError unless ``n_bytes`` (the estimate for ``what``) is within ``limit`` (default
    :data:`MAX_ARRAY_BYTES`); ``hint`` says which input to reduce."""
    limit = MAX_ARRAY_BYTES if limit is None else limit
    if not n_bytes <= limit:
        raise InputError(f"{what} would need {format_bytes(n_bytes)} of memory (limit {format_bytes(limit)})"
                         + (f"; {hint}" if hint else ""))
