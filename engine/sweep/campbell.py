"""Campbell sweeps over rotor speed (or any operating parameter) with mode tracking.

Modes are tracked from one operating point to the next by mode-shape similarity: the modal
assurance criterion

.. math:: \\mathrm{MAC}(a, b) = \\frac{|a^H b|^2}{(a^H a)(b^H b)}

of the identified mean (j = 0) mode shapes in inertial and multi-blade position coordinates,
with an optimal one-to-one assignment (Hungarian algorithm, scipy.optimize.linear_sum_assignment),
so crossing and veering modes keep their identity instead of being re-sorted by frequency.

Sweeps run through :func:`engine.sweep.runner.sweep` (serial, a ``ProcessPoolExecutor`` or a Dask
``distributed.Client``; bounded work in flight, progress and cancellation).
"""
from __future__ import annotations

import concurrent.futures
from dataclasses import dataclass, field
from typing import Callable, Optional, Sequence

import numpy as np
from scipy.optimize import linear_sum_assignment

from engine.modal.labels import track_labels
from engine.modal.results import ModalResult, damping_ratio, log_decrement
from engine.core.validation import InputError, check_finite, require
from engine.sweep.points import ModelPoint, SystemPoint
from engine.sweep.runner import SweepCancelled, sweep

__all__ = ["CampbellResult", "campbell_sweep", "model_campbell", "budgeted_sweep", "MAX_SWEEP_SECONDS",
           "tracked_campbell", "track_modes", "ModeTracks", "mac_matrix", "tracking_vectors", "SweepCancelled"]

#: largest estimated computing time of one sweep, s of one core (engine.methods.cost)
MAX_SWEEP_SECONDS = 1800.0
#: share of a mode in the first-order states above which it is tracked as a lag mode
LAG_SHARE = 0.5
#: points submitted to an executor before the first one is back (its estimate may refuse the sweep):
#: the first point can cost several others (the turbine's lowest wind speed, the slowest rotor and
#: the first point of a fresh worker process: 1.0-1.6 s against 0.25-0.6 s for the next ones of
#: the CLI's 11-point sweep), so the second of two workers computes up to four points meanwhile
#: (with three it waited 0.4-0.9 s for the first)
FIRST_IN_FLIGHT = 5


