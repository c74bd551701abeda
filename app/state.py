"""State of one dashboard session: parameters, computations and their scheduling (no panel).

:class:`AppState` holds every user setting as a ``param`` parameter (units in the docs) and the
latest results. Changing a setting requests a new single-point analysis (fast: the mode table,
spectrum and animation) and, when the setting affects it, a new Campbell sweep (slow). Requests go
through a runner:

- :class:`SyncRunner` (default, used by the tests): runs the job immediately.
- :class:`ThreadRunner`: one worker thread per kind of job and session; a newer request
  supersedes an older one (queued jobs are skipped, a running sweep stops at its next point via
  ``should_stop``), results of superseded jobs are dropped, and the ``deliver`` callable given by
  the GUI hands results back to the session's event loop. Sweeps may use a shared process pool
  (``sweep_executor``) so that long sweeps of several sessions use all cores.

Results are cached server-wide (small LRU keyed by the settings), so a second session or a slider
moved back to a previous value is served without recomputation.
"""
from __future__ import annotations

import threading
import time
from collections import OrderedDict
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass, field
from typing import Callable, Optional

import numpy as np
import param

from engine.analysis import PERIODIC_METHODS, analyze
from engine.campbell import CampbellResult, SweepCancelled, campbell_sweep, track_modes
from engine.modal import ModalResult
from engine.validation import InputError

from .models import CONTROLS, MODEL_REGISTRY, RPM, ModelEntry

__all__ = ["AppState", "PointOutcome", "SweepOutcome", "SyncRunner", "ThreadRunner", "compute_point",
           "compute_sweep", "METHOD_TITLES", "clear_caches"]

METHOD_TITLES = {
    "floquet": "Floquet (monodromy matrix, exact)",
    "implicit-floquet": "Implicit Floquet (Arnoldi, exact)",
    "hill": "Hill (harmonic balance, exact)",
    "coleman": "Coleman (multi-blade, exact only if isotropic)",
}


def _error_text(exc: BaseException) -> str:
    if isinstance(exc, InputError):
        return f"Invalid input: {exc}"
    return f"Computation failed ({type(exc).__name__}): {exc}"


# --------------------------------------------------------------------------------------------------
# pure computations (module level: cacheable and picklable)
@dataclass(frozen=True)
class PointOutcome:
    """Single operating point: the result, its system and the isotropic reference (or None)."""

    result: Optional[ModalResult] = None
    system: object = None
    reference: Optional[ModalResult] = None
    error: str = ""
    seconds: float = 0.0


@dataclass(frozen=True)
class SweepOutcome:
    """Campbell sweep over rotor speed, with the isotropic reference sweep when anisotropic."""

    campbell: Optional[CampbellResult] = None
    reference: Optional[CampbellResult] = None
    error: str = ""
    cancelled: bool = False
    seconds: float = 0.0


class _LRU:
    """Thread-safe LRU cache shared by all sessions of the server (results are immutable)."""

    def __init__(self, size: int):
        self.size = size
        self._data: OrderedDict = OrderedDict()
        self._lock = threading.Lock()

    def get(self, key):
        with self._lock:
            if key in self._data:
                self._data.move_to_end(key)
                return self._data[key]
        return None

    def put(self, key, value):
        with self._lock:
            self._data[key] = value
            self._data.move_to_end(key)
            while len(self._data) > self.size:
                self._data.popitem(last=False)

    def clear(self):
        with self._lock:
            self._data.clear()


_POINT_CACHE = _LRU(256)
_SWEEP_CACHE = _LRU(32)


def clear_caches():
    """Forget cached results (benchmarks measure cold computations)."""
    _POINT_CACHE.clear()
    _SWEEP_CACHE.clear()


def _key(settings: dict) -> tuple:
    return tuple(sorted((k, float(v)) for k, v in settings.items()))


