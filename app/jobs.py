"""What the dashboard computes: pure functions of the settings and their outcomes (no panel).

- :func:`compute_point`: one engine model at its operating point (and its isotropic reference,
  :meth:`engine.models.parameters.ModelBase.isotropic_reference`) -> :class:`PointOutcome`;
- :func:`compute_sweep`: a Campbell sweep of an engine model along one of its axes (and of its
  isotropic reference) -> :class:`SweepOutcome`;
- :func:`compute_upload_point`, :func:`compute_upload_sweep`: the same for uploaded OpenFAST
  linearisation files.

None of them raises: errors come back in the outcome's ``error`` text. Results are cached
server-wide (small LRU keyed by the engine model, a frozen dataclass, or by the digest of the
uploaded files), so a second session or a slider moved back is served without recomputation.

The runner of a session (``runner.submit(kind, job, on_done, on_progress)``) calls a job as
``job(should_stop, progress)``: :class:`PointJob`, :class:`SweepJob`, :class:`UploadPointJob` and
:class:`UploadSweepJob` are picklable top-level callables with picklable fields (engine models,
uploads, numbers), so they can run in worker processes.
"""
from __future__ import annotations

import dataclasses
import math
import os
import sys
import threading
import time
from collections import OrderedDict
from dataclasses import dataclass, field
from typing import Callable, Optional

import numpy as np

from engine.core.units import RAD_S_PER_RPM
from engine.core.validation import InputError, require
from engine.methods.registry import PERIODIC_METHODS
from engine.modal.results import ModalResult
from engine.models.parameters import ROTOR_SPEED
from engine.sweep.campbell import CampbellResult, SweepCancelled
from engine.sweep.points import ModelPoint

from .model_openfast import SINGLE_SET_NOTE, upload_point, upload_sweep_plan
from .outcomes import PooledJob, error_text, failed_outcome
from .sweep import MAX_HARMONIC, SWEEP_HARMONIC, SweepPlan, analyze_model, run_sweep

__all__ = ["PointOutcome", "PointSuperseded", "SweepOutcome", "SystemView", "PointJob", "SweepJob", "UploadPointJob",
           "UploadSweepJob",
           "compute_point", "compute_sweep", "compute_upload_point", "compute_upload_sweep", "model_key",
           "model_sweep_plan", "steady_details", "clear_caches", "error_text"]


@dataclass(frozen=True)
class SystemView:
    """What the dashboard keeps of a system (whirl table, animation): its states and blade count.
    The cached results keep this instead of the system itself (a turbine system carries several MB
    of Fourier coefficients)."""

    states: tuple
    n_blades: int

    @classmethod
    def of_result(cls, result) -> "SystemView":
        """From a ModalResult's state descriptions (blades numbered 1..B)."""
        return cls(tuple(result.states), max([s.coordinate.blade or 0 for s in result.states] + [1]))


@dataclass(frozen=True)
class PointOutcome:
    """Single operating point: the result, its system's states (:class:`SystemView`), the isotropic
    reference (or None), ``details`` (label -> text, e.g. the turbine's steady loads) and the wind
    speed in m/s (NaN when the model has none; the marker of a wind-speed Campbell sweep)."""

    result: Optional[ModalResult] = None
    system: Optional[SystemView] = None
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
    #: the first and last swept value of the whole sweep, while ``campbell`` holds only the
    #: points computed so far (a partial outcome; the page's axis spans the whole sweep at once)
    span: Optional[tuple] = None


def approx_nbytes(obj, _seen=None, _depth=0) -> int:
    """Approximate memory of a result (bytes): numpy arrays by their ``nbytes``, dataclasses,
    dicts, lists and tuples by their parts, anything else by ``sys.getsizeof``. Shared objects count
    once. Written by hand because ``sys.getsizeof`` ignores what an object refers to and pickling a
    result to measure it would cost more than the lookup it saves."""
    seen = set() if _seen is None else _seen
    if id(obj) in seen or _depth > 12:
        return 0
    seen.add(id(obj))
    if isinstance(obj, np.ndarray):
        return int(obj.nbytes) if obj.base is None or id(obj.base) not in seen else 0
    size = sys.getsizeof(obj)
    if dataclasses.is_dataclass(obj) and not isinstance(obj, type):
        parts = [getattr(obj, f.name, None) for f in dataclasses.fields(obj)]
    elif isinstance(obj, dict):
        parts = [*obj.keys(), *obj.values()]
    elif isinstance(obj, (list, tuple)):
        parts = obj
    else:
        return size
    return size + sum(approx_nbytes(x, seen, _depth + 1) for x in parts)


