"""What the stability-map view computes: a picklable job around the engine's map (no panel).

:class:`MapJob` is a pure function of an engine model, a method and two axes in page units
(rotor speed in rpm, every other axis in its parameter's unit): the engine builds the grid
(:func:`engine.sweep.stability_map.map_plan`), runs its points through the one sweep loop on the
session's executor (the server's worker processes) and tracks the modes
(:func:`engine.sweep.stability_map.tracked_map`). ``partial(diagram)`` receives, after every
completed row, a callable returning the map of the rows so far, so the page fills in row by row.
Errors come back in :attr:`MapOutcome.error`; a cancelled map in :attr:`MapOutcome.cancelled`.
"""
from __future__ import annotations

import time
from dataclasses import dataclass, field
from typing import Callable, Optional

import numpy as np

from engine.core.units import RAD_S_PER_RPM
from engine.core.validation import require
from engine.methods.registry import PERIODIC_METHODS
from engine.models.parameters import ROTOR_SPEED
from engine.sweep.campbell import budgeted_sweep
from engine.sweep.runner import SweepCancelled
from engine.sweep.stability_map import MapAxis, StabilityMap, map_plan, tracked_map

from .jobs import _schedule_form, error_text

__all__ = ["MapOutcome", "MapJob", "MapCancel", "compute_map", "map_axis", "MAP_MAX_POINTS", "WIND_SPEED"]

#: largest map of the page (points), below the engine's bound: a turbine point takes about 0.3 s
MAP_MAX_POINTS = 400
WIND_SPEED = "wind_speed"


@dataclass(frozen=True)
class MapOutcome:
    """A computed (or partial) map; ``done`` of ``total`` points; ``y`` the whole map's vertical
    axis (a partial map has only its first rows)."""

    map: Optional[StabilityMap] = None
    error: str = ""
    cancelled: bool = False
    seconds: float = 0.0
    done: int = 0
    total: int = 0
    y: Optional[MapAxis] = None


def map_axis(model, name: str, lo: float, hi: float, n: int) -> MapAxis:
    """The engine axis of page axis ``name`` from ``lo`` to ``hi`` in ``n`` points (page units:
    rotor speed in rpm, converted to the engine's rad/s)."""
    require(np.isfinite(lo) and np.isfinite(hi) and hi > lo, f"map range must have max > min, got {lo:g} to {hi:g}")
    require(int(n) >= 2, f"map points per axis must be >= 2, got {n}")
    axis = next((a for a in type(model).map_axes() if a.name == name), None)
    require(axis is not None, f"model {type(model).NAME!r} has no map axis {name!r}")
    values = np.linspace(float(lo), float(hi), int(n))
    if name == ROTOR_SPEED:
        return MapAxis(name, values * RAD_S_PER_RPM, "rad/s", axis.title)
    return MapAxis(name, values, axis.unit, axis.title)


def compute_map(model, method: str, x: tuple, y: tuple, executor=None, max_in_flight: Optional[int] = 2,
                should_stop: Optional[Callable] = None, progress: Optional[Callable] = None,
                partial: Optional[Callable] = None) -> MapOutcome:
    """Map of engine ``model`` over ``x`` and ``y`` (each ``(name, lo, hi, n)`` in page units).
    Along a wind-speed axis the optional parameters (the turbine's rpm and pitch) come from the
    operating schedule at each point."""
    t0 = time.perf_counter()
    try:
        if WIND_SPEED in (x[0], y[0]):
            model = _schedule_form(model)
        plan = map_plan(model, map_axis(model, *x), map_axis(model, *y), method, max_points=MAP_MAX_POINTS)
        if method in PERIODIC_METHODS:
            slowest = min(float(plan.point.model_at(v).rotor_speed) for v in plan.values)
            require(slowest > 0, f"method {method!r} needs a turning rotor: every map point needs a rotor speed > 0")
    except Exception as exc:
        return MapOutcome(error=error_text(exc), seconds=time.perf_counter() - t0)
    ny, nx = plan.shape
    results = []

    def on_point(index, result):
        results.append(result)
        rows = len(results) // nx
        if partial is not None and len(results) % nx == 0 and rows < ny:
            done = list(results)
            partial(lambda: MapOutcome(map=tracked_map(done, method, plan.x, _first_rows(plan.y, rows)),
                                       done=len(done), total=nx * ny, y=plan.y))

    report = (lambda done, total: progress(done / total)) if progress else None
    try:
        budgeted_sweep(plan.point, plan.values, executor, max_in_flight, report, should_stop, on_point=on_point)
        result = tracked_map(results, method, plan.x, plan.y)
    except SweepCancelled:
        return MapOutcome(cancelled=True, seconds=time.perf_counter() - t0)
    except Exception as exc:
        return MapOutcome(error=error_text(exc), seconds=time.perf_counter() - t0)
    return MapOutcome(map=result, seconds=time.perf_counter() - t0, done=nx * ny, total=nx * ny, y=plan.y)


def _first_rows(axis: MapAxis, rows: int) -> MapAxis:
    return MapAxis(axis.name, axis.values[:rows], axis.unit, axis.title)


@dataclass(frozen=True)
class MapJob:
    """:func:`compute_map` as a runner job (picklable; ``executor`` and ``partial`` stay where the
    map is coordinated)."""

    model: object
    method: str
    x: tuple
    y: tuple
    executor: object = field(default=None, compare=False)
    max_in_flight: int = 2
    partial: object = field(default=None, compare=False)

    def __call__(self, should_stop=None, progress=None) -> MapOutcome:
        return compute_map(self.model, self.method, self.x, self.y, self.executor, self.max_in_flight,
                           should_stop, progress, self.partial)


@dataclass(frozen=True)
class MapCancel:
    """A job that supersedes the running map (its queued points are cancelled) and does nothing."""

    def __call__(self, should_stop=None, progress=None) -> MapOutcome:
        return MapOutcome(cancelled=True)
