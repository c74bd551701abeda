"""Stability maps: tracked modes over a grid of two model parameters.

A Campbell diagram varies one quantity; a stability map varies two, ``x`` and ``y`` (any two axes
of ``model.at(axis, value)``: ``rotor_speed`` in rad/s, a declared parameter in its own unit, or
one blade's entry of a per-blade parameter, ``blade_stiffness_factors_1``; see
:meth:`engine.models.parameters.ModelBase.map_axes`). Every grid point is the model's own modal
analysis at ``model.at(x, x_i).at(y, y_j)`` (:class:`MapPoint`), run through the engine's one
sweep loop :func:`engine.sweep.runner.sweep` (serially, on a ``ProcessPoolExecutor`` or a Dask
``distributed.Client``), row by row (``y`` outer, ``x`` inner). Parameters the model resolves
itself follow it: the turbine with ``rpm``/``pitch`` unset takes them from its operating schedule
at each grid point's wind speed, as ``campbell --wind-speeds`` does.

Mode tracking on the grid (:func:`track_map`), by the modal assurance criterion of the mean
multi-blade position shapes (:func:`engine.sweep.campbell.mac_matrix`):

1. along ``x``, each row on its own, with the Campbell tracking (:func:`track_modes`: optimal
   one-to-one assignment of successive points, cost ``1 - MAC`` plus a small relative-frequency
   term);
2. the rows are then linked along ``y``: a track of row ``j`` continues the map track whose mode
   shapes at the previous rows it resembles most, scored over all columns where both have a mode
   (the cost of 1 summed against the map track's latest mode in each column, plus ``1 -
   link_mac`` for each column of the row track the map track lacks), by an optimal one-to-one
   assignment in which starting a new map track costs ``1 - link_mac`` per column (default
   ``link_mac`` 0.5); a link whose mean MAC is below ``link_mac``, or that shares no column,
   is never made.

The axes and their checks are defined here once for the CLI's ``map`` and the dashboard's map
(:func:`map_axis`: name, range and unit, a rotor speed also in rpm; :func:`check_axes`: two
different quantities; :func:`check_map_size`; :func:`map_plan`: every point's model valid, a
turning rotor for the periodic methods).

Grids are indexed ``[iy, ix]`` (rows along ``y``, as an image). The least-damped mode at a
point is the one of smallest damping ratio among all modes there (every mode of a point lies on
exactly one track).
"""
from __future__ import annotations

from dataclasses import dataclass, field
from typing import Callable, Optional, Sequence

import numpy as np
from scipy.optimize import linear_sum_assignment

from engine.core.naming import option_name
from engine.core.units import convert
from engine.core.validation import InputError, check_finite, require
from engine.modal.labels import track_labels
from engine.modal.results import ModalResult
from engine.sweep.campbell import TrackedExponents, budgeted_sweep, mac_matrix, track_modes, tracking_vectors
from engine.sweep.points import ModelPoint

__all__ = ["MapAxis", "MapPoint", "MapPlan", "MapTracks", "LeastDamped", "StabilityMap", "MAX_MAP_POINTS",
           "map_axis", "check_axes", "check_map_size", "map_plan", "stability_map", "track_map", "tracked_map"]

#: largest number of grid points (x count times y count) of one map
MAX_MAP_POINTS = 1000

_NO_LINK = 1e6  # cost of linking tracks that share no column


@dataclass(frozen=True)
class MapAxis:
    """One axis of a map: ``name`` as for ``model.at`` (``rotor_speed`` in rad/s, else the
    parameter's unit), ``values`` in ``unit``, ``title`` in words."""

    name: str
    values: np.ndarray
    unit: str = ""
    title: str = ""

    def __post_init__(self):
        vals = np.array([check_finite(f"{self.name}[{i}]", v) for i, v in enumerate(np.ravel(self.values))],
                        dtype=float)
        require(vals.size >= 1, f"map axis {self.name!r} needs at least one value")
        object.__setattr__(self, "values", vals)

    @property
    def option(self) -> str:
        """The CLI's name of the axis (:func:`~engine.core.naming.option_name`)."""
        return option_name(self.name)