def compute_point(model: str, method: str, settings: dict, rotor_speed_rpm: float) -> PointOutcome:
    """Modal analysis at one operating point (and its isotropic reference). Never raises: errors
    come back as ``PointOutcome.error``."""
    key = (model, method, _key(settings), float(rotor_speed_rpm))
    cached = _POINT_CACHE.get(key)
    if cached is not None:
        return cached
    t0 = time.perf_counter()
    try:
        entry = MODEL_REGISTRY[model]
        omega = float(rotor_speed_rpm) * RPM
        system = entry.factory(settings)(omega)
        result = analyze(system, method=method)
        reference = None
        iso = entry.isotropic_settings(settings)
        if iso is not None:
            reference = analyze(entry.factory(iso)(omega), method=method)
        if not result.success:
            out = PointOutcome(result=result, system=system, reference=reference,
                               error=f"The {method} analysis did not succeed: {result.message}")
        else:
            out = PointOutcome(result=result, system=system, reference=reference)
    except Exception as exc:  # shown in the page; the app keeps working
        return PointOutcome(error=_error_text(exc), seconds=time.perf_counter() - t0)
    out = PointOutcome(out.result, out.system, out.reference, out.error, time.perf_counter() - t0)
    _POINT_CACHE.put(key, out)
    return out


def sweep_speeds(entry: ModelEntry, method: str, rpm_min: float, rpm_max: float, n_points: int) -> np.ndarray:
    """Rotor speeds of a sweep in rad/s (validated; the periodic methods need Omega > 0)."""
    if not (np.isfinite(rpm_min) and np.isfinite(rpm_max)) or rpm_max <= rpm_min:
        raise InputError(f"sweep range must have max > min, got {rpm_min:g} to {rpm_max:g} rpm")
    if n_points < 2:
        raise InputError(f"sweep points must be >= 2, got {n_points}")
    lo = float(rpm_min)
    floor = max(entry.min_rpm, 0.1 if method in PERIODIC_METHODS else 0.0)
    if lo < floor:
        lo = floor
    if rpm_max <= lo:
        raise InputError(f"sweep max must be > {lo:g} rpm for model {entry.name!r} with method {method!r}")
    return np.linspace(lo, float(rpm_max), int(n_points)) * RPM


def compute_sweep(model: str, method: str, settings: dict, rpm_min: float, rpm_max: float, n_points: int,
                  progress: Optional[Callable] = None, should_stop: Optional[Callable] = None,
                  executor=None) -> SweepOutcome:
    """Campbell sweep over rotor speed (plus the isotropic reference sweep when anisotropic).
    ``progress(fraction)`` in [0, 1]; ``should_stop()`` cancels. Never raises."""
    key = (model, method, _key(settings), float(rpm_min), float(rpm_max), int(n_points))
    cached = _SWEEP_CACHE.get(key)
    if cached is not None:
        if progress:
            progress(1.0)
        return cached
    t0 = time.perf_counter()
    try:
        entry = MODEL_REGISTRY[model]
        speeds = sweep_speeds(entry, method, rpm_min, rpm_max, n_points)
        iso = entry.isotropic_settings(settings)
        parts = 2 if iso is not None else 1

        def prog(offset):
            return (lambda done, total: progress((offset + done / total) / parts)) if progress else None

        campbell = campbell_sweep(entry.factory(settings), speeds, method, executor=executor,
                                  progress=prog(0), should_stop=should_stop)
        reference = None
        if iso is not None:
            reference = campbell_sweep(entry.factory(iso), speeds, method, executor=executor,
                                       progress=prog(1), should_stop=should_stop)
    except SweepCancelled:
        return SweepOutcome(cancelled=True, seconds=time.perf_counter() - t0)
    except Exception as exc:
        return SweepOutcome(error=_error_text(exc), seconds=time.perf_counter() - t0)
    out = SweepOutcome(campbell=campbell, reference=reference, seconds=time.perf_counter() - t0)
    _SWEEP_CACHE.put(key, out)
    return out


# --------------------------------------------------------------------------------------------------
# runners
class SyncRunner:
    """Runs every job at once in the caller's thread (tests, scripts)."""

    def submit(self, kind: str, job: Callable, on_done: Callable, on_progress: Optional[Callable] = None):
        on_done(job(lambda: False, on_progress or (lambda f: None)))

    def shutdown(self):
        pass