class _LRU:
    """Thread-safe LRU cache shared by all sessions of the server (results are immutable), bounded
    by entry count and by memory (:func:`approx_nbytes`); an entry larger than the whole memory
    bound is not kept."""

    def __init__(self, size: int, max_bytes: int):
        self.size = size
        self.max_bytes = max_bytes
        self.nbytes = 0
        self._data: OrderedDict = OrderedDict()
        self._lock = threading.Lock()

    def __len__(self):
        return len(self._data)

    def get(self, key):
        with self._lock:
            if key in self._data:
                self._data.move_to_end(key)
                return self._data[key][0]
        return None

    def put(self, key, value):
        nbytes = approx_nbytes(value)
        with self._lock:
            old = self._data.pop(key, None)
            if old is not None:
                self.nbytes -= old[1]
            if nbytes > self.max_bytes:
                return
            self._data[key] = (value, nbytes)
            # counted from the entries, not added to: a job interrupted in a worker between the
            # two steps of an update (app.scheduler) would otherwise leave the count off for good
            self.nbytes = sum(n for _, n in self._data.values())
            while len(self._data) > self.size or self.nbytes > self.max_bytes:
                _, (_, n) = self._data.popitem(last=False)
                self.nbytes -= n

    def clear(self):
        with self._lock:
            self._data.clear()
            self.nbytes = 0


def _cache_megabytes() -> float:
    """``ROTORMODES_CACHE_MB``: memory for cached results per process (default 160 MB, 60 % for
    single points, 40 % for sweeps)."""
    try:
        return max(0.0, float(os.environ.get("ROTORMODES_CACHE_MB", "160")))
    except ValueError:
        return 160.0


# a compacted Floquet point of the turbine with its reference is about 2-4 MB
_POINT_CACHE = _LRU(64, int(0.6 * _cache_megabytes() * 2**20))
_SWEEP_CACHE = _LRU(32, int(0.4 * _cache_megabytes() * 2**20))


def clear_caches():
    """Forget cached results (benchmarks measure cold computations)."""
    _POINT_CACHE.clear()
    _SWEEP_CACHE.clear()


def steady_details(model) -> dict:
    """The steady operating state of a model that has one (``model.steady()``: the turbine's
    thrust, torque, power, tip deflections), formatted; ``{}`` otherwise."""
    if not callable(getattr(model, "steady", None)):
        return {}
    st = model.steady()
    d = {"operating point": f"{model.wind_speed:.2f} m/s, {model.operating_rpm:.3f} rpm, "
                            f"pitch {model.operating_pitch:.2f} deg"}
    aero = bool(getattr(model, "aero", False))
    if aero:  # which inflow the shown result is for (it may lag the slider while a new one computes)
        d["wind shear exponent"] = f"{model.shear_exponent:.2f}"
        d["aerodynamic thrust"] = f"{st.thrust / 1e3:.1f} kN"
        d["aerodynamic torque"] = f"{st.torque / 1e3:.1f} kN m"
        d["aerodynamic power"] = f"{st.power / 1e6:.3f} MW"
    for name, mean, (lo, hi) in (("blade-1 tip flap deflection", st.tip_flap_deflection, st.tip_flap_range),
                                 ("blade-1 tip edge deflection", st.tip_edge_deflection, st.tip_edge_range)):
        d[name] = f"{mean:.3f} m" + (f" (over a revolution {lo:.3f} to {hi:.3f} m)" if st.periodic else "")
    d["steady state"] = (("periodic over one revolution" if st.periodic else "constant (isotropic)")
                         + (f", residual {st.residual:.1e}" if aero else ""))
    return d


# --------------------------------------------------------------------------------------------------
def model_key(model) -> tuple:
    """Cache key of an engine model: its class and declared parameter values (not the instance,
    which may hold large cached intermediate results such as the turbine's steady state)."""
    values = tuple((k, tuple(v) if isinstance(v, list) else v) for k, v in model.parameter_values().items())
    return (type(model).__module__, type(model).__qualname__, values)


def _point_key(model, method: str, with_reference: bool) -> tuple:
    return ("point", model_key(model), method, with_reference)


def _upload_key(upload, index: int, method: str) -> tuple:
    return ("upload", getattr(upload, "key", ""), int(index), method)