@dataclass(frozen=True)
class MapPoint:
    """``(x_value, y_value) -> ModalResult`` of ``model.at(x, x_value).at(y, y_value)``: the
    model's own analysis as :class:`~engine.sweep.points.ModelPoint` (picklable; spectra cut to
    ``|j| <= max_harmonic`` in the worker, default 0: the mean shapes the tracking uses)."""

    model: object
    x: str
    y: str
    method: str = "floquet"
    options: dict = field(default_factory=dict)
    max_harmonic: Optional[int] = 0

    def model_at(self, value):
        """The model at grid value ``(x_value, y_value)`` (the model's InputError when out of range)."""
        xv, yv = value
        return self.model.at(self.x, float(xv)).at(self.y, float(yv))

    def __call__(self, value) -> ModalResult:
        xv, yv = value
        return ModelPoint(self.model.at(self.x, float(xv)), self.y, self.method, self.options,
                          self.max_harmonic)(float(yv))


@dataclass(frozen=True)
class MapPlan:
    """What a map computes: the point function, its values in sweep order (row-major: ``y``
    outer, ``x`` inner) and the axes."""

    point: MapPoint
    values: tuple
    x: MapAxis
    y: MapAxis

    @property
    def shape(self) -> tuple:
        """``(ny, nx)``."""
        return (self.y.values.size, self.x.values.size)

    def model_at(self, ix: int, iy: int):
        """The model at grid point ``(ix, iy)``."""
        return self.point.model_at((self.x.values[ix], self.y.values[iy]))


def _model_class(model):
    return model if isinstance(model, type) else type(model)


def map_axis(model, name: str, start: float, stop: float, count: int, unit: Optional[str] = None) -> MapAxis:
    """The axis ``name`` of ``model`` (class or instance; :meth:`~engine.models.parameters.ModelBase.map_axis`,
    the CLI form ``blade-stiffness-factors-1`` accepted) with ``count`` evenly spaced values from
    ``start`` to ``stop`` given in ``unit`` (default the axis' own; the rotor speed also in rpm),
    expressed in the axis' unit (rad/s for the rotor speed). InputError naming the axis for a bad
    count (1 to :data:`MAX_MAP_POINTS`), range (from < to; from = to for one value) or unit."""
    axis = _model_class(model).map_axis(name)
    unit = axis.unit if unit is None else unit
    if isinstance(count, (bool, np.bool_)) or not isinstance(count, (int, np.integer)):
        raise InputError(f"map axis {axis.option}: the count must be an integer, got {count!r}")
    require(1 <= count <= MAX_MAP_POINTS, f"map axis {axis.option}: give 1 to {MAX_MAP_POINTS} values, got {count}")
    lo = check_finite(f"map axis {axis.option} from", start)
    hi = check_finite(f"map axis {axis.option} to", stop)
    shown = f" {unit}" if unit and unit != "-" else ""
    require(lo < hi or (lo == hi and count == 1),
            f"map axis {axis.option}: the range needs from < to (from = to for a single value), "
            f"got {lo:g} to {hi:g}{shown}")
    try:
        values = convert(np.linspace(lo, hi, int(count)), unit, axis.unit)
    except ValueError:
        raise InputError(f"map axis {axis.option} is in {axis.unit}, not {unit}") from None
    return MapAxis(axis.name, values, axis.unit, axis.title)


def check_axes(model, x: str, y: str) -> tuple:
    """The :class:`~engine.models.parameters.SweepAxis` of map axes ``x`` and ``y`` of ``model``:
    InputError when they are the same axis or set the same parameter (the turbine's ``rpm`` and
    ``rotor_speed``); different blades of one per-blade parameter are different axes."""
    cls = _model_class(model)
    ax, ay = cls.map_axis(x), cls.map_axis(y)
    require(ax.name != ay.name, f"the map axes must differ, got {ax.option!r} twice")
    if ax.parameter == ay.parameter and ax.blade == ay.blade:
        speed = cls.rotor_speed_parameter()
        what = "the rotor speed" if speed is not None and ax.parameter == speed.name else ax.parameter.replace("_", " ")
        raise InputError(f"the map axes {ax.option!r} and {ay.option!r} both set {what}")
    return ax, ay


def check_map_size(nx: int, ny: int, max_points: int = MAX_MAP_POINTS) -> None:
    """InputError when a map of ``nx`` by ``ny`` points has more than ``max_points``."""
    n = int(nx) * int(ny)
    require(n <= max_points, f"a map has at most {max_points} points (x count times y count), "
                             f"got {nx} x {ny} = {n}")


