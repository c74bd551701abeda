"""Campbell sweeps over rotor speed (or any operating parameter) with mode tracking.

Modes are tracked from one operating point to the next by mode-shape similarity: the modal
assurance criterion

.. math:: \\mathrm{MAC}(a, b) = \\frac{|a^H b|^2}{(a^H a)(b^H b)}

of the identified mean (j = 0) mode shapes in inertial and multi-blade position coordinates,
with an optimal one-to-one assignment (Hungarian algorithm, scipy.optimize.linear_sum_assignment),
so crossing and veering modes keep their identity instead of being re-sorted by frequency.

Sweeps accept any ``concurrent.futures``-style executor (``submit(fn, *args) -> future`` with
``future.result()``), e.g. a ``ProcessPoolExecutor`` or a Dask ``distributed.Client``.
"""
from __future__ import annotations

from collections import Counter
from dataclasses import dataclass, field
from typing import Callable, Optional, Sequence

import numpy as np
from scipy.optimize import linear_sum_assignment

from engine.methods.registry import analyze
from engine.modal.results import ModalResult, damping_ratio, log_decrement
from engine.core.validation import check_finite, require

__all__ = ["CampbellResult", "campbell_sweep", "tracked_campbell", "track_modes", "mac_matrix", "SweepCancelled"]


class SweepCancelled(RuntimeError):
    """Raised when ``should_stop()`` asks a running sweep to stop (superseded request)."""


def mac_matrix(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """MAC between the rows of ``a`` (n_a, N) and ``b`` (n_b, N): shape (n_a, n_b), values in [0, 1]."""
    num = np.abs(np.conj(a) @ b.T) ** 2
    den = np.outer(np.sum(np.abs(a) ** 2, axis=1), np.sum(np.abs(b) ** 2, axis=1))
    return num / np.maximum(den, 1e-300)


def _tracking_vectors(result: ModalResult) -> np.ndarray:
    """Mean multi-blade position shapes of every mode, (n_modes, n_positions)."""
    idx = result.position_indices
    if not len(result.modes):
        return np.zeros((0, len(idx)), dtype=complex)
    return np.array([m.mean_shape(multiblade=True)[idx] for m in result.modes])


def track_modes(results: Sequence[ModalResult], frequency_weight: float = 0.05):
    """Assign the modes of successive results to tracks by MAC.

    Returns ``(tracks, mac)``: ``tracks`` is a list of lists, ``tracks[t][s]`` the index of the mode
    of result ``s`` on track ``t`` (or -1); ``mac[t][s]`` the MAC with the previous point.
    The cost of an assignment is ``1 - MAC`` plus ``frequency_weight`` times the relative
    frequency change, which only breaks near-ties (e.g. degenerate modes at standstill).
    """
    n_points = len(results)
    tracks = []
    macs = []
    prev_vec = None
    prev_freq = None
    for s, res in enumerate(results):
        vec = _tracking_vectors(res)
        freq = res.frequencies_hz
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
            rows, cols = linear_sum_assignment(cost)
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
        prev_vec, prev_freq = vec, freq
    return tracks, macs


@dataclass(frozen=True)
class CampbellResult:
    """Tracked modal results over a sweep.

    Attributes
    ----------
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

    @property
    def frequency_hz(self) -> np.ndarray:
        return self.eigenvalues.imag / (2 * np.pi)

    @property
    def sigma(self) -> np.ndarray:
        return self.eigenvalues.real

    @property
    def damping_ratio(self) -> np.ndarray:
        """-sigma / |lambda| per track and point (nan where a track has no mode)."""
        return damping_ratio(self.eigenvalues)

    @property
    def log_decrement(self) -> np.ndarray:
        """-2 pi sigma / |omega| per track and point (nan where a track has no mode)."""
        return log_decrement(self.eigenvalues)


def _analyze_point(system_factory: Callable, value: float, method: str, options: dict) -> ModalResult:
    """One sweep point (module level so executors can pickle it)."""
    return analyze(system_factory(value), method=method, **options)


def campbell_sweep(system_factory: Callable, values: Sequence[float], method: str = "floquet", *,
                   parameter: str = "rotor_speed", executor=None, progress: Optional[Callable] = None,
                   should_stop: Optional[Callable] = None, **options) -> CampbellResult:
    """Modal analysis at every value of a sweep, with mode tracking.

    Parameters
    ----------
    system_factory : callable
        ``value -> PeriodicSystem``; picklable when an executor is used (a model's bound
        ``system`` method, e.g. ``FlapwiseModel().system``, is).
    values : sequence of float
        Swept values (rotor speeds in rad/s by default).
    method : str
        Method name of :data:`engine.methods.registry.METHODS`.
    executor : optional
        ``concurrent.futures``-style executor (``submit``/``result``), e.g. a Dask Client.
    progress : callable, optional
        ``progress(done, total)`` after each point.
    should_stop : callable, optional
        Polled between points; returning True raises :class:`SweepCancelled`.
    options
        Passed to the method.
    """
    vals = np.array([check_finite(f"{parameter}[{i}]", v) for i, v in enumerate(values)], dtype=float)
    require(vals.size >= 1, "a sweep needs at least one value")
    total = vals.size
    results = []
    if executor is None:
        for i, v in enumerate(vals):
            if should_stop is not None and should_stop():
                raise SweepCancelled("sweep superseded")
            results.append(_analyze_point(system_factory, float(v), method, options))
            if progress:
                progress(i + 1, total)
    else:
        futures = [executor.submit(_analyze_point, system_factory, float(v), method, options) for v in vals]
        for i, f in enumerate(futures):
            if should_stop is not None and should_stop():
                for g in futures[i:]:
                    g.cancel()
                raise SweepCancelled("sweep superseded")
            results.append(f.result())
            if progress:
                progress(i + 1, total)
    return tracked_campbell(results, method, parameter, vals)


def tracked_campbell(results: Sequence[ModalResult], method: str, parameter: str, values,
                     keep_results: bool = True) -> CampbellResult:
    """Track the modes of per-point results (:func:`track_modes`) into a :class:`CampbellResult`;
    each track is labelled with its most frequent label. ``keep_results=False`` drops the
    per-point results (shapes, spectra) to keep the result small."""
    tracks, macs = track_modes(results)
    n_t, n_p = len(tracks), len(results)
    eig = np.full((n_t, n_p), np.nan + 1j * np.nan)
    labels = []
    for t, tr in enumerate(tracks):
        names = []
        for s, k in enumerate(tr):
            if k >= 0:
                eig[t, s] = results[s].modes[k].eigenvalue
                names.append(results[s].modes[k].label)
        labels.append(Counter(names).most_common(1)[0][0] if names else "")
    return CampbellResult(method=method, model=results[0].model if n_p else "", parameter=parameter,
                          values=np.asarray(values, dtype=float),
                          rotor_speeds=np.array([r.rotor_speed for r in results]), labels=labels,
                          eigenvalues=eig, mac=np.array(macs, dtype=float).reshape(n_t, n_p),
                          mode_index=np.array(tracks, dtype=int).reshape(n_t, n_p),
                          results=tuple(results) if keep_results else ())
