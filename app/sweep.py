"""Campbell sweeps of the dashboard: picklable point functions, bounded use of a shared process
pool, mode tracking, and the compaction of results kept in the server's caches (no panel).

A sweep is a :class:`SweepPlan`: ``point_fn(input) -> ModalResult`` with the method bound
(picklable, so it can run in a worker process: :class:`engine.sweep.points.ModelPoint`), the
inputs, the swept values and the parameter name. :func:`run_sweep`
evaluates it with the engine's :func:`engine.sweep.runner.sweep` (serially or on an executor with
at most ``max_in_flight`` points submitted at a time, so that with one process pool shared by all
sessions a long sweep of one user never queues more than a few points ahead of another user's)
and tracks the modes with :func:`engine.sweep.campbell.tracked_campbell` (MAC).
"""
from __future__ import annotations

import dataclasses
from dataclasses import dataclass
from typing import Callable, Optional, Sequence

import numpy as np

from engine.methods.registry import analyze
from engine.sweep.campbell import CampbellResult, tracked_campbell
from engine.sweep.runner import sweep
from engine.modal.labels import label_family
from engine.modal.results import ModalResult

__all__ = ["SweepPlan", "analyze_model", "run_sweep", "hide_modes", "hide_tracks",
           "MAX_HARMONIC", "SWEEP_HARMONIC"]

#: largest |j| kept in the mode spectra of cached results (the spectrum view shows at most 20)
MAX_HARMONIC = 20
#: sweep points keep only the identified harmonic (j = 0: the mean shape the MAC tracking uses), so
#: little is pickled back from worker processes
SWEEP_HARMONIC = 0


def hide_modes(result: Optional[ModalResult], labels: Sequence[str]) -> Optional[ModalResult]:
    """``result`` without the modes labelled one of ``labels`` (their family: ``aero lag with ...``
    is an ``aero lag`` mode, :func:`engine.modal.labels.label_family`)."""
    if result is None or not labels:
        return result
    return dataclasses.replace(result, modes=tuple(m for m in result.modes if label_family(m.label) not in labels))


def hide_tracks(campbell: Optional[CampbellResult], labels: Sequence[str]) -> Optional[CampbellResult]:
    """``campbell`` without the tracks labelled one of ``labels`` (or of their family)."""
    if campbell is None or not labels:
        return campbell
    keep = [t for t, lab in enumerate(campbell.labels) if label_family(lab) not in labels]
    if len(keep) == len(campbell.labels):
        return campbell
    return dataclasses.replace(campbell, labels=[campbell.labels[t] for t in keep],
                               eigenvalues=campbell.eigenvalues[keep], mac=campbell.mac[keep],
                               mode_index=campbell.mode_index[keep])


@dataclass(frozen=True)
class SweepPlan:
    """What a sweep computes: ``point_fn(inputs[s])`` for every point ``s``; ``values`` are
    the swept values stored in the CampbellResult (rad/s for ``rotor_speed``, m/s for ``wind_speed``)."""

    point_fn: Callable
    inputs: tuple
    values: np.ndarray
    parameter: str


def analyze_model(model, method: str) -> ModalResult:
    """Modal analysis of an engine model at its operating point: the model's own ``modes(method)``
    when it has one (the turbine's labels and Floquet step count), else ``analyze(model.system())``
    (as :class:`engine.sweep.points.ModelPoint` does for each point of a sweep)."""
    modes = getattr(model, "modes", None)
    if callable(modes):
        return modes(method)
    labelling = model.labelling() if callable(getattr(model, "labelling", None)) else None
    return analyze(model.system(), method=method, labelling=labelling)


def run_sweep(plan: SweepPlan, method: str, executor=None, max_in_flight: int = 2,
              progress: Optional[Callable] = None, should_stop: Optional[Callable] = None,
              partial: Optional[Callable] = None) -> CampbellResult:
    """Evaluate ``plan`` and track the modes over the points.

    ``progress(done, total)`` after each point; ``should_stop()`` is polled while waiting and
    raises :class:`engine.sweep.campbell.SweepCancelled`; ``partial(diagram)`` is called as each
    point arrives (not after the last) with ``diagram()``, which tracks the points collected so far,
    so a receiver that skips this one does not pay for the tracking. The result keeps no per-point
    results (``results=()``): the dashboard only needs the tracked exponents.
    """
    collected = []
    n = len(plan.inputs)

    def on_point(index, result):
        collected.append(result)
        if partial is not None and len(collected) < n:
            so_far = tuple(collected)
            partial(lambda: tracked_campbell(so_far, method, plan.parameter, plan.values[:len(so_far)],
                                             keep_results=False))

    results = sweep(plan.point_fn, plan.inputs, executor, max(1, int(max_in_flight)), progress, should_stop,
                    on_point=on_point)
    return tracked_campbell(results, method, plan.parameter, plan.values, keep_results=False)