def _point_outcome(key: tuple, method: str, compute: Callable[[], dict]) -> PointOutcome:
    """The server's cached outcome of ``key``, else ``compute()`` (the :class:`PointOutcome`
    fields, ``result`` among them) timed, checked and cached; never raises (the error text)."""
    cached = _POINT_CACHE.get(key)
    if cached is not None:
        return cached
    t0 = time.perf_counter()
    try:
        fields = compute()
    except Exception as exc:  # shown in the page; the app keeps working
        return PointOutcome(error=error_text(exc), seconds=time.perf_counter() - t0)
    result = fields["result"]
    error = "" if result.success else f"The {method} analysis did not succeed: {result.message}"
    out = PointOutcome(system=SystemView.of_result(result), error=error, seconds=time.perf_counter() - t0,
                       **fields)
    _POINT_CACHE.put(key, out)
    return out


class PointSuperseded(Exception):
    """A point stopped between its stages because a newer request replaced it (``should_stop``)."""


def compute_point(model, method: str, with_reference: bool = True, progress=None,
                  should_stop=None) -> PointOutcome:
    """Modal analysis of engine ``model`` at its operating point, and of its isotropic reference
    (itself cached) when it is anisotropic. ``progress(fraction)`` after each stage: the steady
    state and linear system, the point's method and labels, then its reference. ``should_stop()``
    is asked before each stage: when true the point ends there (its outcome is an error the
    caller drops), so a superseded point frees its worker after one stage (about 0.1 s of the
    turbine's 0.3 s) instead of at its end."""
    report = progress or (lambda fraction: None)
    stopped = should_stop or (lambda: False)

    def stage(fraction):
        if stopped():
            raise PointSuperseded("superseded by a newer request")
        report(fraction)

    def compute() -> dict:
        stage(0.02)
        iso = model.isotropic_reference() if with_reference else None
        if callable(getattr(model, "modes", None)):
            model.system()  # built once per model; modes() below uses it
            stage(0.35)
        result = analyze_model(model, method).compact(MAX_HARMONIC)
        reference = None
        if iso is not None:
            stage(0.6)
            ref = compute_point(iso, method, with_reference=False)
            if ref.error:
                raise RuntimeError(f"isotropic reference: {ref.error}")
            reference = ref.result
        stage(0.95)
        return dict(result=result, reference=reference, details=steady_details(model),
                    wind_speed=float(getattr(model, "wind_speed", math.nan)))

    return _point_outcome(_point_key(model, method, with_reference), method, compute)


def compute_upload_point(upload, index: int, method: str) -> PointOutcome:
    """Modes of uploaded operating point ``index`` (no isotropic reference: the files are what
    they are)."""

    def compute() -> dict:
        result, details, wind_speed = upload_point(upload, int(index), method)
        return dict(result=result, details=details, wind_speed=float(wind_speed))

    return _point_outcome(_upload_key(upload, index, method), method, compute)


# --------------------------------------------------------------------------------------------------
def model_sweep_plan(model, axis: str, lo: float, hi: float, n: int, method: str) -> SweepPlan:
    """Sweep of engine ``model`` along ``axis`` from ``lo`` to ``hi`` (rpm for ``rotor_speed``,
    else the parameter's unit) in ``n`` points; every point is built first, so a value the model
    refuses raises its InputError before anything is computed.

    Along ``rotor_speed`` the other settings stay; along another axis (the turbine's wind speed)
    the optional parameters (rotor speed, pitch) come from the operating schedule at each point.
    The periodic methods need a turning rotor: the rotor speed starts at 0.1 rpm or above.
    """
    names = [a.name for a in type(model).SWEEP_AXES] + [ROTOR_SPEED]
    require(axis in names, f"model {type(model).NAME!r} cannot sweep {axis!r}; axes: {', '.join(dict.fromkeys(names))}")
    unit = "rpm" if axis == ROTOR_SPEED else next((a.unit for a in type(model).SWEEP_AXES if a.name == axis), "")
    if not (np.isfinite(lo) and np.isfinite(hi)) or hi <= lo:
        raise InputError(f"sweep range must have max > min, got {lo:g} to {hi:g} {unit}")
    require(int(n) >= 2, f"sweep points must be >= 2, got {n}")
    if axis == ROTOR_SPEED:
        p = model.rotor_speed_parameter()
        floor = 0.1 if method in PERIODIC_METHODS else (0.01 if p is not None and p.positive else 0.0)
        lo = max(float(lo), floor)
        if hi <= lo:
            raise InputError(f"sweep max must be > {lo:g} rpm for model {type(model).NAME!r} with method {method!r}")
        values = np.linspace(lo, float(hi), int(n)) * RAD_S_PER_RPM
        base = model
    else:
        values = np.linspace(float(lo), float(hi), int(n))
        base = model.schedule_form()
    point = ModelPoint(base.at(axis, float(values[0])), axis, method, max_harmonic=SWEEP_HARMONIC)
    for v in values:  # every point valid (else the engine's message, before the sweep)
        point.model_at(float(v))
    return SweepPlan(point, tuple(float(v) for v in values), values, axis)


