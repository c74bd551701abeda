"""State of one dashboard session: parameters, computations and their scheduling (no panel).

:class:`AppState` holds every user setting as a ``param`` parameter (units in the docs) and the
latest results. Changing a setting requests a new single-point analysis (the mode table,
spectrum and animation) and, when the setting affects it, a new Campbell sweep (slow). Requests go
through a runner:

- :class:`SyncRunner` (default, used by the tests): runs the job immediately.
- :class:`ThreadRunner`: worker threads per kind of job and session (two for single points, so a
  new request never waits behind a long superseded one; one for sweeps); a newer request
  supersedes an older one (queued jobs are skipped, a running sweep stops at its next point via
  ``should_stop``), results of superseded jobs are dropped, and the ``deliver`` callable given by
  the GUI hands results back to the session's event loop. Sweeps may use a process pool shared by
  all sessions (``sweep_executor``, :mod:`app.pool`), each sweep with at most ``sweep_in_flight``
  points submitted at a time so no session starves the others.

Results are cached server-wide (small LRU keyed by the settings and, for uploaded files, a digest
of their contents), so a second session or a slider moved back to a previous value is served
without recomputation.
"""
from __future__ import annotations

import math
import threading
import time
from collections import OrderedDict
from dataclasses import dataclass, field
from typing import Callable, Optional

import numpy as np
import param

from engine.sweep.campbell import CampbellResult, SweepCancelled, track_modes
from engine.modal.results import ModalResult
from engine.core.validation import InputError

from .models import AXIS_TITLES, CONTROLS, DEFAULT_MODEL, MODEL_REGISTRY, RPM, ModelEntry, SystemView
from .sweep import hide_modes, hide_tracks, run_sweep
from .runners import SyncRunner, ThreadRunner  # noqa: F401  (re-exported for the views and tests)

__all__ = ["AppState", "PointJob", "PointOutcome", "SweepOutcome", "SyncRunner", "ThreadRunner", "compute_point",
           "compute_sweep", "METHOD_TITLES", "clear_caches"]

METHOD_TITLES = {
    "floquet": "Floquet (monodromy matrix, exact)",
    "implicit-floquet": "Implicit Floquet (Arnoldi, exact)",
    "hill": "Hill (harmonic balance, exact)",
    "coleman": "Coleman (multi-blade, exact only if isotropic)",
    "mbc-average": "MBC average (OpenFAST's MBC3 averaged over azimuth, exact only if isotropic)",
}


def _error_text(exc: BaseException) -> str:
    if isinstance(exc, InputError):
        return f"Invalid input: {exc}"
    return f"Computation failed ({type(exc).__name__}): {exc}"


# --------------------------------------------------------------------------------------------------
# pure computations (module level: cacheable)
@dataclass(frozen=True)
class PointOutcome:
    """Single operating point: the result, its system's states (:class:`app.models.SystemView`), the
    isotropic reference (or None) and the model's ``details`` (e.g. the turbine's steady loads)."""

    result: Optional[ModalResult] = None
    system: object = None
    reference: Optional[ModalResult] = None
    error: str = ""
    seconds: float = 0.0
    details: dict = field(default_factory=dict)
    wind_speed: float = math.nan


@dataclass(frozen=True)
class SweepOutcome:
    """Campbell sweep, with the isotropic reference sweep when anisotropic. ``note`` explains a
    sweep that was not possible without being an error (one uploaded operating point)."""

    campbell: Optional[CampbellResult] = None
    reference: Optional[CampbellResult] = None
    error: str = ""
    cancelled: bool = False
    seconds: float = 0.0
    note: str = ""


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


# a compacted Floquet point of the turbine (with its reference) is about 2 MB: at most ~130 MB here
_POINT_CACHE = _LRU(64)
_SWEEP_CACHE = _LRU(32)


def clear_caches():
    """Forget cached results (benchmarks measure cold computations)."""
    _POINT_CACHE.clear()
    _SWEEP_CACHE.clear()


def _key(settings: dict) -> tuple:
    return tuple(sorted((k, float(v)) for k, v in settings.items()))


def _source_key(source) -> str:
    return getattr(source, "key", "") if source is not None else ""


