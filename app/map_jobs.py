"""What the stability-map view computes: a picklable job around the engine's map (no panel).

:class:`MapJob` is a pure function of an engine model, a method and two axes in page units
(rotor speed in rpm, every other axis in its parameter's unit): the engine checks the axes
(:func:`engine.sweep.stability_map.map_axis`, :func:`~engine.sweep.stability_map.check_axes`),
builds the grid, runs its points through the one sweep loop on the session's executor (the
server's worker processes) and tracks the modes (:func:`engine.sweep.stability_map.stability_map`).
``partial(diagram)`` receives, after every completed row, a callable returning the outcome of the
rows so far, so the page fills in row by row. Errors come back in :attr:`MapOutcome.error`; a
cancelled map in :attr:`MapOutcome.cancelled` (:mod:`app.outcomes`).
"""
from __future__ import annotations

import time
from dataclasses import dataclass
from typing import Callable, Optional

from engine.models.parameters import ROTOR_SPEED
from engine.sweep.stability_map import MapAxis, StabilityMap, check_axes, map_axis, stability_map

from .outcomes import PooledJob, Supersede, failed_outcome

__all__ = ["MapOutcome", "MapJob", "MapCancel", "compute_map", "page_axis", "MAP_MAX_POINTS", "WIND_SPEED",
           "PAGE_ROTOR_SPEED_UNIT"]

#: largest map of the page (points), below the engine's bound: a turbine point takes about 0.3 s
MAP_MAX_POINTS = 400
WIND_SPEED = "wind_speed"
#: the page's unit of the rotor-speed axis
PAGE_ROTOR_SPEED_UNIT = "rpm"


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


def page_axis(model, name: str, lo: float, hi: float, n: int) -> MapAxis:
    """The engine axis of page axis ``name`` from ``lo`` to ``hi`` in ``n`` points, in page units
    (the rotor speed in rpm: the engine converts it to its rad/s)."""
    return map_axis(model, name, lo, hi, int(n), unit=PAGE_ROTOR_SPEED_UNIT if name == ROTOR_SPEED else None)


def compute_map(model, method: str, x: tuple, y: tuple, executor=None, max_in_flight: Optional[int] = 2,
                should_stop: Optional[Callable] = None, progress: Optional[Callable] = None,
                partial: Optional[Callable] = None) -> MapOutcome:
    """Map of engine ``model`` over ``x`` and ``y`` (each ``(name, lo, hi, n)`` in page units).
    Along a wind-speed axis the optional parameters (the turbine's rpm and pitch) come from the
    operating schedule at each point."""
    t0 = time.perf_counter()
    try:
        check_axes(model, x[0], y[0])
        if WIND_SPEED in (x[0], y[0]):
            model = model.schedule_form()
        xa, ya = page_axis(model, *x), page_axis(model, *y)
        total = xa.values.size * ya.values.size

        def rows_so_far(rows):
            def outcome() -> MapOutcome:
                m = rows()
                return MapOutcome(map=m, done=m.shape[0] * m.shape[1], total=total, y=ya)
            partial(outcome)

        report = (lambda done, n: progress(done / n)) if progress else None
        result = stability_map(model, xa, ya, method, executor=executor, max_in_flight=max_in_flight,
                               progress=report, should_stop=should_stop, max_points=MAP_MAX_POINTS,
                               partial=rows_so_far if partial is not None else None)
    except Exception as exc:
        return failed_outcome(MapOutcome, exc, t0)
    return MapOutcome(map=result, seconds=time.perf_counter() - t0, done=total, total=total, y=ya)


@dataclass(frozen=True)
class MapJob(PooledJob):
    """:func:`compute_map` as a runner job (picklable; ``executor`` and ``partial``, the
    :class:`~app.outcomes.PooledJob` fields, stay where the map is coordinated)."""

    model: object
    method: str
    x: tuple
    y: tuple

    def __call__(self, should_stop=None, progress=None) -> MapOutcome:
        return compute_map(self.model, self.method, self.x, self.y, self.executor, self.max_in_flight,
                           should_stop, progress, self.partial)


@dataclass(frozen=True)
class MapCancel(Supersede):
    """A job that supersedes the running map (its queued points are cancelled) and does nothing."""

    outcome: type = MapOutcome