def _progress_parts(progress, parts):
    def prog(offset):
        if not progress:
            return None
        return lambda done, total: progress((offset + (done / total if total else 1.0)) / parts)
    return prog


def _sweep_key(plan: SweepPlan, method: str, with_reference: bool) -> tuple:
    """The server's cache key of the sweep of ``plan`` (with an isotropic reference sweep or not)."""
    return ("sweep", model_key(plan.point_fn.model), plan.parameter, plan.inputs, method, with_reference)


def _cached_sweep(key: tuple, progress: Optional[Callable]) -> Optional[SweepOutcome]:
    """The server's cached sweep of ``key`` (reported as complete to ``progress``), or None."""
    cached = _SWEEP_CACHE.get(key)
    if cached is not None and progress:
        progress(1.0)
    return cached


def compute_sweep(model, method: str, axis: str, lo: float, hi: float, n_points: int,
                  progress: Optional[Callable] = None, should_stop: Optional[Callable] = None,
                  executor=None, max_in_flight: int = 2, with_reference: bool = True,
                  partial: Optional[Callable] = None) -> SweepOutcome:
    """Campbell sweep of engine ``model`` along ``axis`` (:func:`model_sweep_plan`) plus the sweep
    of its isotropic reference when anisotropic (itself cached, under the same key as the sweep of
    that isotropic model: switching an anisotropy on reuses the isotropic sweep).
    ``progress(fraction)`` in [0, 1]; ``should_stop()`` cancels; ``partial(diagram)`` as each
    point arrives, ``diagram()`` the outcome of the points so far (with the isotropic reference if
    that was computed before: the page keeps showing it)."""
    t0 = time.perf_counter()
    try:
        plan = model_sweep_plan(model, axis, lo, hi, n_points, method)
        iso = plan.point_fn.model.isotropic_reference() if with_reference else None
    except Exception as exc:
        return SweepOutcome(error=error_text(exc), seconds=time.perf_counter() - t0)
    # an isotropic rotor's sweep has no reference: the same key as when it is the reference of
    # an anisotropic one (turning an anisotropy on reuses the sweep the page showed before)
    key = _sweep_key(plan, method, iso is not None)
    cached = _cached_sweep(key, progress)
    if cached is not None:
        return cached
    try:
        prog = _progress_parts(progress, 2 if iso is not None else 1)
        # the isotropic reference's sweep when cached already: the partial diagrams show it too
        known = (_SWEEP_CACHE.get(_sweep_key(model_sweep_plan(iso, axis, lo, hi, n_points, method), method, False))
                 if iso is not None else None)
        so_far = None
        if partial is not None:
            shown_reference = known.campbell if known is not None else None
            span = (float(plan.values[0]), float(plan.values[-1]))
            so_far = lambda diagram: partial(  # noqa: E731
                lambda: SweepOutcome(campbell=diagram(), reference=shown_reference, span=span))
        campbell = run_sweep(plan, method, executor, max_in_flight, prog(0), should_stop, partial=so_far)
        reference = None
        if iso is not None:
            ref_progress = prog(1)
            ref = known or compute_sweep(iso, method, axis, lo, hi, n_points,
                                         progress=(lambda f: ref_progress(f, 1.0)) if ref_progress else None,
                                         should_stop=should_stop, executor=executor, max_in_flight=max_in_flight,
                                         with_reference=False)
            if known is not None and ref_progress:
                ref_progress(1.0, 1.0)  # as the cached sweep's own call reports it
            if ref.cancelled:
                raise SweepCancelled("sweep superseded")
            if ref.error:
                raise RuntimeError(f"isotropic reference: {ref.error}")
            reference = ref.campbell
    except Exception as exc:
        return failed_outcome(SweepOutcome, exc, t0)
    out = SweepOutcome(campbell=campbell, reference=reference, seconds=time.perf_counter() - t0)
    _SWEEP_CACHE.put(key, out)
    return out