def map_plan(model, x: MapAxis, y: MapAxis, method: str = "floquet", options: Optional[dict] = None,
             max_points: int = MAX_MAP_POINTS, max_harmonic: Optional[int] = 0) -> MapPlan:
    """The :class:`MapPlan` of a map of ``model`` over ``x`` and ``y``; every grid point's model is
    built first, so a value the model refuses raises its InputError before anything is computed.
    InputError when the axes are the same (:func:`check_axes`), the grid has more than
    ``max_points`` points, or a periodic method meets a point without rotor speed."""
    from engine.methods.registry import PERIODIC_METHODS
    require(x.name != y.name, f"the map axes must differ, got {x.option!r} twice")
    names = {a.name for a in _model_class(model).map_axes()} if hasattr(_model_class(model), "map_axes") else set()
    if {x.name, y.name} <= names:
        check_axes(model, x.name, y.name)  # else the model's ``at`` names what it refuses
    check_map_size(x.values.size, y.values.size, max_points)
    point = MapPoint(model, x.name, y.name, method, dict(options or {}), max_harmonic)
    values = tuple((float(xv), float(yv)) for yv in y.values for xv in x.values)
    models = [point.model_at(v) for v in values]
    if method in PERIODIC_METHODS and models and hasattr(models[0], "rotor_speed"):
        slowest = min(float(m.rotor_speed) for m in models)
        require(slowest > 0, f"method {method!r} needs a turning rotor (a rotor period): every map point needs a "
                             f"rotor speed > 0 rad/s, got {slowest:g}")
    return MapPlan(point, values, x, y)


# --------------------------------------------------------------------------------------------------
@dataclass(frozen=True)
class MapTracks:
    """Result of :func:`track_map`: ``tracks[t, iy, ix]`` is the index of track ``t``'s mode in the
    results of point ``(ix, iy)`` (-1: none there); ``mac[t, iy, ix]`` its MAC with the track's
    mode at the previous point of its row (nan at the row's first point of the track)."""

    tracks: np.ndarray
    mac: np.ndarray


def track_map(grid: Sequence[Sequence[ModalResult]], frequency_weight: float = 0.05,
              link_mac: float = 0.5) -> MapTracks:
    """Track the modes of a grid of results (``grid[iy][ix]``) along ``x`` and ``y`` (module
    docstring: rows tracked along ``x``, then linked along ``y``)."""
    ny = len(grid)
    nx = len(grid[0]) if ny else 0
    require(all(len(row) == nx for row in grid), "every row of a map needs the same number of points")
    vecs = [[tracking_vectors(r) for r in row] for row in grid]
    freqs = [[np.asarray(r.frequencies_hz, dtype=float) for r in row] for row in grid]
    tracks, macs, latest = [], [], []  # latest[t][ix]: (shape, frequency) of track t's latest mode in column ix
    for j, row in enumerate(grid):
        row_tracks = track_modes(row, frequency_weight)
        rt = np.array(row_tracks.tracks, dtype=int).reshape(-1, nx)
        links = _link_rows(rt, vecs[j], freqs[j], latest, frequency_weight, link_mac) if tracks else {}
        for a in range(rt.shape[0]):
            t = links.get(a)
            if t is None:
                t = len(tracks)
                tracks.append(np.full((ny, nx), -1, dtype=int))
                macs.append(np.full((ny, nx), np.nan))
                latest.append([None] * nx)
            for i in range(nx):
                k = rt[a, i]
                if k >= 0:
                    tracks[t][j, i] = k
                    macs[t][j, i] = row_tracks.mac[a][i]
                    latest[t][i] = (vecs[j][i][k], freqs[j][i][k])
    shape = (len(tracks), ny, nx)
    return MapTracks(tracks=np.array(tracks, dtype=int).reshape(shape), mac=np.array(macs, dtype=float).reshape(shape))


