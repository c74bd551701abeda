"""Per-model settings objects generated from the engine's parameter declarations (no panel).

:func:`settings_class` turns a model class (a frozen dataclass of
:func:`engine.models.parameters.parameter` fields) into a :class:`ModelSettings` subclass with one
``param`` parameter per declared field, so adding a field to a model adds a dashboard control and
the value reaches the model without touching the app:

========================  =====================================================================
declaration kind          settings parameters
========================  =====================================================================
``float``                 ``param.Number`` (bounds, step, doc, label with unit)
``int``                   ``param.Integer``
``bool``                  ``param.Boolean``
``per_blade``             one ``param.Number`` per blade: ``<name>_1`` ... ``<name>_B``
``optional_float``        ``param.Number`` ``<name>`` and ``param.Boolean`` ``<name>_scheduled``
                          (on: ``None`` reaches the model, "from the operating schedule")
``text``                  not shown: the turbine is chosen in the page's model menu, a file
                          path of the server is never set from a page (see below)
========================  =====================================================================

The turbine (``text`` with choices) is not a control of the form: every turbine is an entry of
the model menu of its own (NREL 5-MW, IEA 15-MW, the session's uploaded deck: :mod:`app.models`,
:mod:`app.deck_upload`), with the turbine fixed in its settings class. A turbine changes the
slider ranges, the default operating point, the sweep axes and their ranges, the mode vocabulary
and the description: all of them are the model entry's, so a change of turbine is a change of
model (one menu, one place in the page address), not a field inside one form.

The rotor-speed parameter (role ``rotor_speed``) declared in rad/s is shown in rpm as
``<name>_rpm`` (the dashboard's Campbell axis is in rpm; :mod:`engine.core.units` converts).

:meth:`ModelSettings.model` builds the engine model (bad values raise the engine's InputError,
which names the parameter and its range); :meth:`ModelSettings.controls` lists what the page
shows, in declaration order, each with its declaration (group, relevance).
"""
from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass
from typing import ClassVar, Optional

import param

from engine.core.units import rad_s_to_rpm, rpm_to_rad_s
from engine.core.validation import InputError
from engine.models.parameters import ROTOR_SPEED, Parameter, parameters_of

__all__ = ["Control", "ModelSettings", "settings_class", "ordered_controls", "GROUPS", "SCHEDULED_SUFFIX"]

#: suffix of the "from the schedule" toggle of an optional parameter
SCHEDULED_SUFFIX = "_scheduled"


@dataclass(frozen=True)
class Control:
    """One settings parameter shown on the page.

    Attributes
    ----------
    name : str
        Name of the settings parameter (``wind_speed``, ``blade_stiffness_factors_2``, ``rpm_scheduled``).
    parameter : Parameter
        The engine declaration it comes from (group, unit, ``relevant_when``).
    widget : str
        ``slider``, ``int_slider``, ``input`` (number box), ``checkbox``.
    toggles : str
        For a "from the schedule" checkbox: the number it replaces (disabled while checked).
    """

    name: str
    parameter: Parameter
    widget: str
    toggles: str = ""


def _is_rpm_display(p: Parameter) -> bool:
    return p.role == ROTOR_SPEED and p.unit == "rad/s"


def _display_name(p: Parameter) -> str:
    return f"{p.name}_rpm" if _is_rpm_display(p) else p.name


def _bounds(p: Parameter):
    if p.bounds is None:
        return None
    lo, hi = (float(b) for b in p.bounds)
    if _is_rpm_display(p):
        lo, hi = rad_s_to_rpm(lo), rad_s_to_rpm(hi)
    return lo, hi


def _number(p: Parameter, default, label: str, doc: str, sweep_hi: Optional[float], **extra):
    bounds = _bounds(p)
    step = p.step
    unit = p.unit
    softbounds = None
    if _is_rpm_display(p):
        default = rad_s_to_rpm(default)
        step, unit = 0.1, "rpm"
        doc = f"{doc} In rpm on the page (1 rpm = 2 pi/60 rad/s)."
        if sweep_hi is not None and bounds is not None:
            softbounds = (bounds[0], min(bounds[1], float(sweep_hi)))
    title = f"{label} ({unit})" if unit and unit != "-" else label
    inclusive = (not p.positive, True)
    if p.kind == "int":
        return param.Integer(default=int(default), bounds=bounds and tuple(int(b) for b in bounds), doc=doc,
                             label=title, **extra)
    return param.Number(default=float(default), bounds=bounds, softbounds=softbounds, step=step, doc=doc,
                        label=title, inclusive_bounds=inclusive, **extra)


def _widget(p: Parameter, bounds) -> str:
    if p.kind == "bool":
        return "checkbox"
    if p.group == "constants" or bounds is None or not all(math.isfinite(b) for b in bounds):
        return "input"
    return "int_slider" if p.kind == "int" else "slider"