def mac_matrix(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """MAC between the rows of ``a`` (n_a, N) and ``b`` (n_b, N): shape (n_a, n_b), values in [0, 1]."""
    num = np.abs(np.conj(a) @ b.T) ** 2
    den = np.outer(np.sum(np.abs(a) ** 2, axis=1), np.sum(np.abs(b) ** 2, axis=1))
    return num / np.maximum(den, 1e-300)


def tracking_vectors(result: ModalResult) -> np.ndarray:
    """Mean multi-blade position shapes of every mode, (n_modes, n_positions): the vectors whose
    MAC the mode tracking compares (Campbell sweeps and stability maps)."""
    idx = result.position_indices
    if not len(result.modes):
        return np.zeros((0, len(idx)), dtype=complex)
    return np.array([m.mean_shape(multiblade=True)[idx] for m in result.modes])


@dataclass(frozen=True)
class ModeTracks:
    """Result of :func:`track_modes`: ``tracks[t][s]`` is the index of the mode of result ``s`` on
    track ``t`` (or -1); ``mac[t][s]`` its MAC with the previous point (nan at a track's start)."""

    tracks: list
    mac: list


def track_modes(results: Sequence[ModalResult], frequency_weight: float = 0.05) -> ModeTracks:
    """Assign the modes of successive results to tracks by MAC (:class:`ModeTracks`).

    The cost of an assignment is ``1 - MAC`` plus ``frequency_weight`` times the relative
    frequency change, which only breaks near-ties (e.g. degenerate modes at standstill). Modes
    are assigned within their class: lag modes (mostly in the first-order states,
    ``Mode.first_order_share > 1/2``, e.g. the turbine's heavily damped aerodynamic lag modes,
    how many of which come out oscillating depends on round-off) and the others, so the
    tracks of the structural modes do not depend on the lag modes.
    """
    n_points = len(results)
    tracks = []
    macs = []
    prev_vec = None
    prev_freq = None
    prev_lag = None
    for s, res in enumerate(results):
        vec = tracking_vectors(res)
        freq = res.frequencies_hz
        lag = np.array([m.first_order_share > LAG_SHARE for m in res.modes], dtype=bool)
        if s == 0 or len(prev_vec) == 0:
            start = len(tracks)
            for i in range(len(res.modes)):
                tracks.append([-1] * n_points)
                macs.append([np.nan] * n_points)
                tracks[start + i][s] = i
        else:
            mac = mac_matrix(prev_vec, vec)
            scale = np.maximum(np.abs(prev_freq)[:, None], 1e-12)
            cost = (1 - mac) + frequency_weight * np.abs(prev_freq[:, None] - freq[None, :]) / scale
            rows, cols = _assign_by_class(cost, prev_lag, lag)
            # the track of each previous mode
            prev_track = {tracks[t][s - 1]: t for t in range(len(tracks)) if tracks[t][s - 1] >= 0}
            assigned = set()
            for r, c in zip(rows, cols):
                t = prev_track[r]
                tracks[t][s] = int(c)
                macs[t][s] = float(mac[r, c])
                assigned.add(int(c))
            for c in range(len(res.modes)):
                if c not in assigned:  # a mode that appears: new track
                    tracks.append([-1] * n_points)
                    macs.append([np.nan] * n_points)
                    tracks[-1][s] = c
        prev_vec, prev_freq, prev_lag = vec, freq, lag
    return ModeTracks(tracks=tracks, mac=macs)


def _assign_by_class(cost: np.ndarray, prev_lag: np.ndarray, lag: np.ndarray):
    """Optimal one-to-one assignment (rows, cols) of ``cost`` within each class (lag or not)."""
    rows, cols = [], []
    for cls in (False, True):
        r_idx, c_idx = np.flatnonzero(prev_lag == cls), np.flatnonzero(lag == cls)
        if r_idx.size and c_idx.size:
            r, c = linear_sum_assignment(cost[np.ix_(r_idx, c_idx)])
            rows.extend(r_idx[r])
            cols.extend(c_idx[c])
    return np.array(rows, dtype=int), np.array(cols, dtype=int)


class TrackedExponents:
    """Frequency and damping of tracked exponents ``self.eigenvalues`` (per track and point, nan
    where a track has no mode): shared by Campbell diagrams and stability maps."""

    @property
    def frequency_hz(self) -> np.ndarray:
        """omega / (2 pi) per track and point, Hz."""
        return self.eigenvalues.imag / (2 * np.pi)

    @property
    def sigma(self) -> np.ndarray:
        """Real part of the exponent per track and point, 1/s (negative: damped)."""
        return self.eigenvalues.real

    @property
    def damping_ratio(self) -> np.ndarray:
        """-sigma / |lambda| per track and point."""
        return damping_ratio(self.eigenvalues)

    @property
    def log_decrement(self) -> np.ndarray:
        """-2 pi sigma / |omega| per track and point."""
        return log_decrement(self.eigenvalues)


@dataclass(frozen=True)
class CampbellResult(TrackedExponents):
    """Tracked modal results over a sweep.

    Attributes
    ----------
    method : str
        Method name of the registry used at every point.
    model : str
        Name of the analysed system (``PeriodicSystem.name`` of the first point).
    parameter : str
        Name of the swept quantity (``rotor_speed`` in rad/s, or e.g. ``wind_speed`` in m/s).
    values : ndarray (S,)
        Swept values.
    rotor_speeds : ndarray (S,)
        Rotor speed of each point, rad/s.
    labels : list of str
        One label per tracked mode (its most frequent label along the track).
    eigenvalues : ndarray (M, S) complex
        Identified exponent of each track at each point (nan where the track has no mode).
    mac : ndarray (M, S)
        MAC of each tracked mode with its predecessor (nan at the start of a track).
    mode_index : ndarray of int (M, S)
        Index of the track's mode in ``results[s].modes`` (-1 where the track has no mode).
    results : tuple of ModalResult
        Full results per point (shapes, spectra).
    """

    method: str
    model: str
    parameter: str
    values: np.ndarray
    rotor_speeds: np.ndarray
    labels: list
    eigenvalues: np.ndarray
    mac: np.ndarray
    mode_index: np.ndarray
    results: tuple = field(default=(), repr=False)



def campbell_sweep(system_factory: Callable, values: Sequence[float], method: str = "floquet", *,
                   parameter: str = "rotor_speed", executor=None, max_in_flight: Optional[int] = None,
                   progress: Optional[Callable] = None, should_stop: Optional[Callable] = None,
                   max_harmonic: Optional[int] = None, keep_results: bool = True, **options) -> CampbellResult:
    """Modal analysis at every value of a sweep (:func:`engine.sweep.runner.sweep` of a
    :class:`~engine.sweep.points.SystemPoint`), with mode tracking.

    Parameters
    ----------
    system_factory : callable
        ``value -> PeriodicSystem``; picklable when an executor is used (a model's bound
        ``system`` method, e.g. ``FlapwiseModel().system``, is).
    values : sequence of float
        Swept values (rotor speeds in rad/s by default).
    method : str
        Method name of :data:`engine.methods.registry.METHODS`.
    executor, max_in_flight, progress, should_stop
        As :func:`engine.sweep.runner.sweep` (``should_stop()`` returning True raises
        :class:`SweepCancelled`).
    max_harmonic : int, optional
        Keep only ``|j| <= max_harmonic`` of the spectra (in the worker).
    keep_results : bool
        Keep the per-point results in the CampbellResult.
    options
        Passed to the method.
    """
    vals = _checked_values(values, parameter)
    point = SystemPoint(system_factory, method, dict(options), max_harmonic)
    results = budgeted_sweep(point, [float(v) for v in vals], executor, max_in_flight, progress, should_stop)
    return tracked_campbell(results, method, parameter, vals, keep_results=keep_results)


def model_campbell(model, values: Sequence[float], axis: Optional[str] = None, method: str = "floquet", *,
                   executor=None, max_in_flight: Optional[int] = None, progress: Optional[Callable] = None,
                   should_stop: Optional[Callable] = None, max_harmonic: Optional[int] = 0,
                   keep_results: bool = False, **options) -> CampbellResult:
    """Campbell sweep of a model along ``axis`` (default: the model's first ``SWEEP_AXES``; rotor
    speed in rad/s, else the parameter's unit) with :class:`~engine.sweep.points.ModelPoint`:
    every point is the model's own analysis at ``model.at(axis, value)``, its spectra cut to
    ``|j| <= max_harmonic`` in the worker (default 0: the mean shapes the tracking uses). On a
    local process pool the model's ``preload()`` (when it has one) runs first, in this process,
    so the forked workers share what every point loads (a turbine's deck, polars, mode basis)."""
    axis = axis or model.SWEEP_AXES[0].name
    vals = _checked_values(values, axis)
    point = ModelPoint(model, axis, method, dict(options), max_harmonic)
    if isinstance(executor, concurrent.futures.ProcessPoolExecutor) and callable(getattr(model, "preload", None)):
        model.preload()  # before the workers start: forked workers inherit the model's shared data
    results = budgeted_sweep(point, [float(v) for v in vals], executor, max_in_flight, progress, should_stop)
    return tracked_campbell(results, method, axis, vals, keep_results=keep_results)


def budgeted_sweep(point, values, executor=None, max_in_flight=None, progress=None, should_stop=None,
                   max_seconds: Optional[float] = None, on_point=None) -> list:
    """:func:`engine.sweep.runner.sweep` of modal analyses, refused after its first point when the
    whole sweep is estimated (:func:`engine.methods.cost.estimated_seconds` of the first point
    times the number of points) to take more than ``max_seconds`` (default
    :data:`MAX_SWEEP_SECONDS`) of one core. Serially, the first point is computed before the others;
    on an executor it runs there too, with at most :data:`FIRST_IN_FLIGHT` points submitted until it
    is back (so the workers start at once, and a refused sweep has spent at most that many points);
    progress counts all of them and ``on_point(index, result)`` sees all of them."""
    values = list(values)
    if not values:
        return []
    limit = MAX_SWEEP_SECONDS if max_seconds is None else float(max_seconds)

    def check(index, result):
        if index == 0:
            _check_budget(result, len(values), limit)
        if on_point is not None:
            on_point(index, result)

    if executor is not None:
        return sweep(point, values, executor, max_in_flight, progress, should_stop, check,
                     first_in_flight=FIRST_IN_FLIGHT)
    if should_stop is not None and should_stop():
        raise SweepCancelled("sweep superseded")
    first = point(values[0])
    _check_budget(first, len(values), limit)
    if progress is not None:
        progress(1, len(values))
    if on_point is not None:
        on_point(0, first)
    counted = None if progress is None else (lambda done, n: progress(done + 1, n + 1))
    shifted = None if on_point is None else (lambda index, result: on_point(index + 1, result))
    return [first] + sweep(point, values[1:], executor, max_in_flight, counted, should_stop, shifted)


def _check_budget(first, n_points: int, limit: float):
    """InputError when ``n_points`` analyses like ``first`` are estimated above ``limit`` s."""
    from engine.methods.cost import estimated_seconds
    per_point = estimated_seconds(first)
    total = per_point * n_points
    if total > limit:
        raise InputError(f"the sweep of {n_points} points is estimated at {_duration(total)} of computing "
                         f"({_duration(per_point)} per point for {_size(first)}), more than the limit of "
                         f"{_duration(limit)}: use fewer points, fewer harmonics or steps, or another method")


def _duration(seconds: float) -> str:
    if seconds < 120:
        return f"{seconds:.3g} s"
    if seconds < 7200:
        return f"{seconds / 60:.3g} min"
    return f"{seconds / 3600:.3g} h"


def _size(result) -> str:
    n = len(result.states)
    diag = result.diagnostics
    if result.method == "hill" and getattr(diag, "hypermatrix_size", 0):
        return f"a Hill hypermatrix of size {diag.hypermatrix_size}"
    if getattr(diag, "n_steps", None):
        return f"{diag.n_steps} steps of a {n}-state system"
    return f"a {n}-state system"


def _checked_values(values, parameter: str) -> np.ndarray:
    vals = np.array([check_finite(f"{parameter}[{i}]", v) for i, v in enumerate(values)], dtype=float)
    require(vals.size >= 1, "a sweep needs at least one value")
    return vals


def tracked_campbell(results: Sequence[ModalResult], method: str, parameter: str, values,
                     keep_results: bool = True, *, model: Optional[str] = None,
                     label_fallback: Optional[Sequence[bool]] = None) -> CampbellResult:
    """Track the modes of per-point results (:func:`track_modes`) into a :class:`CampbellResult`;
    each track is labelled with its most frequent label, one label per track
    (:func:`engine.modal.labels.track_labels`). ``keep_results=False`` drops the
    per-point results (shapes, spectra) to keep the result small. ``model`` names the model
    (default: the first result's); ``label_fallback[p]`` true: point ``p``'s labels count only for
    a track that has no label at the other points (a parked rotor has no whirl names)."""
    tracking = track_modes(results)
    tracks, macs = tracking.tracks, tracking.mac
    n_t, n_p = len(tracks), len(results)
    fallback = list(label_fallback) if label_fallback is not None else [False] * n_p
    eig = np.full((n_t, n_p), np.nan + 1j * np.nan)
    per_track = []
    for t, tr in enumerate(tracks):
        names, spare = [], []
        for s, k in enumerate(tr):
            if k >= 0:
                eig[t, s] = results[s].modes[k].eigenvalue
                (spare if fallback[s] else names).append(results[s].modes[k].label)
        per_track.append(names or spare)
    labels = track_labels(per_track)
    if model is None:
        model = results[0].model if n_p else ""
    return CampbellResult(method=method, model=model, parameter=parameter,
                          values=np.asarray(values, dtype=float),
                          rotor_speeds=np.array([r.rotor_speed for r in results]), labels=labels,
                          eigenvalues=eig, mac=np.array(macs, dtype=float).reshape(n_t, n_p),
                          mode_index=np.array(tracks, dtype=int).reshape(n_t, n_p),
                          results=tuple(results) if keep_results else ())
