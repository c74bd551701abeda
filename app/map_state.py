"""State of the stability-map view of one session (param objects, no panel).

:class:`MapState` holds the map's own settings (two axes with their ranges, the mode shown) and
its latest outcome; the model and the method are the page's (:class:`app.state.AppState`, the
current model's settings). :meth:`MapState.compute` hands a :class:`app.map_jobs.MapJob` to the
session's runner (kind ``map``: its points run in the server's worker processes next to the
Campbell sweep's), :meth:`MapState.cancel` supersedes it, and :meth:`MapState.set_operating_point`
moves the page's operating point to a grid point of the map (the current model's settings).
"""
from __future__ import annotations

import math
import time
from typing import Optional

import numpy as np
import param

from engine.core.units import convert
from engine.core.validation import InputError
from engine.modal.labels import label_family
from engine.models.parameters import ROTOR_SPEED, parameters_of
from engine.sweep.stability_map import check_axes, check_map_size

from .map_jobs import MAP_MAX_POINTS, PAGE_ROTOR_SPEED_UNIT, WIND_SPEED, MapCancel, MapJob, MapOutcome
from .outcomes import error_text
from .runners import ProcessRunner
from .settings import SCHEDULED_SUFFIX

__all__ = ["MapState", "LEAST_DAMPED", "DAMPING_COLOUR", "FREQUENCY_COLOUR", "axis_choices", "settings_update",
           "model_or_none", "page_values", "track_names"]

#: the "mode" choice showing the least-damped mode at every point
LEAST_DAMPED = "least damped (minimum over modes)"
#: what the colour of the map shows (the engine's map has both grids)
DAMPING_COLOUR = "damping ratio"
FREQUENCY_COLOUR = "frequency"
_GROUPS = ("operating", "anisotropy", "model")


def axis_choices(model_class, fixed=(), model=None) -> dict:
    """Page title -> axis name of the quantities a map of ``model_class`` can vary (the engine's
    :meth:`map_axes` without the parameters ``fixed`` for this form of the model, those without
    effect in ``model`` (the engine's :meth:`relevant`, e.g. the wind speed of the structure only)
    and the model constants, unless fewer than two axes remain; rotor speed once, in rpm)."""
    params = {p.name: p for p in parameters_of(model_class)}
    speed = model_class.rotor_speed_parameter()

    def usable(a):
        if a.name == ROTOR_SPEED:
            return True
        return (a.parameter not in fixed and (speed is None or a.parameter != speed.name)
                and (model is None or model.relevant(params[a.parameter])))

    usable_axes = [a for a in model_class.map_axes() if usable(a)]
    plain = [a for a in usable_axes if a.name == ROTOR_SPEED or params[a.parameter].group in _GROUPS]
    return {a.caption(PAGE_ROTOR_SPEED_UNIT if a.name == ROTOR_SPEED else None): a.name
            for a in (plain if len(plain) >= 2 else usable_axes)}


def settings_update(settings, axis: str, value: float) -> dict:
    """Settings values (names of ``settings``) that put map axis ``axis`` at ``value`` (page units)."""
    cls = settings.model_class
    names = set(settings.setting_names())
    if axis == ROTOR_SPEED:
        p = cls.rotor_speed_parameter()
        if f"{p.name}_rpm" in names:
            return {f"{p.name}_rpm": float(value)}
        axis = p.name
    if axis + SCHEDULED_SUFFIX in names:
        return {axis + SCHEDULED_SUFFIX: False, axis: float(value)}
    return {axis: float(value)}


