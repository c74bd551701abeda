"""Work estimate of one modal analysis from its result: what a sweep of many such points costs.

The estimate counts floating-point operations of the dominant dense linear algebra, from the
sizes the result's diagnostics report (so it is the same on every machine, and exact about the
sizes a model chose for itself, e.g. the turbine's Floquet step count):

- Coleman: the eigenvalue problem of A_B (N x N) and the isotropy check, ``40 N^3``;
- Floquet: ``n_steps`` matrix exponentials and products of N x N matrices, ``20 n_steps N^3``,
  plus the monodromy's eigenvalue problem;
- implicit Floquet: as Floquet (the step matrices dominate);
- Hill: the dense eigenvalue problem of the hypermatrix (size M), ``25 M^3`` (right and left
  vectors of a complex non-symmetric matrix);

plus a fixed overhead per point (:data:`POINT_OVERHEAD_FLOPS`: assembling the system, labelling,
tracking). :func:`estimated_seconds` converts with :data:`REFERENCE_FLOPS_PER_SECOND` (one core
of the development machine, loaded: the 70-state turbine's Hill point, M = 630, takes about 2 s
and is estimated at 6 s; the estimate is conservative by design).
"""
from __future__ import annotations

__all__ = ["estimated_flops", "estimated_seconds", "POINT_OVERHEAD_FLOPS", "REFERENCE_FLOPS_PER_SECOND"]

#: fixed work per analysed point (system assembly, labelling, tracking), flops
POINT_OVERHEAD_FLOPS = 1e7
#: conversion of the estimate into seconds (one core)
REFERENCE_FLOPS_PER_SECOND = 1e9


def estimated_flops(result) -> float:
    """Estimated floating-point operations of the analysis that produced ``result`` (a ModalResult)."""
    n = len(result.states)
    diag = result.diagnostics
    eig = 25.0 * n ** 3
    method = result.method
    if method == "hill":
        size = getattr(diag, "hypermatrix_size", 0) or n
        work = 25.0 * size ** 3
    elif method in ("floquet", "implicit-floquet"):
        steps = getattr(diag, "n_steps", None) or 0
        work = 20.0 * steps * n ** 3 + eig
    else:
        work = 40.0 * n ** 3
    return work + POINT_OVERHEAD_FLOPS


def estimated_seconds(result) -> float:
    """:func:`estimated_flops` in seconds of one core (:data:`REFERENCE_FLOPS_PER_SECOND`)."""
    return estimated_flops(result) / REFERENCE_FLOPS_PER_SECOND