def _link_rows(rt, vecs, freqs, latest, frequency_weight, link_mac) -> dict:
    """Row track -> map track by an optimal assignment (module docstring).

    The cost of continuing map track ``t`` with row track ``a`` is the sum over the columns both
    have of the tracking cost, plus ``1 - link_mac`` for every other column of ``a``; starting a
    new track costs ``1 - link_mac`` per column of ``a``. So evidence from many shared columns
    outweighs a chance resemblance in one, and a link of mean MAC below ``link_mac`` is refused.
    """
    n_t, n_a = len(latest), rt.shape[0]
    cost_sum = np.zeros((n_t, n_a))
    mac_sum = np.zeros((n_t, n_a))
    count = np.zeros((n_t, n_a))
    for i in range(rt.shape[1]):
        ts = [t for t in range(n_t) if latest[t][i] is not None]
        a_idx = np.flatnonzero(rt[:, i] >= 0)
        if not ts or not a_idx.size:
            continue
        prev_vec = np.array([latest[t][i][0] for t in ts])
        prev_f = np.array([latest[t][i][1] for t in ts])
        modes = rt[a_idx, i]
        mac = mac_matrix(prev_vec, vecs[i][modes])
        scale = np.maximum(np.abs(prev_f)[:, None], 1e-12)
        cost = (1 - mac) + frequency_weight * np.abs(prev_f[:, None] - freqs[i][modes][None, :]) / scale
        sel = np.ix_(ts, a_idx)
        cost_sum[sel] += cost
        mac_sum[sel] += mac
        count[sel] += 1
    per_column = 1.0 - link_mac
    n_cols = (rt >= 0).sum(axis=1)
    linkable = (count > 0) & (mac_sum >= link_mac * np.maximum(count, 1))
    cost = np.where(linkable, cost_sum + per_column * (n_cols[None, :] - count), _NO_LINK)
    new = np.full((n_a, n_a), _NO_LINK)
    np.fill_diagonal(new, per_column * n_cols)
    rows, cols = linear_sum_assignment(np.vstack([cost, new]))
    return {int(a): int(t) for t, a in zip(rows, cols) if t < n_t and linkable[t, a]}


# --------------------------------------------------------------------------------------------------
@dataclass(frozen=True)
class LeastDamped:
    """The least-damped mode at every grid point (arrays ``(ny, nx)``): its ``track`` (index into
    the map's tracks, -1 where a point has no mode), ``label``, ``damping_ratio`` and
    ``frequency_hz`` (nan where a point has no mode)."""

    track: np.ndarray
    label: list
    damping_ratio: np.ndarray
    frequency_hz: np.ndarray


@dataclass(frozen=True)
class StabilityMap(TrackedExponents):
    """Tracked modes over a grid of two parameters (module docstring).

    Attributes
    ----------
    method : str
        Method name of the registry used at every point.
    model : str
        Name of the analysed system.
    x, y : MapAxis
        The axes (grid index ``[iy, ix]``).
    labels : list of str
        One label per tracked mode (its most frequent label on the grid).
    eigenvalues : ndarray (M, ny, nx) complex
        Identified exponent of each track at each point, 1/s (nan where the track has no mode).
    mac : ndarray (M, ny, nx)
        MAC with the track's mode at the previous point of the row (:class:`MapTracks`).
    mode_index : ndarray of int (M, ny, nx)
        Index of the track's mode in the point's result (-1 where the track has no mode).
    rotor_speeds : ndarray (ny, nx)
        Rotor speed of each point, rad/s.
    results : tuple of tuples of ModalResult
        Per-point results ``results[iy][ix]`` (empty unless kept).
    """

    method: str
    model: str
    x: MapAxis
    y: MapAxis
    labels: list
    eigenvalues: np.ndarray
    mac: np.ndarray
    mode_index: np.ndarray
    rotor_speeds: np.ndarray
    results: tuple = field(default=(), repr=False)

    @property
    def shape(self) -> tuple:
        """``(ny, nx)``."""
        return self.rotor_speeds.shape

    @property
    def least_damped(self) -> LeastDamped:
        """The mode of smallest damping ratio at every point (:class:`LeastDamped`)."""
        zeta = self.damping_ratio
        ny, nx = self.shape
        track = np.full((ny, nx), -1, dtype=int)
        if zeta.shape[0]:
            present = np.isfinite(zeta).any(axis=0)
            track[present] = np.nanargmin(np.where(np.isfinite(zeta), zeta, np.inf), axis=0)[present]
        iy, ix = np.indices((ny, nx))
        has = track >= 0
        safe = np.where(has, track, 0)
        take = (lambda a: np.where(has, a[safe, iy, ix], np.nan)) if zeta.shape[0] else (
            lambda a: np.full((ny, nx), np.nan))
        labels = [[self.labels[track[r, c]] if has[r, c] else "" for c in range(nx)] for r in range(ny)]
        return LeastDamped(track=track, label=labels, damping_ratio=take(zeta), frequency_hz=take(self.frequency_hz))