class ModelSettings(param.Parameterized):
    """Settings of one model of the dashboard (subclasses are generated by :func:`settings_class`)."""

    model_class: ClassVar[type] = None
    #: model arguments fixed for this form of the model (the structure-only turbine: aero=False)
    fixed: ClassVar[dict] = {}
    _controls: ClassVar[tuple] = ()

    @classmethod
    def controls(cls) -> tuple:
        """The :class:`Control` of every declared parameter that is not fixed, in declaration order."""
        return cls._controls

    @classmethod
    def setting_names(cls) -> tuple:
        """Names of every settings parameter (the page URL keys)."""
        return tuple(c.name for c in cls._controls)

    def arguments(self) -> dict:
        """Keyword arguments of the engine model: declared name -> value (rpm converted to rad/s,
        per-blade tuples assembled, ``None`` for scheduled optional values)."""
        out = dict(self.fixed)
        for p in parameters_of(self.model_class):
            if p.name in self.fixed or p.kind == "text":
                continue
            name = _display_name(p)
            if p.kind == "per_blade":
                out[p.name] = tuple(float(getattr(self, f"{p.name}_{j}"))
                                    for j in range(1, self.model_class.N_BLADES + 1))
            elif p.kind == "optional_float":
                out[p.name] = None if getattr(self, p.name + SCHEDULED_SUFFIX) else float(getattr(self, name))
            elif _is_rpm_display(p):
                out[p.name] = rpm_to_rad_s(getattr(self, name))
            elif p.kind == "bool":
                out[p.name] = bool(getattr(self, name))
            else:
                out[p.name] = getattr(self, name)
        return out

    def model(self):
        """The engine model of these settings (InputError from the engine on bad values)."""
        return self.model_class(**self.arguments())

    def relevant(self, control: Control, model=None) -> bool:
        """Whether ``control`` has an effect with the current values: the engine model of these
        settings (``model``, else built now) decides (:meth:`ModelBase.relevant`, its
        ``relevant_when`` may depend on several values); shown when the model cannot be built."""
        if not control.parameter.relevant_when:
            return True
        if model is None:
            try:
                model = self.model()
            except InputError:
                return True
        return model.relevant(control.parameter)

    def relevance(self) -> dict:
        """Control name -> :meth:`relevant`, for every control (the engine model built once)."""
        try:
            model = self.model()
        except InputError:
            return {c.name: True for c in self._controls}
        return {c.name: self.relevant(c, model) for c in self._controls}

    def follow_schedule(self):
        """Show the resolved value (``operating_<name>`` of the model) in every optional number
        whose "from the schedule" toggle is on; nothing when the model cannot be built."""
        toggled = [c for c in self._controls if c.toggles and getattr(self, c.name)]
        if not toggled:
            return
        try:
            model = self.model()
        except InputError:
            return
        values = {}
        for c in toggled:
            value = getattr(model, f"operating_{c.toggles}", None)
            if value is not None:
                values[c.toggles] = round(float(value), 4)
        self.param.update(values)


def settings_class(model_class: type, fixed: Optional[dict] = None, presets: Optional[dict] = None,
                   name: str = "") -> type:
    """A :class:`ModelSettings` subclass for ``model_class``.

    ``fixed``: model arguments not shown (they stay at these values); ``presets``: page defaults
    that differ from the engine's (declared name -> value, e.g. an isotropic start).
    """
    fixed = dict(fixed or {})
    presets = dict(presets or {})
    sweep_hi = next((a.default[1] for a in model_class.SWEEP_AXES if a.name == ROTOR_SPEED), None)
    try:
        narrow = model_class(**fixed).interface_bounds()
    except InputError:
        narrow = {}
    attrs: dict = {}
    controls = []
    for p in parameters_of(model_class):
        if p.name in fixed:
            continue
        if p.name in narrow and p.kind in ("float", "optional_float"):
            p = dataclasses.replace(p, bounds=tuple(float(b) for b in narrow[p.name]))
        default = presets.get(p.name, p.default)
        label = p.label or p.name.replace("_", " ")
        doc = p.doc
        if p.kind == "text":
            continue  # the turbine: the model menu (module docstring); a path: never from a page
        if p.kind == "bool":
            attrs[p.name] = param.Boolean(default=bool(default), doc=doc, label=label)
            controls.append(Control(p.name, p, "checkbox"))
        elif p.kind == "per_blade":
            for j, v in enumerate(tuple(default), start=1):
                n = f"{p.name}_{j}"
                attrs[n] = _number(p, v, f"{label}: blade {j}", doc, sweep_hi)
                controls.append(Control(n, p, _widget(p, p.bounds)))
        elif p.kind == "optional_float":
            scheduled = default is None
            number = default if default is not None else _resolved(model_class, fixed, p)
            attrs[p.name] = _number(p, number, label, doc, sweep_hi)
            toggle = p.name + SCHEDULED_SUFFIX
            attrs[toggle] = param.Boolean(default=scheduled, label=f"{label} from the schedule",
                                          doc=f"{label}: take it from the operating schedule (uncheck to set it).")
            controls.append(Control(toggle, p, "checkbox", toggles=p.name))
            controls.append(Control(p.name, p, _widget(p, p.bounds)))
        else:
            n = _display_name(p)
            attrs[n] = _number(p, default, label, doc, sweep_hi)
            controls.append(Control(n, p, _widget(p, p.bounds)))
    attrs.update(model_class=model_class, fixed=fixed, _controls=tuple(controls))
    cls = type(name or f"{model_class.__name__}Settings", (ModelSettings,), attrs)
    return cls


def _resolved(model_class, fixed, p: Parameter) -> float:
    """The default model's resolved value of optional parameter ``p`` (``operating_<name>``), else
    the lower bound."""
    try:
        value = getattr(model_class(**fixed), f"operating_{p.name}", None)
    except InputError:
        value = None
    if value is None:
        return float(p.bounds[0]) if p.bounds else 0.0
    return round(float(value), 4)


#: order of the control groups on the page (declaration order within a group)
GROUPS = ("turbine", "operating", "anisotropy", "model", "constants")


def ordered_controls(settings_cls) -> list:
    """The controls of a settings class in page order: by :data:`GROUPS`, then declaration order."""
    rank = {g: i for i, g in enumerate(GROUPS)}
    controls = list(settings_cls.controls())
    return sorted(controls, key=lambda c: rank.get(c.parameter.group, len(GROUPS)))
