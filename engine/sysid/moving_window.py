"""Moving window analysis: modal estimates versus time along a free decay.

METHODS.md, "Partial Floquet analysis": the identification is repeated over windows of fixed length
sliding along the record, giving frequency, damping ratio and amplitude of every mode versus the
window start time; damping (or frequency) versus amplitude reveals nonlinearity (a linear system
gives constant estimates while the amplitude decays).

Mode association across windows: every mode of the first window (or of a given reference) starts a
track; in each following window the identified modes are assigned to the tracks by a minimum-cost
matching (:func:`scipy.optimize.linear_sum_assignment`) on the cost
``|f - f_track| / f_track + |zeta - zeta_track|``, with ``f_track, zeta_track`` the track's last
estimate; assignments with a relative frequency change above ``frequency_tolerance`` or a damping
ratio change above ``damping_tolerance`` are refused (the track gets NaN for that window, the mode
is left unassigned as spurious, e.g. a noise-fitting pole once the response has decayed into the
noise).
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Optional, Sequence

import numpy as np
from scipy.optimize import linear_sum_assignment

from engine.core.validation import check_positive, check_range, require
from engine.sysid.identify import IdentificationResult, identify
from engine.sysid.signals import SignalRecord
from engine.core.blas_threads import single_threaded_blas

__all__ = ["WindowEstimate", "ModeTrack", "MovingWindowResult", "moving_window_analysis",
           "associate_modes", "MAX_WINDOWS"]

#: largest number of windows of one moving-window analysis (one identification each)
MAX_WINDOWS = 5000


@dataclass(frozen=True)
class WindowEstimate:
    """Identification of one window.

    Attributes
    ----------
    start_time : float
        Time of the window's first sample, s.
    start_revolution : float
        Window start in rotor revolutions from the start of the record.
    result : IdentificationResult
        Modes (amplitudes at the window start), singular values, fit error.
    """

    start_time: float
    start_revolution: float
    result: IdentificationResult

    @property
    def modes(self) -> tuple:
        return self.result.modes


@dataclass(frozen=True)
class ModeTrack:
    """One mode followed across windows (NaN where it was not found).

    Attributes
    ----------
    frequency_hz, damping_ratio, sigma, amplitude : ndarray, shape (n_windows,)
        Estimates per window; amplitude is the overall mode amplitude at the window start
        (sqrt of the sum of squared signal amplitudes).
    amplitudes : dict
        Signal name -> amplitude per window, shape (n_windows,).
    """

    frequency_hz: np.ndarray
    damping_ratio: np.ndarray
    sigma: np.ndarray
    amplitude: np.ndarray
    amplitudes: dict

    @property
    def found(self) -> np.ndarray:
        return np.isfinite(self.frequency_hz)


@dataclass(frozen=True)
class MovingWindowResult:
    """Result of :func:`moving_window_analysis`.

    Attributes
    ----------
    windows : tuple of WindowEstimate
        In time order.
    tracks : tuple of ModeTrack
        Associated modes, sorted by the frequency of their first estimate.
    window_revolutions, step_revolutions : float
    method : str
    rank : int
    """

    windows: tuple
    tracks: tuple
    window_revolutions: float
    step_revolutions: float
    method: str
    rank: int

    @property
    def start_revolutions(self) -> np.ndarray:
        return np.array([w.start_revolution for w in self.windows])

    @property
    def start_times(self) -> np.ndarray:
        return np.array([w.start_time for w in self.windows])

    def to_dict(self) -> list:
        """JSON-ready list of windows ``{"start_rev", "modes"}`` in time order (CLI contract)."""
        return [{"start_rev": float(w.start_revolution), "start_time": float(w.start_time),
                 "fit_error": float(w.result.fit_error),
                 "modes": [m.to_dict() for m in w.modes]} for w in self.windows]


def associate_modes(track_freq: np.ndarray, track_zeta: np.ndarray, freq: np.ndarray, zeta: np.ndarray,
                    frequency_tolerance: float, damping_tolerance: float = np.inf) -> np.ndarray:
    """Index of the assigned mode for every track (-1: none), by minimum-cost matching.

    Cost ``|f - f_t| / f_t + |zeta - zeta_t|``; pairs with ``|f - f_t| / f_t > frequency_tolerance``
    or ``|zeta - zeta_t| > damping_tolerance`` are excluded. Tracks with NaN estimates cannot be
    matched.
    """
    n_t, n_m = track_freq.size, freq.size
    out = -np.ones(n_t, dtype=int)
    if n_t == 0 or n_m == 0:
        return out
    ft = np.where(np.isfinite(track_freq), track_freq, np.nan)[:, None]
    rel = np.abs(freq[None, :] - ft) / np.maximum(np.abs(ft), 1e-300)
    cost = rel + np.abs(zeta[None, :] - track_zeta[:, None])
    dz = np.abs(zeta[None, :] - track_zeta[:, None])
    allowed = np.isfinite(rel) & (rel <= frequency_tolerance) & (dz <= damping_tolerance)
    big = 1e6
    cost = np.where(allowed, cost, big)
    rows, cols = linear_sum_assignment(cost)
    for r, c in zip(rows, cols):
        if allowed[r, c]:
            out[r] = c
    return out


@single_threaded_blas
def moving_window_analysis(record: SignalRecord, window_revolutions: float, *, method: str = "pfa-cpp",
                           rank: int = 8, step_revolutions: Optional[float] = None,
                           block_rows: Optional[int] = None,
                           reference_frequencies_hz: Optional[Sequence[float]] = None,
                           reference_damping_ratios: Optional[Sequence[float]] = None,
                           frequency_tolerance: float = 0.05,
                           damping_tolerance: float = 0.02) -> MovingWindowResult:
    """Identify modes in windows of ``window_revolutions`` sliding by ``step_revolutions``.

    Parameters
    ----------
    record : SignalRecord
        Free response.
    window_revolutions : float
        Window length in rotor revolutions (> 0; at most the record length).
    method, rank, block_rows :
        Passed to :func:`engine.sysid.identify.identify` for every window.
    step_revolutions : float, optional
        Shift between window starts (default a quarter of the window length).
    reference_frequencies_hz, reference_damping_ratios : sequence of float, optional
        Start values of the tracks (default: the modes of the first window).
    frequency_tolerance : float
        Largest relative frequency change between successive estimates of one track (0..1).
    damping_tolerance : float
        Largest change of the damping ratio between successive estimates of one track (> 0).
    """
    win = check_positive("window_revolutions", window_revolutions, "revolutions")
    step = win / 4 if step_revolutions is None else check_positive("step_revolutions", step_revolutions,
                                                                   "revolutions")
    check_range("frequency_tolerance", frequency_tolerance, 1e-6, 1.0)
    check_positive("damping_tolerance", damping_tolerance)
    spr = record.samples_per_revolution
    require(win * spr <= record.n_samples + 0.5,  # in floats first: 1e308 revolutions must not overflow int
            f"window_revolutions {win:g} is longer than the record ({record.duration_revolutions:.4g} revolutions)")
    n_win = int(round(win * spr))
    n_step = max(1, int(round(min(step * spr, record.n_samples))))
    starts = range(0, record.n_samples - n_win + 1, n_step)
    require(len(starts) <= MAX_WINDOWS,
            f"step_revolutions {step:g} gives {len(starts)} windows over the record, more than the limit of "
            f"{MAX_WINDOWS}; use a larger step")
    windows = []
    for i0 in starts:
        res = identify(record.slice(i0, i0 + n_win), method, rank, block_rows)
        windows.append(WindowEstimate(float(record.time[i0]), i0 / spr, res))
    tracks = _build_tracks(windows, reference_frequencies_hz, reference_damping_ratios, frequency_tolerance,
                           damping_tolerance)
    return MovingWindowResult(tuple(windows), tracks, win, n_step / spr, method, int(rank))


def _build_tracks(windows, ref_f, ref_z, tol, ztol) -> tuple:
    n_w = len(windows)
    first = windows[0].result
    if ref_f is None:
        ref_f = first.frequencies_hz
        ref_z = first.damping_ratios
    ref_f = np.asarray(ref_f, dtype=float)
    ref_z = np.zeros_like(ref_f) if ref_z is None else np.asarray(ref_z, dtype=float)
    require(ref_f.shape == ref_z.shape, "reference frequencies and damping ratios must have the same length")
    n_t = ref_f.size
    names = first.analysed.names
    f = np.full((n_t, n_w), np.nan); z = np.full((n_t, n_w), np.nan)
    s = np.full((n_t, n_w), np.nan); a = np.full((n_t, n_w), np.nan)
    amps = {n: np.full((n_t, n_w), np.nan) for n in names}
    last_f, last_z = ref_f.copy(), ref_z.copy()
    for w, est in enumerate(windows):
        modes = est.modes
        mf = np.array([m.frequency_hz for m in modes]); mz = np.array([m.damping_ratio for m in modes])
        assign = associate_modes(last_f, last_z, mf, mz, tol, ztol if w else np.inf)
        for t, k in enumerate(assign):
            if k < 0:
                continue
            m = modes[k]
            f[t, w], z[t, w], s[t, w], a[t, w] = m.frequency_hz, m.damping_ratio, m.sigma, m.amplitude
            for n in names:
                amps[n][t, w] = m.amplitudes[n]
            last_f[t], last_z[t] = m.frequency_hz, m.damping_ratio
    order = np.argsort(ref_f)
    return tuple(ModeTrack(f[t], z[t], s[t], a[t], {n: amps[n][t] for n in names}) for t in order)