class ThreadRunner:
    """One worker thread per job kind; newer requests supersede older ones.

    ``deliver(callback)`` must run ``callback()`` on the session's event loop (the GUI passes a
    function scheduling it on the Bokeh document); results of superseded jobs are never delivered.
    """

    def __init__(self, deliver: Callable, progress_interval: float = 0.1):
        self.deliver = deliver
        self.progress_interval = progress_interval
        self._pools: dict = {}
        self._generation: dict = {}
        self._lock = threading.Lock()

    def _pool(self, kind):
        with self._lock:
            if kind not in self._pools:
                self._pools[kind] = ThreadPoolExecutor(max_workers=1, thread_name_prefix=f"app-{kind}")
            return self._pools[kind]

    def current(self, kind) -> int:
        return self._generation.get(kind, 0)

    def submit(self, kind: str, job: Callable, on_done: Callable, on_progress: Optional[Callable] = None):
        with self._lock:
            gen = self._generation.get(kind, 0) + 1
            self._generation[kind] = gen

        def superseded():
            return self._generation.get(kind) != gen

        last = [0.0]

        def progress(fraction):
            now = time.monotonic()
            if on_progress and not superseded() and (now - last[0] > self.progress_interval or fraction >= 1):
                last[0] = now
                self.deliver(lambda: None if superseded() else on_progress(fraction))

        def work():
            if superseded():
                return  # a newer request is queued behind us
            outcome = job(superseded, progress)
            if not superseded():
                self.deliver(lambda: None if superseded() else on_done(outcome))

        self._pool(kind).submit(work)

    def shutdown(self):
        with self._lock:
            for kind in self._generation:
                self._generation[kind] += 1  # running sweeps stop at their next point
            pools, self._pools = list(self._pools.values()), {}
        for p in pools:
            p.shutdown(wait=False, cancel_futures=True)


# --------------------------------------------------------------------------------------------------
def _control_param(c, **extra):
    if c.name == "gravity":
        return param.Boolean(default=bool(c.default), doc=f"{c.tooltip}", label=c.title, **extra)
    return param.Number(default=c.default, bounds=c.bounds, step=c.step, doc=c.tooltip, label=c.title, **extra)


