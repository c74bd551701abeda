"""Campbell sweeps of the dashboard: picklable point functions, bounded use of a shared process
pool, mode tracking, and the compaction of results kept in the server's caches (no panel).

A sweep is a :class:`SweepPlan`: ``point_fn(input, method) -> ModalResult`` (picklable, so it can
run in a worker process), the inputs, the swept values and the parameter name. :func:`run_sweep`
evaluates it serially or on an executor with at most ``max_in_flight`` points submitted at a time,
so that with one process pool shared by all sessions a long sweep of one user never queues more
than a few points ahead of another user's (the pool's queue is first in, first out). Modes are
tracked with the engine's :func:`engine.sweep.campbell.track_modes` (MAC), as in
:func:`engine.sweep.campbell.campbell_sweep`, whose loop cannot post-process each point in the worker
(labels, compaction) nor bound the submissions.
"""
from __future__ import annotations

import concurrent.futures
import dataclasses
from dataclasses import dataclass
from typing import Callable, Optional, Sequence

import numpy as np

from engine.methods.registry import analyze
from engine.sweep.campbell import CampbellResult, SweepCancelled, tracked_campbell
from engine.modal.results import ModalResult

__all__ = ["SweepPlan", "FactoryPoint", "run_sweep", "compact_result", "hide_modes", "hide_tracks",
           "MAX_HARMONIC", "SWEEP_HARMONIC"]

#: largest |j| kept in the mode spectra of cached results (the spectrum view shows at most 20)
MAX_HARMONIC = 20
#: sweep points keep only the identified harmonic (j = 0: the mean shape the MAC tracking uses), so
#: little is pickled back from worker processes
SWEEP_HARMONIC = 0


def compact_result(result: ModalResult, max_harmonic: int = MAX_HARMONIC) -> ModalResult:
    """``result`` with the mode spectra cut to ``|j| <= max_harmonic``.

    A Floquet result of the 70-state turbine at low rotor speed carries hundreds of harmonics per
    mode (30 MB at 2.4 rpm, 180 MB at 0.4 rpm); the dashboard shows at most 20, and only these are
    kept in its caches and sent back from worker processes.
    """
    modes = []
    for m in result.modes:
        keep = np.abs(m.harmonics) <= max(max_harmonic, abs(int(m.harmonic_index)))
        if keep.all():
            modes.append(m)
            continue
        modes.append(dataclasses.replace(m, harmonics=m.harmonics[keep], physical_spectrum=m.physical_spectrum[keep],
                                         multiblade_spectrum=m.multiblade_spectrum[keep]))
    return dataclasses.replace(result, modes=tuple(modes))


def hide_modes(result: Optional[ModalResult], labels: Sequence[str]) -> Optional[ModalResult]:
    """``result`` without the modes labelled one of ``labels``."""
    if result is None or not labels:
        return result
    return dataclasses.replace(result, modes=tuple(m for m in result.modes if m.label not in labels))


def hide_tracks(campbell: Optional[CampbellResult], labels: Sequence[str]) -> Optional[CampbellResult]:
    """``campbell`` without the tracks labelled one of ``labels``."""
    if campbell is None or not labels:
        return campbell
    keep = [t for t, lab in enumerate(campbell.labels) if lab not in labels]
    if len(keep) == len(campbell.labels):
        return campbell
    return dataclasses.replace(campbell, labels=[campbell.labels[t] for t in keep],
                               eigenvalues=campbell.eigenvalues[keep], mac=campbell.mac[keep],
                               mode_index=campbell.mode_index[keep])


@dataclass(frozen=True)
class SweepPlan:
    """What a sweep computes: ``point_fn(inputs[s], method)`` for every point ``s``; ``values`` are
    the swept values stored in the CampbellResult (rad/s for ``rotor_speed``, m/s for ``wind_speed``)."""

    point_fn: Callable
    inputs: tuple
    values: np.ndarray
    parameter: str


@dataclass(frozen=True)
class FactoryPoint:
    """Picklable point function of a ``rotor_speed -> PeriodicSystem`` factory."""

    factory: Callable

    def __call__(self, rotor_speed: float, method: str) -> ModalResult:
        return compact_result(analyze(self.factory(float(rotor_speed)), method=method), SWEEP_HARMONIC)


def _evaluate(plan: SweepPlan, method: str, executor, max_in_flight: int, progress, should_stop) -> list:
    n = len(plan.inputs)
    stop = should_stop or (lambda: False)
    results = []
    if executor is None:
        for s, x in enumerate(plan.inputs):
            if stop():
                raise SweepCancelled("sweep superseded")
            results.append(plan.point_fn(x, method))
            if progress:
                progress(s + 1, n)
        return results
    futures = {}
    submitted = 0
    try:
        for s in range(n):
            while submitted < n and submitted - s < max_in_flight:
                futures[submitted] = executor.submit(plan.point_fn, plan.inputs[submitted], method)
                submitted += 1
            while True:
                if stop():
                    raise SweepCancelled("sweep superseded")
                try:
                    results.append(futures[s].result(timeout=0.2))
                    del futures[s]
                    break
                except concurrent.futures.TimeoutError:
                    continue
            if progress:
                progress(s + 1, n)
    finally:
        for f in futures.values():
            f.cancel()
    return results


def run_sweep(plan: SweepPlan, method: str, executor=None, max_in_flight: int = 2,
              progress: Optional[Callable] = None, should_stop: Optional[Callable] = None) -> CampbellResult:
    """Evaluate ``plan`` and track the modes over the points.

    ``progress(done, total)`` after each point; ``should_stop()`` is polled while waiting and
    raises :class:`engine.sweep.campbell.SweepCancelled`. The result keeps no per-point results
    (``results=()``): the dashboard only needs the tracked exponents.
    """
    results = _evaluate(plan, method, executor, max(1, int(max_in_flight)), progress, should_stop)
    return tracked_campbell(results, method, plan.parameter, plan.values, keep_results=False)