class MapState(param.Parameterized):
    """Settings and outcome of the stability map of one session (module docstring)."""

    x_axis = param.Selector(default=None, objects=[], check_on_set=True, allow_None=True, label="Horizontal axis",
                            doc="Quantity along x.")
    x_min = param.Number(default=4.0, label="x from", doc="Lowest value along x.")
    x_max = param.Number(default=24.0, label="x to", doc="Highest value along x.")
    x_points = param.Integer(default=6, bounds=(2, 40), label="x points", doc="Grid points along x.")
    y_axis = param.Selector(default=None, objects=[], check_on_set=True, allow_None=True, label="Vertical axis",
                            doc="Quantity along y.")
    y_min = param.Number(default=0.0, label="y from", doc="Lowest value along y.")
    y_max = param.Number(default=0.5, label="y to", doc="Highest value along y.")
    y_points = param.Integer(default=4, bounds=(2, 25), label="y points", doc="Grid points along y.")
    mode = param.Selector(default=LEAST_DAMPED, objects=[LEAST_DAMPED], label="Mode shown",
                          doc="One tracked mode, or the least-damped mode at every point.")
    colour = param.Selector(default=DAMPING_COLOUR, objects=[DAMPING_COLOUR, FREQUENCY_COLOUR], label="Colour",
                            doc="What the colour and the contour lines show: the damping ratio (%) or the "
                                "frequency (Hz) of the mode shown.")

    outcome = param.Parameter(default=None, precedence=-1, doc="MapOutcome (complete or partial).")
    running = param.Boolean(default=False, precedence=-1)
    progress = param.Number(default=0.0, bounds=(0.0, 1.0), precedence=-1)
    error = param.String(default="", precedence=-1)
    note = param.String(default="", precedence=-1)

    #: the settings (shareable in the page URL, with :attr:`URL_PREFIX`: ``map_x_points=6``); the
    #: mode shown is not one: its choices are the tracks of a computed map
    SETTINGS = ("x_axis", "x_min", "x_max", "x_points", "y_axis", "y_min", "y_max", "y_points", "colour")
    URL_PREFIX = "map_"

    #: least time between two partial maps on the page, s
    PARTIAL_INTERVAL = 0.5

    def __init__(self, app_state, **params):
        self.app_state = app_state
        self._requests = 0
        super().__init__(**params)
        self.model_changed()
        app_state.param.watch(lambda *e: self.model_changed(), ["model"])
        self.param.watch(lambda *e: self._axis_changed("x", e), ["x_axis", "x_min", "x_max"])
        self.param.watch(lambda *e: self._axis_changed("y", e), ["y_axis", "y_min", "y_max"])

    # ---- axes --------------------------------------------------------------------------------------
    def _model_class(self):
        return self.app_state.entry.model_class

    def model_changed(self):
        """Offer the current model's axes (default: its first sweep axis along x, its first
        anisotropy parameter along y)."""
        cls = self._model_class()
        model = model_or_none(self.app_state)
        choices = axis_choices(cls, self.app_state.entry.fixed, model) if cls is not None else {}
        names = list(choices.values())
        self._titles = {v: k for k, v in choices.items()}
        self.param.x_axis.objects = names
        self.param.y_axis.objects = names
        if not names:
            return
        groups = {p.name: p.group for p in parameters_of(cls)}
        first = next((a.name for a in self.app_state.entry.sweep_axes if a.name in names), names[0])
        aniso = [n for n in names if groups.get(cls.map_axis(n).parameter) == "anisotropy" and n != first]
        with param.parameterized.discard_events(self):
            self.x_axis, self.y_axis = first, (aniso or [n for n in names if n != first])[0]
        self._default_range("x")
        self._default_range("y")

    def _axis_changed(self, which: str, events):
        """A new axis gets its default range, unless the range changed with it (a link sets both)."""
        names = {e.name for e in events}
        if f"{which}_axis" in names and not names & {f"{which}_min", f"{which}_max"}:
            self._default_range(which)

    def title(self, axis: str) -> str:
        return self._titles.get(axis, axis)

    def unit(self, axis: Optional[str]) -> str:
        """The page unit of map axis ``axis`` (the engine's axis unit; rpm for the rotor speed)."""
        cls = self._model_class()
        if axis is None or cls is None:
            return ""
        return PAGE_ROTOR_SPEED_UNIT if axis == ROTOR_SPEED else cls.map_axis(axis).unit

    def _default_range(self, which: str):
        """A range around the current setting (rotor speed and wind speed: the sweep's default)."""
        axis = getattr(self, f"{which}_axis")
        cls = self._model_class()
        if axis is None or cls is None:
            return
        sweep = next((a for a in self.app_state.entry.sweep_axes if a.name == axis), None)
        if sweep is not None:
            lo, hi, _ = sweep.default
        else:
            parameter = cls.map_axis(axis).parameter
            p = next(p for p in parameters_of(cls) if p.name == parameter)
            settings = self.app_state.current
            value = float(getattr(settings, axis, p.default if not isinstance(p.default, tuple) else p.default[0]))
            step = p.step or max(abs(value), 1.0) / 100
            lo, hi = value - 10 * step, value + 10 * step
            if p.bounds is not None:
                lo, hi = max(lo, p.bounds[0]), min(hi, p.bounds[1])
            if p.positive and lo <= 0:
                lo = step
        self.param.update({f"{which}_min": float(lo), f"{which}_max": float(hi)})

    # ---- requests ------------------------------------------------------------------------------------
    def _job(self) -> MapJob:
        model = self.app_state.engine_model()
        if model is None:
            raise InputError("a stability map needs a model with parameters (not uploaded files)")
        check_axes(model, self.x_axis, self.y_axis)   # the engine's checks, before the job is sent
        check_map_size(self.x_points, self.y_points, MAP_MAX_POINTS)
        runner = self.app_state.runner
        executor = runner.executor("map") if isinstance(runner, ProcessRunner) else None
        return MapJob(model, self.app_state.method, (self.x_axis, self.x_min, self.x_max, self.x_points),
                      (self.y_axis, self.y_min, self.y_max, self.y_points), executor=executor,
                      max_in_flight=self.app_state.sweep_in_flight, partial=self._partial_receiver(self._requests + 1))

    def compute(self):
        """Compute the map of the current settings (a running one is superseded)."""
        try:
            job = self._job()
        except InputError as exc:
            self.param.update(error=error_text(exc), running=False)
            return
        self._requests += 1
        self.param.update(error="", note="", running=True, progress=0.0, outcome=None)
        self.app_state.runner.submit("map", job, self._apply, self._apply_progress)

    def cancel(self):
        """Stop the running map (its queued points are cancelled; the rows so far stay)."""
        if not self.running:
            return
        self._requests += 1
        self.param.update(running=False, note="Map cancelled: the rows computed so far are shown.")
        self.app_state.runner.submit("map", MapCancel(), lambda outcome: None)

    def _partial_receiver(self, request: int):
        deliver = getattr(self.app_state.runner, "deliver", None)
        last = [-math.inf]

        def receive(diagram):
            now = time.monotonic()
            if now - last[0] < self.PARTIAL_INTERVAL:
                return
            last[0] = now
            outcome = diagram()

            def apply():
                if request == self._requests and self.running:
                    self.outcome = outcome
            deliver(apply) if deliver is not None else apply()

        return receive

    def _apply(self, outcome: MapOutcome):
        if outcome.cancelled:
            return
        with param.parameterized.batch_call_watchers(self):
            self.error = outcome.error
            if outcome.map is not None:
                self.outcome = outcome
                self.note = f"Map of {outcome.total} points in {outcome.seconds:.1f} s."
            self.progress = 1.0
            self.running = False

    def _apply_progress(self, fraction: float):
        if self.running:
            self.progress = float(min(max(fraction, 0.0), 1.0))

    # ---- reading the map --------------------------------------------------------------------------
    @property
    def map(self):
        return self.outcome.map if self.outcome is not None else None

    def mode_choices(self) -> list:
        """:data:`LEAST_DAMPED` and the tracks of the map (hidden labels, the aero lag modes, left out)."""
        m = self.map
        if m is None:
            return [LEAST_DAMPED]
        hidden = () if self.app_state.show_hidden_modes else self.app_state.entry.hidden_labels
        return [LEAST_DAMPED] + [name for t, name in enumerate(track_names(m.labels))
                                 if label_family(m.labels[t]) not in hidden]

    def x_values(self) -> np.ndarray:
        """Grid values along x in page units (rpm for the rotor speed)."""
        return page_values(self.map.x)

    def y_values(self) -> np.ndarray:
        return page_values(self.map.y)

    def set_operating_point(self, x: float, y: float) -> Optional[tuple]:
        """Move the page's operating point to the map's grid point nearest to ``(x, y)`` (page
        units); returns that point, or None without a map. Along a wind-speed axis the rotor speed
        and pitch follow the schedule, as in the map."""
        m, settings = self.map, self.app_state.current
        if m is None or settings is None or x is None or y is None:
            return None
        xs, ys = self.x_values(), self.y_values()
        px, py = float(xs[int(np.argmin(np.abs(xs - x)))]), float(ys[int(np.argmin(np.abs(ys - y)))])
        update = {}
        if WIND_SPEED in (m.x.name, m.y.name):
            update.update({n: True for n in settings.setting_names() if n.endswith(SCHEDULED_SUFFIX)})
        update.update(settings_update(settings, m.x.name, px))
        update.update(settings_update(settings, m.y.name, py))
        settings.param.update(update)
        return px, py


def model_or_none(app_state):
    """The engine model of the page's settings, or None when they are invalid."""
    try:
        return app_state.engine_model()
    except InputError:
        return None


def track_names(labels) -> list:
    """Unique names of the tracks: a repeated label gets `` (2)``, `` (3)`` ..."""
    seen, out = {}, []
    for label in labels:
        seen[label] = seen.get(label, 0) + 1
        out.append(label if seen[label] == 1 else f"{label} ({seen[label]})")
    return out


def page_values(axis) -> np.ndarray:
    """The grid values of an engine map axis in page units (the rotor speed in rpm)."""
    return convert(axis.values, axis.unit, PAGE_ROTOR_SPEED_UNIT) if axis.name == ROTOR_SPEED else axis.values