def tracked_map(results: Sequence[ModalResult], method: str, x: MapAxis, y: MapAxis,
                keep_results: bool = False, *, model: Optional[str] = None) -> StabilityMap:
    """The :class:`StabilityMap` of per-point ``results`` in sweep order (row-major, ``y`` outer);
    each track is labelled with its most frequent (non-empty) label, one label per track
    (:func:`engine.modal.labels.track_labels`)."""
    ny, nx = y.values.size, x.values.size
    require(len(results) == nx * ny, f"a {nx} x {ny} map needs {nx * ny} results, got {len(results)}")
    grid = [tuple(results[j * nx:(j + 1) * nx]) for j in range(ny)]
    tracking = track_map(grid)
    n_t = tracking.tracks.shape[0]
    eig = np.full((n_t, ny, nx), np.nan + 1j * np.nan)
    per_track = []
    for t in range(n_t):
        names = []
        for j, i in zip(*np.nonzero(tracking.tracks[t] >= 0)):
            mode = grid[j][i].modes[tracking.tracks[t][j, i]]
            eig[t, j, i] = mode.eigenvalue
            if mode.label:
                names.append(mode.label)
        per_track.append(names)
    labels = track_labels(per_track)
    if model is None:
        model = results[0].model if results else ""
    return StabilityMap(method=method, model=model, x=x, y=y, labels=labels, eigenvalues=eig,
                        mac=tracking.mac, mode_index=tracking.tracks,
                        rotor_speeds=np.array([r.rotor_speed for r in results], dtype=float).reshape(ny, nx),
                        results=tuple(grid) if keep_results else ())


def stability_map(model, x: MapAxis, y: MapAxis, method: str = "floquet", *, executor=None,
                  max_in_flight: Optional[int] = None, progress: Optional[Callable] = None,
                  should_stop: Optional[Callable] = None, on_point: Optional[Callable] = None,
                  max_points: int = MAX_MAP_POINTS, max_harmonic: Optional[int] = 0,
                  keep_results: bool = False, partial: Optional[Callable] = None, **options) -> StabilityMap:
    """Stability map of ``model`` over ``x`` and ``y`` (module docstring).

    Parameters
    ----------
    model
        A model of :mod:`engine.models` (``at(axis, value)``; picklable for an executor).
    x, y : MapAxis
        The axes; at most ``max_points`` grid points in all.
    method : str
        Method name of :data:`engine.methods.registry.METHODS`.
    executor, max_in_flight, progress, should_stop, on_point
        As :func:`engine.sweep.runner.sweep` (``on_point(index, result)`` with the row-major
        index ``iy * nx + ix``; ``should_stop()`` returning True raises ``SweepCancelled``).
    max_harmonic : int, optional
        Keep only ``|j| <= max_harmonic`` of the spectra (in the worker).
    keep_results : bool
        Keep the per-point results in the map.
    partial : callable, optional
        ``partial(rows)`` after every completed row but the last, ``rows()`` the map of the rows so
        far (tracked only when called: a page filling in row by row).
    options
        Passed to the method.
    """
    plan = map_plan(model, x, y, method, options, max_points, max_harmonic)
    nx = plan.x.values.size
    done = []

    def collect(index, result):
        done.append(result)
        if on_point is not None:
            on_point(index, result)
        rows = len(done) // nx
        if partial is not None and len(done) % nx == 0 and len(done) < len(plan.values):
            so_far = list(done)
            partial(lambda: tracked_map(so_far, method, plan.x, _first_rows(plan.y, rows)))

    # refused after its first point when the whole map would take more than the sweep budget
    results = budgeted_sweep(plan.point, plan.values, executor, max_in_flight, progress, should_stop,
                             on_point=collect)
    return tracked_map(results, method, plan.x, plan.y, keep_results)


def _first_rows(axis: MapAxis, rows: int) -> MapAxis:
    return MapAxis(axis.name, axis.values[:rows], axis.unit, axis.title)
