"""Stabilisation data: identified frequencies and damping ratios versus the rank r.

METHODS.md: "Stable estimates are those that do not change with the rank r." The partial Floquet
analysis is repeated for every rank of a list on the same record; an estimate at rank r is marked
stable when the previous rank in the list has an estimate within ``frequency_tolerance``
(relative) in frequency and ``damping_tolerance`` (absolute) in damping ratio. The Hankel block
size is fixed for the largest rank, so every rank sees the same H_0 (and the same singular values).
"""
from __future__ import annotations

import itertools
from dataclasses import dataclass
from typing import Optional, Sequence

import numpy as np

from engine.core.validation import require
from engine.sysid.identify import IDENTIFICATION_METHODS, identify
from engine.sysid.pfa import check_rank, default_block_rows
from engine.sysid.signals import SignalRecord
from engine.core.blas_threads import single_threaded_blas

__all__ = ["StabilisationPoint", "StabilisationResult", "stabilisation_diagram", "MAX_RANKS"]

#: largest number of ranks of one stabilisation diagram
MAX_RANKS = 200


@dataclass(frozen=True)
class StabilisationPoint:
    """One identified mode at one rank.

    Attributes
    ----------
    rank : int
    frequency_hz, damping_ratio, sigma : float
    amplitude : float
        Overall synthesis amplitude (small for spurious, noise-fitting modes).
    stable : bool
        Frequency and damping agree with an estimate at the previous rank.
    """

    rank: int
    frequency_hz: float
    damping_ratio: float
    sigma: float
    amplitude: float
    stable: bool


@dataclass(frozen=True)
class StabilisationResult:
    """Result of :func:`stabilisation_diagram`.

    Attributes
    ----------
    ranks : ndarray of int
    points : tuple of StabilisationPoint
        Every identified mode at every rank.
    singular_values : ndarray
        Singular values of H_0 (the same for every rank).
    method : str
    """

    ranks: np.ndarray
    points: tuple
    singular_values: np.ndarray
    method: str

    def at_rank(self, rank: int) -> tuple:
        return tuple(p for p in self.points if p.rank == rank)

    def arrays(self) -> dict:
        """Columns ``rank, frequency_hz, damping_ratio, sigma, amplitude, stable`` as arrays."""
        keys = ("rank", "frequency_hz", "damping_ratio", "sigma", "amplitude", "stable")
        return {k: np.array([getattr(p, k) for p in self.points]) for k in keys}

    def to_dict(self) -> dict:
        return {"ranks": [int(r) for r in self.ranks],
                "points": [{"rank": p.rank, "frequency_hz": p.frequency_hz, "damping_ratio": p.damping_ratio,
                            "sigma": p.sigma, "amplitude": p.amplitude, "stable": p.stable}
                           for p in self.points],
                "singular_values": [float(s) for s in self.singular_values]}


@single_threaded_blas
def stabilisation_diagram(record: SignalRecord, ranks: Sequence[int] = tuple(range(2, 21, 2)), *,
                          method: str = "pfa-cpp", block_rows: Optional[int] = None,
                          frequency_tolerance: float = 0.01,
                          damping_tolerance: float = 0.002,
                          amplitude_tolerance: float = 1e-3) -> StabilisationResult:
    """Identify the modes of ``record`` at every rank in ``ranks`` (ascending).

    Parameters
    ----------
    record : SignalRecord
    ranks : sequence of int
        Ranks to try, e.g. 2, 4, ..., 20. Ranks above what the record supports raise InputError.
    method, block_rows :
        As for :func:`engine.sysid.identify.identify`.
    frequency_tolerance : float
        Relative frequency change allowed between successive ranks for a stable estimate.
    damping_tolerance : float
        Absolute damping-ratio change allowed for a stable estimate.
    amplitude_tolerance : float
        Estimates whose synthesised amplitude is below this fraction of the largest at the same
        rank are never stable: at high rank the extra poles fit round-off or noise, and such poles
        can repeat from rank to rank without being modes of the system.
    """
    require(method in IDENTIFICATION_METHODS, f"unknown method {method!r}; choose one of "
                                              f"{', '.join(IDENTIFICATION_METHODS)}")
    # at most MAX_RANKS ranks are read (a range to 1e20 is refused without being listed)
    given = list(itertools.islice(iter(ranks), MAX_RANKS + 1))
    require(len(given) <= MAX_RANKS, f"ranks: at most {MAX_RANKS} ranks, got more")
    ranks = np.array(sorted(set(int(r) for r in given)), dtype=int)
    require(ranks.size >= 1 and ranks[0] >= 1, f"ranks must be integers >= 1, got {list(ranks)}")
    # one block size (fixed by the largest rank) keeps the same H_0 for every rank; Coleman
    # post-processing keeps the number of signals
    if block_rows is None:
        block_rows = default_block_rows(record.n_samples, record.n_signals, int(ranks[-1]),
                                         IDENTIFICATION_METHODS[method][1],
                                         int(round(record.samples_per_revolution)))
    # the largest rank first: refused before any identification if the record cannot support it
    # (Coleman post-processing keeps the samples and the number of signals)
    check_rank(record, int(ranks[-1]), IDENTIFICATION_METHODS[method][1], block_rows)
    points = []
    previous = None
    sv = None
    for r in ranks:
        res = identify(record, method, int(r), block_rows)
        sv = res.singular_values
        f, z = res.frequencies_hz, res.damping_ratios
        top = max((m.amplitude for m in res.modes), default=0.0)
        for m in res.modes:
            stable = False
            if previous is not None and previous[0].size and m.amplitude >= amplitude_tolerance * top:
                rel = np.abs(previous[0] - m.frequency_hz) / max(abs(m.frequency_hz), 1e-300)
                dz = np.abs(previous[1] - m.damping_ratio)
                stable = bool(np.any((rel <= frequency_tolerance) & (dz <= damping_tolerance)))
            points.append(StabilisationPoint(int(r), m.frequency_hz, m.damping_ratio, m.sigma, m.amplitude,
                                             stable))
        previous = (f, z)
    return StabilisationResult(ranks, tuple(points), sv, method)