def compute_point(model: str, method: str, settings: dict, rotor_speed_rpm: float, source=None,
                  with_reference: bool = True) -> PointOutcome:
    """Modal analysis at one operating point (and its isotropic reference, itself cached). Never
    raises: errors come back as ``PointOutcome.error``."""
    key = (model, method, _key(settings), float(rotor_speed_rpm), _source_key(source), with_reference)
    cached = _POINT_CACHE.get(key)
    if cached is not None:
        return cached
    t0 = time.perf_counter()
    try:
        entry = MODEL_REGISTRY[model]
        data = entry.analyze_point(settings, float(rotor_speed_rpm), method, source)
        reference = None
        iso = entry.isotropic_settings(settings) if with_reference else None
        if iso is not None:
            ref = compute_point(model, method, iso, rotor_speed_rpm, source, with_reference=False)
            if ref.error:
                raise RuntimeError(f"isotropic reference: {ref.error}")
            reference = ref.result
        result = data.result
        error = "" if result.success else f"The {method} analysis did not succeed: {result.message}"
    except Exception as exc:  # shown in the page; the app keeps working
        return PointOutcome(error=_error_text(exc), seconds=time.perf_counter() - t0)
    out = PointOutcome(result=result, system=SystemView.of(data.system), reference=reference, error=error,
                       seconds=time.perf_counter() - t0, details=dict(data.details),
                       wind_speed=float(getattr(data, "wind_speed", math.nan)))
    _POINT_CACHE.put(key, out)
    return out


@dataclass(frozen=True)
class PointJob:
    """A single-point request as a picklable job (it may run in a worker process):
    ``job(should_stop, progress)`` computes it; ``cached()`` and ``store(outcome)`` use the result
    cache of the process calling them (the server's, asked before a worker is)."""

    model: str
    method: str
    settings: dict
    rotor_speed_rpm: float
    source: object = None

    def __call__(self, should_stop=None, progress=None) -> PointOutcome:
        return compute_point(self.model, self.method, self.settings, self.rotor_speed_rpm, self.source)

    def _cache_key(self) -> tuple:
        return (self.model, self.method, _key(self.settings), float(self.rotor_speed_rpm), _source_key(self.source),
                True)

    def cached(self) -> Optional[PointOutcome]:
        return _POINT_CACHE.get(self._cache_key())

    def store(self, outcome: PointOutcome):
        if outcome.result is not None:
            _POINT_CACHE.put(self._cache_key(), outcome)

    def failed(self, message: str) -> PointOutcome:
        return PointOutcome(error=f"Computation failed: {message}")


def compute_sweep(model: str, method: str, settings: dict, lo: float, hi: float, n_points: int,
                  progress: Optional[Callable] = None, should_stop: Optional[Callable] = None,
                  executor=None, axis: Optional[str] = None, source=None, max_in_flight: int = 2,
                  with_reference: bool = True) -> SweepOutcome:
    """Campbell sweep along ``axis`` (the model's default axis if None; ``lo``/``hi`` in rpm or m/s)
    plus the isotropic reference sweep when anisotropic (itself cached, so switching an anisotropy
    on reuses the isotropic sweep). ``progress(fraction)`` in [0, 1]; ``should_stop()`` cancels.
    Never raises."""
    entry = MODEL_REGISTRY.get(model)
    axis = axis or (entry.sweep_axes[0] if entry else "rotor_speed")
    inputs = entry.inputs_of_sweep(settings, axis) if entry else settings
    key = (model, method, axis, _key(inputs), float(lo), float(hi), int(n_points), _source_key(source),
           with_reference)
    cached = _SWEEP_CACHE.get(key)
    if cached is not None:
        if progress:
            progress(1.0)
        return cached
    t0 = time.perf_counter()
    try:
        if entry is None:
            raise InputError(f"unknown model {model!r}; known: {', '.join(MODEL_REGISTRY)}")
        try:
            plan = entry.plan_sweep(settings, axis, lo, hi, n_points, method, source)
        except InputError as exc:
            from .model_openfast import SINGLE_SET_NOTE
            if str(exc) == SINGLE_SET_NOTE:
                return SweepOutcome(note=SINGLE_SET_NOTE, seconds=time.perf_counter() - t0)
            raise
        iso = entry.isotropic_settings(settings) if with_reference else None
        parts = 2 if iso is not None else 1

        def prog(offset):
            if not progress:
                return None
            return lambda done, total: progress((offset + (done / total if total else 1.0)) / parts)

        campbell = run_sweep(plan, method, executor, max_in_flight, prog(0), should_stop)
        reference = None
        if iso is not None:
            ref_progress = prog(1)
            ref = compute_sweep(model, method, iso, lo, hi, n_points,
                                progress=(lambda f: ref_progress(f, 1.0)) if ref_progress else None,
                                should_stop=should_stop, executor=executor, axis=axis, source=source,
                                max_in_flight=max_in_flight, with_reference=False)
            if ref.cancelled:
                raise SweepCancelled("sweep superseded")
            if ref.error:
                raise RuntimeError(f"isotropic reference: {ref.error}")
            reference = ref.campbell
    except SweepCancelled:
        return SweepOutcome(cancelled=True, seconds=time.perf_counter() - t0)
    except Exception as exc:
        return SweepOutcome(error=_error_text(exc), seconds=time.perf_counter() - t0)
    out = SweepOutcome(campbell=campbell, reference=reference, seconds=time.perf_counter() - t0)
    _SWEEP_CACHE.put(key, out)
    return out


