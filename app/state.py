"""State of one dashboard session: settings and latest results as ``param`` objects (no panel).

:class:`AppState` holds the page's own settings (model, method, sweep range, display) and one
generated settings object per model (:attr:`AppState.models`, :mod:`app.settings`); the current
one is :attr:`AppState.current`. A change requests a new single-point analysis (mode table,
spectrum, animation) and, when it changes what the sweep computes, a new Campbell sweep: the
requests are jobs of :mod:`app.jobs` (pure functions of the engine model) handed to the session's
runner, ``runner.submit(kind, job, on_done, on_progress)`` (:mod:`app.runners`); a request equal
to the previous one is not sent again.

Method: with an anisotropic rotor the page shows an exact method. A model whose default is
Coleman (the turbine: exact and fast while isotropic) switches to Floquet when anisotropy is
turned on and back when it is off again, unless the user chose the method (a click, or a shared
link that names it).
"""
from __future__ import annotations

import logging
import math
import time
from typing import Optional

import numpy as np
import param

from engine.core.validation import InputError
from engine.modal.results import ModalResult
from engine.models.parameters import parameters_of
from engine.sweep.campbell import CampbellResult, track_modes
from engine.core.units import rad_s_to_rpm

from .jobs import (PointJob, PointOutcome, SweepJob, SweepOutcome, UploadPointJob, UploadSweepJob, clear_caches,
                   compute_point, compute_sweep, error_text, model_key, model_sweep_plan)
from .models import DECK, DEFAULT_MODEL, MODELS, AppModel, axis_title
from .runners import SyncRunner, ThreadRunner
from .sweep import hide_modes, hide_tracks
from .timing import timing_log

__all__ = ["AppState", "PointJob", "PointOutcome", "SweepOutcome", "SyncRunner", "ThreadRunner", "compute_point",
           "compute_sweep", "METHOD_TITLES", "EXACT_METHOD", "clear_caches"]

METHOD_TITLES = {
    "floquet": "Floquet (monodromy matrix, exact)",
    "implicit-floquet": "Implicit Floquet (Arnoldi, exact)",
    "hill": "Hill (harmonic balance, exact)",
    "coleman": "Coleman (multi-blade, exact only if isotropic)",
    "mbc-average": "MBC average (OpenFAST's MBC3 averaged over azimuth, exact only if isotropic)",
}

#: the method shown for an anisotropic rotor unless the user chose another
EXACT_METHOD = "floquet"

NO_DECK = ("no turbine deck uploaded yet: choose a .zip of your OpenFAST deck (main .fst file, ElastoDyn, AeroDyn, "
           "airfoil and InflowWind files) with the deck upload button")

_AXES = list(dict.fromkeys(a.name for m in MODELS.values() for a in m.sweep_axes))