def compute_upload_sweep(upload, method: str, progress: Optional[Callable] = None,
                         should_stop: Optional[Callable] = None, executor=None,
                         max_in_flight: int = 2) -> SweepOutcome:
    """Campbell sweep over the uploaded operating points (a note, not an error, with one set)."""
    t0 = time.perf_counter()
    key = ("upload-sweep", getattr(upload, "key", ""), method)
    cached = _cached_sweep(key, progress)
    if cached is not None:
        return cached
    try:
        try:
            plan = upload_sweep_plan(upload, method)
        except InputError as exc:
            if str(exc) == SINGLE_SET_NOTE:
                return SweepOutcome(note=SINGLE_SET_NOTE, seconds=time.perf_counter() - t0)
            raise
        campbell = run_sweep(plan, method, executor, max_in_flight, _progress_parts(progress, 1)(0), should_stop)
    except Exception as exc:
        return failed_outcome(SweepOutcome, exc, t0)
    out = SweepOutcome(campbell=campbell, seconds=time.perf_counter() - t0)
    _SWEEP_CACHE.put(key, out)
    return out


# --------------------------------------------------------------------------------------------------
# jobs: what a session's runner runs, ``job(should_stop, progress)``
class _CachedPointJob:
    """The runner hooks of a single-point job keyed by ``_cache_key()`` in the server's cache."""

    def _cache_key(self) -> tuple:
        raise NotImplementedError

    def cached(self) -> Optional[PointOutcome]:
        """The server's cached outcome (asked before the job goes to a worker), or None."""
        return _POINT_CACHE.get(self._cache_key())

    def store(self, outcome: PointOutcome):
        """Keep a worker's outcome in the server's cache."""
        if outcome.result is not None and not outcome.error:
            _POINT_CACHE.put(self._cache_key(), outcome)

    def failed(self, message: str) -> PointOutcome:
        return PointOutcome(error=f"Computation failed: {message}")


@dataclass(frozen=True)
class PointJob(_CachedPointJob):
    """:func:`compute_point` of an engine model. Interruptible (:mod:`app.scheduler`): a
    superseded point stops where it is, not only between its stages; nothing of it is cached."""

    model: object
    method: str
    interruptible = True  # a class attribute, not a field

    def __call__(self, should_stop=None, progress=None) -> PointOutcome:
        return compute_point(self.model, self.method, progress=progress, should_stop=should_stop)

    def _cache_key(self) -> tuple:
        return _point_key(self.model, self.method, True)


@dataclass(frozen=True)
class UploadPointJob(_CachedPointJob):
    """:func:`compute_upload_point` of uploaded files."""

    upload: object
    index: int
    method: str

    def __call__(self, should_stop=None, progress=None) -> PointOutcome:
        return compute_upload_point(self.upload, self.index, self.method)

    def _cache_key(self) -> tuple:
        return _upload_key(self.upload, self.index, self.method)


@dataclass(frozen=True)
class SweepJob(PooledJob):
    """:func:`compute_sweep` of an engine model; the :class:`~app.outcomes.PooledJob` fields
    (keywords): ``executor`` (a process pool for the points, or None: serially in the job's own
    process) and ``max_in_flight`` bound its use of the pool, ``partial(diagram)`` as points arrive
    (``diagram()``: the outcome of the tracked points so far)."""

    model: object
    method: str
    axis: str
    lo: float
    hi: float
    n_points: int

    def __call__(self, should_stop=None, progress=None) -> SweepOutcome:
        return compute_sweep(self.model, self.method, self.axis, self.lo, self.hi, self.n_points, progress=progress,
                             should_stop=should_stop, executor=self.executor, max_in_flight=self.max_in_flight,
                             partial=self.partial)


@dataclass(frozen=True)
class UploadSweepJob:
    """:func:`compute_upload_sweep` of uploaded files."""

    upload: object
    method: str
    executor: object = field(default=None, compare=False)
    max_in_flight: int = 2

    def __call__(self, should_stop=None, progress=None) -> SweepOutcome:
        return compute_upload_sweep(self.upload, self.method, progress=progress, should_stop=should_stop,
                                    executor=self.executor, max_in_flight=self.max_in_flight)