class AppState(param.Parameterized):
    """Settings and results of one dashboard session (independent of any widget)."""

    model = param.Selector(default="flapwise", objects=list(MODEL_REGISTRY), label="Model",
                           doc="Structural/aeroelastic model to analyse.")
    method = param.Selector(default="floquet", objects=list(METHOD_TITLES), label="Method",
                            doc="Modal method: Floquet, implicit Floquet and Hill are exact for periodic "
                                "systems; Coleman is exact only for an isotropic rotor.")
    rotor_speed_rpm = _control_param(CONTROLS["rotor_speed_rpm"])
    pitch_deg = _control_param(CONTROLS["pitch_deg"])
    wind_speed = _control_param(CONTROLS["wind_speed"])
    shear_exponent = _control_param(CONTROLS["shear_exponent"])
    yaw_error_deg = _control_param(CONTROLS["yaw_error_deg"])
    gravity = _control_param(CONTROLS["gravity"])
    ice_mass = _control_param(CONTROLS["ice_mass"])
    stiffness_factor_1 = _control_param(CONTROLS["stiffness_factor_1"])
    stiffness_factor_2 = _control_param(CONTROLS["stiffness_factor_2"])
    stiffness_factor_3 = _control_param(CONTROLS["stiffness_factor_3"])

    sweep_min_rpm = param.Number(default=1.0, bounds=(0.0, 60.0), step=0.5, label="Sweep from (rpm)",
                                 doc="Lowest rotor speed of the Campbell sweep, rpm.")
    sweep_max_rpm = param.Number(default=30.0, bounds=(0.5, 60.0), step=0.5, label="Sweep to (rpm)",
                                 doc="Highest rotor speed of the Campbell sweep, rpm.")
    sweep_points = param.Integer(default=25, bounds=(3, 80), label="Sweep points",
                                 doc="Number of rotor speeds in the Campbell sweep.")

    damping_measure = param.Selector(default="damping ratio", objects=["damping ratio", "log decrement"],
                                     label="Damping measure",
                                     doc="Damping ratio zeta = -sigma/|lambda| (%) or logarithmic "
                                         "decrement delta = -2 pi sigma/omega.")
    spectrum_coordinates = param.Selector(default="multi-blade", objects=["multi-blade", "physical"],
                                          label="Spectrum coordinates",
                                          doc="Harmonics of the mode shape in multi-blade (inertial-frame) or "
                                              "physical (rotating blade) coordinates.")
    spectrum_axis = param.Selector(default="response frequency", objects=["response frequency", "harmonic j"],
                                   label="Spectrum axis",
                                   doc="Plot harmonics against their response frequency (omega_k + j Omega)/2 pi "
                                       "in Hz, or against the harmonic index j.")
    max_harmonic = param.Integer(default=6, bounds=(1, 20), label="Largest |j|",
                                 doc="Largest harmonic index shown in the spectrum.")
    show_reference = param.Boolean(default=True, label="Show isotropic reference",
                                   doc="Overlay the isotropic rotor (anisotropy removed) on the Campbell and "
                                       "damping plots.")
    selected_mode = param.String(default="", label="Selected mode", doc="Label of the selected mode.")

    # ---- results (not user settings) ------------------------------------------------------------
    point = param.Parameter(default=None, precedence=-1, doc="PointOutcome of the operating point.")
    sweep = param.Parameter(default=None, precedence=-1, doc="SweepOutcome of the Campbell sweep.")
    point_error = param.String(default="", precedence=-1)
    sweep_error = param.String(default="", precedence=-1)
    sweep_progress = param.Number(default=0.0, bounds=(0.0, 1.0), precedence=-1)
    sweep_running = param.Boolean(default=False, precedence=-1)
    sweep_seconds = param.Number(default=0.0, precedence=-1)
    point_seconds = param.Number(default=0.0, precedence=-1)

    #: params that are user settings (shareable in the URL)
    SETTINGS = ("model", "method", *CONTROLS, "sweep_min_rpm", "sweep_max_rpm", "sweep_points",
                "damping_measure", "spectrum_coordinates", "spectrum_axis", "max_harmonic", "show_reference",
                "selected_mode")
    _SWEEP_INPUTS = ("model", "method", *[c for c in CONTROLS if c != "rotor_speed_rpm"], "sweep_min_rpm",
                     "sweep_max_rpm", "sweep_points")
    _POINT_INPUTS = ("model", "method", *CONTROLS)

    def __init__(self, runner=None, sweep_executor=None, autorun: bool = True, **params):
        self.runner = runner or SyncRunner()
        self.sweep_executor = sweep_executor
        super().__init__(**params)
        self.param.watch(self._on_point_input, list(self._POINT_INPUTS))
        self.param.watch(self._on_sweep_input, list(self._SWEEP_INPUTS))
        if autorun:
            self.request_point()
            self.request_sweep()

    # ---- derived ---------------------------------------------------------------------------------
    @property
    def entry(self) -> ModelEntry:
        return MODEL_REGISTRY[self.model]

    @property
    def settings(self) -> dict:
        """Values of the controls the current model uses (rotor speed excluded), as floats."""
        return {c: float(getattr(self, c)) for c in self.entry.controls if c != "rotor_speed_rpm"}

    @property
    def result(self) -> Optional[ModalResult]:
        return self.point.result if self.point is not None else None

    @property
    def reference(self) -> Optional[ModalResult]:
        return self.point.reference if self.point is not None else None

    @property
    def campbell(self) -> Optional[CampbellResult]:
        return self.sweep.campbell if self.sweep is not None else None

    @property
    def campbell_reference(self) -> Optional[CampbellResult]:
        return self.sweep.reference if self.sweep is not None else None

    @property
    def mode_labels(self) -> list:
        return [m.label for m in self.result.modes] if self.result is not None else []

    @property
    def selected_index(self) -> Optional[int]:
        """Index of the selected mode in ``result.modes`` (None without a result)."""
        labels = self.mode_labels
        if not labels:
            return None
        return labels.index(self.selected_mode) if self.selected_mode in labels else 0

    @property
    def approximation_note(self) -> str:
        """Non-empty when the result is only an approximation (Coleman on an anisotropic rotor)."""
        r = self.result
        if r is None or r.exact:
            return ""
        return ("Coleman is only an approximation here: the rotor is anisotropic, so the multi-blade "
                "system matrix still varies with azimuth and Coleman uses its azimuth average. "
                "Use Floquet, implicit Floquet or Hill for exact results. (" + r.message + ")")

    def reference_matches(self) -> dict:
        """Mode index -> index of the matching isotropic-reference mode (MAC tracking)."""
        r, ref = self.result, self.reference
        if r is None or ref is None:
            return {}
        tracks, _ = track_modes([ref, r])
        return {t[1]: t[0] for t in tracks if t[0] >= 0 and t[1] >= 0}

    # ---- requests --------------------------------------------------------------------------------
    def _on_point_input(self, *events):
        self.request_point()

    def _on_sweep_input(self, *events):
        self.request_sweep()

    def request_point(self):
        model, method, settings, rpm = self.model, self.method, self.settings, float(self.rotor_speed_rpm)
        self.runner.submit("point", lambda stop, progress: compute_point(model, method, settings, rpm),
                           self._apply_point)

    def request_sweep(self):
        args = (self.model, self.method, self.settings, float(self.sweep_min_rpm), float(self.sweep_max_rpm),
                int(self.sweep_points))
        executor = self.sweep_executor
        self.sweep_running = True
        self.sweep_progress = 0.0

        def job(stop, progress):
            return compute_sweep(*args, progress=progress, should_stop=stop, executor=executor)

        self.runner.submit("sweep", job, self._apply_sweep, self._apply_progress)

    def _apply_point(self, outcome: PointOutcome):
        labels_before = self.selected_mode
        prev_freq = None
        if self.result is not None and self.selected_index is not None:
            prev_freq = self.result.modes[self.selected_index].frequency_hz
        new_sel = labels_before
        if outcome.result is not None and outcome.result.modes:
            labels = [m.label for m in outcome.result.modes]
            if labels_before not in labels:
                if prev_freq is not None:
                    new_sel = labels[int(np.argmin([abs(m.frequency_hz - prev_freq) for m in outcome.result.modes]))]
                else:
                    new_sel = labels[0]
        with param.parameterized.batch_call_watchers(self):
            self.point_error = outcome.error
            self.point_seconds = outcome.seconds
            if outcome.result is not None:
                self.point = outcome
            self.selected_mode = new_sel

    def _apply_progress(self, fraction: float):
        self.sweep_progress = float(min(max(fraction, 0.0), 1.0))

    def _apply_sweep(self, outcome: SweepOutcome):
        if outcome.cancelled:
            return
        with param.parameterized.batch_call_watchers(self):
            self.sweep_error = outcome.error
            self.sweep_seconds = outcome.seconds
            if outcome.campbell is not None:
                self.sweep = outcome
            self.sweep_progress = 1.0
            self.sweep_running = False

    def select_mode(self, index: int):
        """Select mode ``index`` of the current result."""
        labels = self.mode_labels
        if 0 <= index < len(labels):
            self.selected_mode = labels[index]

    def select_track(self, track: int):
        """Select the current mode matching Campbell track ``track`` (same label, else nearest
        frequency at the nearest sweep point)."""
        cr = self.campbell
        if cr is None or self.result is None or not (0 <= track < len(cr.labels)):
            return
        label = cr.labels[track]
        labels = self.mode_labels
        if labels.count(label) == 1:
            self.selected_mode = label
            return
        s = int(np.argmin(np.abs(cr.rotor_speeds - self.result.rotor_speed)))
        f = cr.frequency_hz[track, s]
        if np.isfinite(f):
            self.select_mode(int(np.argmin([abs(m.frequency_hz - f) for m in self.result.modes])))

    def shutdown(self):
        self.runner.shutdown()