class AppState(param.Parameterized):
    """Settings and results of one dashboard session (independent of any widget).

    ``AppState(model="flapwise", settings={"blade_stiffness_factors_1": 1.1})``: ``settings`` are
    values of the current model's settings object (names of :meth:`ModelSettings.setting_names`).
    """

    model = param.Selector(default=DEFAULT_MODEL, objects=list(MODELS), label="Model",
                           doc="Structural/aeroelastic model to analyse.")
    method = param.Selector(default=MODELS[DEFAULT_MODEL].default_method, objects=list(METHOD_TITLES),
                            label="Method",
                            doc="Modal method: Floquet, implicit Floquet and Hill are exact for periodic "
                                "systems; Coleman (and OpenFAST's MBC average) only for an isotropic rotor.")
    sweep_axis = param.Selector(default=MODELS[DEFAULT_MODEL].sweep_axes[0].name, objects=_AXES,
                                label="Sweep versus",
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
    deck = param.Parameter(default=None, precedence=-1, doc="DeckUpload of this session (zipped OpenFAST deck).")
    deck_error = param.String(default="", precedence=-1)
    sweep_progress = param.Number(default=0.0, bounds=(0.0, 1.0), precedence=-1)
    sweep_running = param.Boolean(default=False, precedence=-1)
    point_running = param.Boolean(default=False, precedence=-1)
    point_progress = param.Number(default=0.0, bounds=(0.0, 1.0), precedence=-1)
    sweep_seconds = param.Number(default=0.0, precedence=-1)
    point_seconds = param.Number(default=0.0, precedence=-1)

    #: page settings (shareable in the URL, with the current model's settings)
    SETTINGS = ("model", "method", "sweep_axis", "sweep_min", "sweep_max", "sweep_points", "damping_measure",
                "spectrum_coordinates", "spectrum_axis", "max_harmonic", "show_reference", "show_hidden_modes",
                "upload_point", "selected_mode")
    _INPUTS = ("model", "method", "sweep_axis", "sweep_min", "sweep_max", "sweep_points", "upload_point")

    def __init__(self, runner=None, sweep_executor=None, autorun: bool = True, sweep_in_flight: int = 2,
                 settings: Optional[dict] = None, **params):
        self.runner = runner or SyncRunner()
        self.sweep_executor = sweep_executor
        self.sweep_in_flight = sweep_in_flight
        self._adjusting = False
        self._last_point = None
        self._point_requested = time.monotonic()
        self._last_sweep = None
        self._sweep_requests = 0
        self._memo = {}
        #: this session's own models (the uploaded deck's), by key, in front of MODELS
        self._entries = {}
        #: the user chose the method (kept when the rotor turns anisotropic)
        self.method_chosen = "method" in params
        self.models = {k: m.settings_class() for k, m in MODELS.items() if m.settings_class is not None}
        key = params.get("model", DEFAULT_MODEL)
        entry = MODELS[key]
        defaults = {"method": entry.default_method, "sweep_axis": entry.sweep_axes[0].name}
        axis = params.get("sweep_axis", defaults["sweep_axis"])
        if axis in entry.axis_names:
            lo, hi, n = entry.axis(axis).default
            defaults.update(sweep_min=lo, sweep_max=hi, sweep_points=n)
        super().__init__(**{**defaults, **params})
        if settings and key in self.models:
            self.models[key].param.update(settings)
        for obj in self.models.values():
            obj.follow_schedule()
            obj.param.watch(lambda *events, obj=obj: self._on_settings(obj, events), list(obj.setting_names()))
        self._choose_method()
        self.param.watch(self._on_input, list(self._INPUTS))
        if autorun:
            self.request_point()
            self.request_sweep()

    # ---- derived ---------------------------------------------------------------------------------
    @property
    def entry(self) -> AppModel:
        return self.entry_of(self.model)

    def entry_of(self, key: str) -> AppModel:
        """The model ``key`` of this session (its uploaded deck's own entry, else the page's)."""
        return self._entries.get(key) or MODELS[key]

    def model_titles(self) -> dict:
        """Title -> key of every model of this session, in menu order."""
        return {self.entry_of(k).title: k for k in MODELS}

    @property
    def current(self):
        """Settings object of the current model (None for the uploaded files)."""
        return self.models.get(self.model)

    def engine_model(self):
        """The engine model of the current settings (InputError on bad values; None for uploads)."""
        cur = self.current
        if cur is None and self.entry.deck:
            raise InputError(NO_DECK)
        return cur.model() if cur is not None else None

    @property
    def axis_title(self) -> tuple:
        """(title, unit) of the sweep axis."""
        cr = self.campbell
        return axis_title(cr.parameter if cr is not None else self.sweep_axis)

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
            cur = self.current
            return float(getattr(cur, "wind_speed", math.nan)) if cur is not None else math.nan
        r = self.result
        return rad_s_to_rpm(r.rotor_speed) if r is not None else float("nan")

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

    def anisotropy_causes(self) -> list:
        """Labels of the parameters the isotropic reference changes (the engine's
        :meth:`isotropic_reference` of the current model), e.g. ``["wind shear exponent"]``."""
        try:
            model = self.engine_model()
        except InputError:
            return []
        iso = model.isotropic_reference() if model is not None else None
        if iso is None:
            return []
        out = []
        for p in parameters_of(model):
            if getattr(model, p.name) != getattr(iso, p.name):
                label = p.label or p.name.replace("_", " ")
                out.append(label[:1].lower() + label[1:])
        return out

    @property
    def anisotropy_note(self) -> str:
        """Non-empty when the isotropic reference is shown (what was removed for it)."""
        if self.point is None or self.point.reference is None:
            return ""
        what = ", ".join(self.anisotropy_causes()) or "anisotropy"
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
    def _choose_method(self):
        """Exact method for an anisotropic rotor when the model's default is Coleman and the user
        did not choose (see the module docstring)."""
        entry = self.entry
        if self.method not in entry.methods:
            self.method = entry.default_method
        if self.method_chosen or entry.default_method != "coleman" or EXACT_METHOD not in entry.methods:
            return
        try:
            model = self.engine_model()
        except InputError:
            return  # the point shows the message; keep the method
        if model is None:
            return
        self.method = entry.default_method if model.is_isotropic else EXACT_METHOD

    def _on_settings(self, obj, events):
        if self._adjusting:
            return
        self._adjusting = True
        try:
            obj.follow_schedule()
            if obj is self.current:
                self._choose_method()
        finally:
            self._adjusting = False
        if obj is self.current:
            self.request_point()
            self.request_sweep()

    def _on_input(self, *events):
        if self._adjusting:
            return  # changes made below
        names = {e.name for e in events}
        self._adjusting = True
        try:
            entry = self.entry
            if "method" in names:
                self.method_chosen = True
            if "model" in names:  # the new model's defaults, unless given with it (shared URL)
                if "method" not in names:
                    self.method_chosen = False
                    self.method = entry.default_method
                if "sweep_axis" not in names:
                    self.sweep_axis = entry.sweep_axes[0].name
            if self.sweep_axis not in entry.axis_names:
                self.sweep_axis = entry.sweep_axes[0].name
            if names & {"model", "sweep_axis"} and not names & {"sweep_min", "sweep_max", "sweep_points"}:
                lo, hi, n = entry.axis(self.sweep_axis).default
                self.param.update(sweep_min=lo, sweep_max=hi, sweep_points=n)
            self._choose_method()
        finally:
            self._adjusting = False
        self.request_point()
        self.request_sweep()

    def _point_job(self):
        if self.entry.needs_source:
            return UploadPointJob(self.upload, int(self.upload_point), self.method)
        return PointJob(self.engine_model(), self.method)

    def request_point(self, force: bool = False):
        try:
            job = self._point_job()
        except InputError as exc:  # settings the engine refuses: the message, the last result stays
            self._last_point = None
            self._apply_point(PointOutcome(error=error_text(exc)))
            return
        if isinstance(job, UploadPointJob):
            key = ("upload", getattr(job.upload, "key", ""), job.index, job.method)
        else:
            key = ("model", model_key(job.model), job.method)
        if key == self._last_point and not force:
            return
        self._last_point = key
        self._point_requested = time.monotonic()
        with param.parameterized.batch_call_watchers(self):
            self.point_progress = 0.0
            self.point_running = True
        self.runner.submit("point", job, self._apply_point, self._apply_point_progress)

    def _sweep_job(self):
        entry = self.entry
        axis = self.sweep_axis if self.sweep_axis in entry.axis_names else entry.sweep_axes[0].name
        if entry.needs_source:
            return UploadSweepJob(self.upload, self.method, self.sweep_executor, self.sweep_in_flight)
        return SweepJob(self.engine_model(), self.method, axis, float(self.sweep_min), float(self.sweep_max),
                        int(self.sweep_points), executor=self.sweep_executor, max_in_flight=self.sweep_in_flight,
                        partial=self._partial_sweep_receiver(self._sweep_requests + 1))

    #: least time between two partial Campbell diagrams of a running sweep on the page, s
    PARTIAL_SWEEP_INTERVAL = 1.0

    def _partial_sweep_receiver(self, request: int):
        """``partial(diagram)`` for sweep request number ``request``: the outcome of the points so
        far (``diagram()``) reaches the page (through the runner's ``deliver``, on the session's
        event loop) while that request is the current one and still running.

        The gap after a partial diagram is at least :attr:`PARTIAL_SWEEP_INTERVAL` and at least the
        time the sweep had run when it was shown (so about 1, 2, 4, 8 s after the start): a quick
        sweep shows its points as they come, and a sweep slowed down by a busy server does not
        redraw the page every second (each redraw costs the server and the browser; under load the
        page's own updates wait for them)."""
        deliver = getattr(self.runner, "deliver", None)
        start = time.monotonic()
        last = [-math.inf]

        def receive(diagram):
            now = time.monotonic()
            gap = self.PARTIAL_SWEEP_INTERVAL
            if gap > 0:
                gap = max(gap, last[0] - start)
            if now - last[0] < gap:
                return
            last[0] = now
            outcome = diagram()
            apply = lambda: self._apply_partial_sweep(request, outcome)  # noqa: E731
            deliver(apply) if deliver is not None else apply()

        return receive

    def _apply_partial_sweep(self, request: int, outcome: SweepOutcome):
        if request == self._sweep_requests and self.sweep_running:
            self.sweep = outcome

    def _sweep_key(self, job) -> tuple:
        """What the sweep depends on: along the schedule not on the operating point itself."""
        if isinstance(job, UploadSweepJob):
            return ("upload", getattr(job.upload, "key", ""), job.method)
        try:
            plan = model_sweep_plan(job.model, job.axis, job.lo, job.hi, job.n_points, job.method)
        except InputError as exc:
            return ("invalid", str(exc))
        return ("model", model_key(plan.point_fn.model), job.axis, plan.inputs, job.method)

    def request_sweep(self, force: bool = False):
        if self.entry.deck and self.current is None:  # no deck uploaded yet: the point shows the message
            self._last_sweep = None
            self._apply_sweep(SweepOutcome())
            return
        try:
            job = self._sweep_job()
        except InputError as exc:
            self._last_sweep = None
            self._apply_sweep(SweepOutcome(error=error_text(exc)))
            return
        key = self._sweep_key(job)
        if key == self._last_sweep and not force:
            return
        self._last_sweep = key
        if self.entry.needs_source and self.upload is None:  # nothing uploaded yet: the point shows the message
            self._apply_sweep(SweepOutcome())
            return
        self._sweep_requests += 1
        self.sweep_running = True
        self.sweep_progress = 0.0
        self.runner.submit("sweep", job, self._apply_sweep, self._apply_progress)

    def set_upload(self, files) -> bool:
        """Parse uploaded ``(name, bytes)`` pairs of ``.lin`` files; on success switch to the
        ``openfast`` model showing them, else set ``upload_error`` (the previous upload stays)."""
        from .model_openfast import parse_uploads
        try:
            upload = parse_uploads(files)
        except Exception as exc:
            self.upload_error = error_text(exc)
            return False
        with param.parameterized.batch_call_watchers(self):
            self.upload_error = ""
            self.upload = upload
            self.param.update(model="openfast", upload_point=0)
        self.request_point()
        self.request_sweep()
        return True

    def set_deck(self, filename, data) -> bool:
        """Read an uploaded zipped OpenFAST deck (``filename``, bytes); on success it becomes this
        session's turbine model (:data:`app.models.DECK`, its own settings and slider ranges) and the
        page shows it, else ``deck_error`` says why (naming the member file, line and field) and
        the page stays as it is."""
        from .deck_upload import deck_model, parse_deck_upload
        try:
            upload = parse_deck_upload(filename, data)
            entry = deck_model(upload)
            settings = entry.settings_class()
        except Exception as exc:
            self.deck_error = error_text(exc)
            return False
        settings.follow_schedule()
        settings.param.watch(lambda *events, obj=settings: self._on_settings(obj, events),
                             list(settings.setting_names()))
        self._entries[DECK] = entry
        self.models[DECK] = settings
        with param.parameterized.batch_call_watchers(self):
            self.deck_error = ""
            self.deck = upload
        if self.model != DECK:
            self.model = DECK
        else:
            self.param.trigger("model")  # the new deck's defaults, as for a change of model
        return True

    def _apply_point(self, outcome: PointOutcome):
        start = time.monotonic()
        self._apply_point_result(outcome)
        if timing_log.isEnabledFor(logging.INFO):
            timing_log.info("point requested->applied=%.3f apply=%.3f", start - self._point_requested,
                            time.monotonic() - start)

    def _apply_point_result(self, outcome: PointOutcome):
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

    def _apply_point_progress(self, fraction: float):
        if self.point_running:
            self.point_progress = float(min(max(fraction, 0.0), 1.0))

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