# --------------------------------------------------------------------------------------------------
# runners
# --------------------------------------------------------------------------------------------------
def _control_param(c, **extra):
    if c.kind == "bool":
        return param.Boolean(default=bool(c.default), doc=f"{c.tooltip}", label=c.title, **extra)
    return param.Number(default=c.default, bounds=c.bounds, step=c.step, doc=c.tooltip, label=c.title, **extra)


def _scheduled(wind_speed: float):
    """(rpm, pitch in deg) of the turbine's operating schedule, or None outside the schedule."""
    try:
        from engine.models.turbine.model import default_schedule
        op = default_schedule().at(float(wind_speed))
    except (ImportError, InputError):
        return None
    return op.rpm, op.pitch_deg


class AppState(param.Parameterized):
    """Settings and results of one dashboard session (independent of any widget)."""

    model = param.Selector(default=DEFAULT_MODEL, objects=list(MODEL_REGISTRY), label="Model",
                           doc="Structural/aeroelastic model to analyse.")
    method = param.Selector(default=MODEL_REGISTRY[DEFAULT_MODEL].default_method, objects=list(METHOD_TITLES),
                            label="Method",
                            doc="Modal method: Floquet, implicit Floquet and Hill are exact for periodic "
                                "systems; Coleman (and OpenFAST's MBC average) only for an isotropic rotor.")
    rotor_speed_rpm = _control_param(CONTROLS["rotor_speed_rpm"])
    wind_speed = _control_param(CONTROLS["wind_speed"])
    use_schedule = _control_param(CONTROLS["use_schedule"])
    pitch_deg = _control_param(CONTROLS["pitch_deg"])
    aero = _control_param(CONTROLS["aero"])
    shear_exponent = _control_param(CONTROLS["shear_exponent"])
    yaw_error_deg = _control_param(CONTROLS["yaw_error_deg"])
    gravity = _control_param(CONTROLS["gravity"])
    tilt = _control_param(CONTROLS["tilt"])
    ice_mass = _control_param(CONTROLS["ice_mass"])
    stiffness_factor_1 = _control_param(CONTROLS["stiffness_factor_1"])
    stiffness_factor_2 = _control_param(CONTROLS["stiffness_factor_2"])
    stiffness_factor_3 = _control_param(CONTROLS["stiffness_factor_3"])

    sweep_axis = param.Selector(default=MODEL_REGISTRY[DEFAULT_MODEL].sweep_axes[0],
                                objects=["rotor_speed", "wind_speed", "operating_points"], label="Sweep versus",
                                doc="Campbell diagram versus rotor speed, or versus wind speed along the "
                                    "turbine's operating schedule (rotor speed and pitch from the schedule).")
    sweep_min = param.Number(default=1.0, bounds=(0.0, 60.0), step=0.5, label="Sweep from",
                             doc="Lowest rotor speed (rpm) or wind speed (m/s) of the Campbell sweep.")
    sweep_max = param.Number(default=30.0, bounds=(0.5, 60.0), step=0.5, label="Sweep to",
                             doc="Highest rotor speed (rpm) or wind speed (m/s) of the Campbell sweep.")
    sweep_points = param.Integer(default=25, bounds=(2, 80), label="Sweep points",
                                 doc="Number of operating points in the Campbell sweep.")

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
    show_hidden_modes = param.Boolean(default=False, label="Show aerodynamic lag modes",
                                      doc="The dynamic-stall (Oye) states give heavily damped, non-oscillating "
                                          "'aero lag' modes; they are hidden from the table and the Campbell "
                                          "diagram unless this is checked.")
    upload_point = param.Integer(default=0, bounds=(0, None), label="Uploaded operating point",
                                 doc="Which uploaded set of .lin files (operating point) the mode table shows.")
    selected_mode = param.String(default="", label="Selected mode", doc="Label of the selected mode.")

    # ---- results (not user settings) ------------------------------------------------------------
    point = param.Parameter(default=None, precedence=-1, doc="PointOutcome of the operating point.")
    sweep = param.Parameter(default=None, precedence=-1, doc="SweepOutcome of the Campbell sweep.")
    upload = param.Parameter(default=None, precedence=-1, doc="LinUpload of this session (OpenFAST files).")
    point_error = param.String(default="", precedence=-1)
    sweep_error = param.String(default="", precedence=-1)
    sweep_note = param.String(default="", precedence=-1)
    upload_error = param.String(default="", precedence=-1)
    sweep_progress = param.Number(default=0.0, bounds=(0.0, 1.0), precedence=-1)
    sweep_running = param.Boolean(default=False, precedence=-1)
    point_running = param.Boolean(default=False, precedence=-1)
    sweep_seconds = param.Number(default=0.0, precedence=-1)
    point_seconds = param.Number(default=0.0, precedence=-1)

    #: params that are user settings (shareable in the URL)
    SETTINGS = ("model", "method", *CONTROLS, "sweep_axis", "sweep_min", "sweep_max", "sweep_points",
                "damping_measure", "spectrum_coordinates", "spectrum_axis", "max_harmonic", "show_reference",
                "show_hidden_modes", "upload_point", "selected_mode")
    _INPUTS = ("model", "method", *CONTROLS, "sweep_axis", "sweep_min", "sweep_max", "sweep_points", "upload_point")

    def __init__(self, runner=None, sweep_executor=None, autorun: bool = True, sweep_in_flight: int = 2, **params):
        self.runner = runner or SyncRunner()
        self.sweep_executor = sweep_executor
        self.sweep_in_flight = sweep_in_flight
        self._adjusting = False
        self._last_point = None
        self._last_sweep = None
        self._memo = {}
        model = params.get("model", DEFAULT_MODEL)
        entry = MODEL_REGISTRY[model]
        defaults = {"method": entry.default_method, "sweep_axis": entry.sweep_axes[0]}
        axis = params.get("sweep_axis", defaults["sweep_axis"])
        if axis in entry.sweep_defaults:
            lo, hi, n = entry.sweep_defaults[axis]
            defaults.update(sweep_min=lo, sweep_max=hi, sweep_points=n)
        super().__init__(**{**defaults, **params})
        self._follow_schedule()
        self.param.watch(self._on_input, list(self._INPUTS))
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
        out = {c: float(getattr(self, c)) for c in self.entry.controls if c != "rotor_speed_rpm"}
        if self.entry.needs_source:
            out["upload_point"] = float(self.upload_point)
        return out

    @property
    def source(self):
        """The session's own input of models that analyse uploaded files (else None)."""
        return self.upload if self.entry.needs_source else None

    @property
    def axis_title(self) -> tuple:
        """(title, unit) of the sweep axis."""
        cr = self.campbell
        return AXIS_TITLES.get(cr.parameter if cr is not None else self.sweep_axis, ("rotor speed", "rpm"))

    def _hidden(self) -> tuple:
        return () if self.show_hidden_modes else self.entry.hidden_labels

    def _filtered(self, name, obj, fn):
        # the memo holds ``obj`` itself: an id() alone could be reused by a new object once the
        # old one is garbage-collected, returning the filtered old result
        hidden = self._hidden()
        hit = self._memo.get(name)
        if hit is None or hit[0] is not obj or hit[1] != hidden:
            hit = (obj, hidden, fn(obj, hidden))
            self._memo[name] = hit
        return hit[2]

    @property
    def result(self) -> Optional[ModalResult]:
        """Modal result of the operating point (hidden labels removed)."""
        raw = self.point.result if self.point is not None else None
        return self._filtered("result", raw, hide_modes)

    @property
    def reference(self) -> Optional[ModalResult]:
        raw = self.point.reference if self.point is not None else None
        return self._filtered("reference", raw, hide_modes)

    @property
    def campbell(self) -> Optional[CampbellResult]:
        raw = self.sweep.campbell if self.sweep is not None else None
        return self._filtered("campbell", raw, hide_tracks)

    @property
    def campbell_reference(self) -> Optional[CampbellResult]:
        raw = self.sweep.reference if self.sweep is not None else None
        return self._filtered("campbell_reference", raw, hide_tracks)

    @property
    def details(self) -> dict:
        return self.point.details if self.point is not None else {}

    @property
    def sweep_parameter(self) -> str:
        """Quantity along the Campbell axis: the sweep's, else what the next sweep will use."""
        cr = self.campbell
        if cr is not None:
            return cr.parameter
        if self.entry.needs_source and self.upload is not None:
            return self.upload.parameter
        return self.sweep_axis

    @property
    def position(self) -> float:
        """The operating point along the sweep's axis (rpm, or m/s for a wind-speed sweep)."""
        parameter = self.sweep_parameter
        if parameter == "wind_speed":
            if self.point is not None and math.isfinite(self.point.wind_speed):
                return self.point.wind_speed
            return float(self.wind_speed)
        r = self.result
        return r.rotor_speed / RPM if r is not None else float("nan")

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
        name = "OpenFAST's MBC average" if r.method == "mbc-average" else "Coleman"
        return (f"{name} is only an approximation here: the rotor is anisotropic, so the multi-blade "
                "system matrix still varies with azimuth and the method uses its azimuth average. "
                "Use Floquet, implicit Floquet or Hill for exact results. (" + r.message + ")")

    @property
    def anisotropy_note(self) -> str:
        """Non-empty when the isotropic reference is shown (what was removed for it)."""
        if self.point is None or self.point.reference is None:
            return ""
        s = self.settings
        parts = []
        for name, text in (("shear_exponent", "shear"), ("yaw_error_deg", "yaw error"), ("gravity", "gravity"),
                           ("tilt", "shaft tilt"), ("ice_mass", "ice on blade 1")):
            if s.get(name, 0.0) != 0.0:
                parts.append(text)
        f = [s[f"stiffness_factor_{j}"] for j in (1, 2, 3) if f"stiffness_factor_{j}" in s]
        if f and max(f) != min(f):
            parts.append("unequal blade stiffness")
        what = ", ".join(parts) or "anisotropy"
        return (f"Anisotropic rotor ({what}): the dashed grey lines and the Δ columns of the table compare with "
                "the isotropic reference, the same operating point without it.")

    def reference_matches(self) -> dict:
        """Mode index -> index of the matching isotropic-reference mode (MAC tracking)."""
        r, ref = self.result, self.reference
        if r is None or ref is None or not r.modes or not ref.modes:
            return {}
        tracks = track_modes([ref, r]).tracks
        return {t[1]: t[0] for t in tracks if t[0] >= 0 and t[1] >= 0}

    # ---- requests --------------------------------------------------------------------------------
    def _follow_schedule(self):
        """Rotor speed and pitch from the operating schedule (turbine with ``use_schedule``)."""
        if "use_schedule" not in self.entry.controls or not self.use_schedule:
            return
        op = _scheduled(self.wind_speed)
        if op is not None:
            rpm, pitch = op
            self.param.update(rotor_speed_rpm=round(rpm, 4), pitch_deg=round(pitch, 4))

    def _on_input(self, *events):
        if self._adjusting:
            return  # changes made below
        names = {e.name for e in events}
        self._adjusting = True
        try:
            entry = self.entry
            if "model" in names:  # the new model's defaults, unless given with it (shared URL)
                if "method" not in names:
                    self.method = entry.default_method
                if "sweep_axis" not in names:
                    self.sweep_axis = entry.sweep_axes[0]
            if self.method not in entry.methods:
                self.method = entry.default_method
            if self.sweep_axis not in entry.sweep_axes:
                self.sweep_axis = entry.sweep_axes[0]
            if names & {"model", "sweep_axis"} and not names & {"sweep_min", "sweep_max", "sweep_points"}:
                lo, hi, n = entry.sweep_defaults[self.sweep_axis]
                self.param.update(sweep_min=lo, sweep_max=hi, sweep_points=n)
            if names & {"model", "wind_speed", "use_schedule"}:
                self._follow_schedule()
        finally:
            self._adjusting = False
        self.request_point()
        self.request_sweep()

    def request_point(self, force: bool = False):
        model, method, settings, rpm, source = self.model, self.method, self.settings, float(self.rotor_speed_rpm), \
            self.source
        key = (model, method, _key(settings), rpm, _source_key(source))
        if key == self._last_point and not force:
            return
        self._last_point = key
        self.point_running = True
        self.runner.submit("point", PointJob(model, method, settings, rpm, source), self._apply_point)

    def request_sweep(self, force: bool = False):
        entry = self.entry
        axis = self.sweep_axis if self.sweep_axis in entry.sweep_axes else entry.sweep_axes[0]
        args = (self.model, self.method, self.settings, float(self.sweep_min), float(self.sweep_max),
                int(self.sweep_points))
        source = self.source
        key = (args[0], args[1], axis, _key(entry.inputs_of_sweep(args[2], axis)), *args[3:], _source_key(source))
        if key == self._last_sweep and not force:
            return
        self._last_sweep = key
        if entry.needs_source and source is None:  # nothing uploaded yet: the point shows the message
            self._apply_sweep(SweepOutcome())
            return
        executor, in_flight = self.sweep_executor, self.sweep_in_flight
        self.sweep_running = True
        self.sweep_progress = 0.0

        def job(stop, progress):
            return compute_sweep(*args, progress=progress, should_stop=stop, executor=executor, axis=axis,
                                 source=source, max_in_flight=in_flight)

        self.runner.submit("sweep", job, self._apply_sweep, self._apply_progress)

    def set_upload(self, files) -> bool:
        """Parse uploaded ``(name, bytes)`` pairs of ``.lin`` files; on success switch to the
        ``openfast`` model showing them, else set ``upload_error`` (the previous upload stays)."""
        from .model_openfast import parse_uploads
        try:
            upload = parse_uploads(files)
        except Exception as exc:
            self.upload_error = _error_text(exc)
            return False
        with param.parameterized.batch_call_watchers(self):
            self.upload_error = ""
            self.upload = upload
            self.param.update(model="openfast", upload_point=0)
        self.request_point()
        self.request_sweep()
        return True

    def _apply_point(self, outcome: PointOutcome):
        prev = self.result
        labels_before = self.selected_mode
        prev_freq = None
        if prev is not None and self.selected_index is not None:
            prev_freq = prev.modes[self.selected_index].frequency_hz
        with param.parameterized.batch_call_watchers(self):
            self.point_error = outcome.error
            self.point_seconds = outcome.seconds
            self.point_running = False
            if outcome.result is not None:
                self.point = outcome
            new = self.result
            new_sel = labels_before
            if new is not None and new.modes:
                labels = [m.label for m in new.modes]
                if labels_before not in labels:
                    if prev_freq is not None:
                        new_sel = labels[int(np.argmin([abs(m.frequency_hz - prev_freq) for m in new.modes]))]
                    else:
                        new_sel = labels[0]
            self.selected_mode = new_sel

    def _apply_progress(self, fraction: float):
        self.sweep_progress = float(min(max(fraction, 0.0), 1.0))

    def _apply_sweep(self, outcome: SweepOutcome):
        if outcome.cancelled:
            return
        with param.parameterized.batch_call_watchers(self):
            self.sweep_error = outcome.error
            self.sweep_note = outcome.note
            self.sweep_seconds = outcome.seconds
            if outcome.campbell is not None or outcome.note or not outcome.error:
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
        frequency at the sweep point nearest to the operating point)."""
        cr = self.campbell
        if cr is None or self.result is None or not (0 <= track < len(cr.labels)):
            return
        label = cr.labels[track]
        labels = self.mode_labels
        if labels.count(label) == 1:
            self.selected_mode = label
            return
        from .plots import sweep_x
        x = sweep_x(cr)
        pos = self.position
        s = int(np.argmin(np.abs(x - pos))) if np.isfinite(pos) else 0
        f = cr.frequency_hz[track, s]
        if np.isfinite(f):
            self.select_mode(int(np.argmin([abs(m.frequency_hz - f) for m in self.result.modes])))

    def shutdown(self):
        self.runner.shutdown()
