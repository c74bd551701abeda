"""Model parameters declared once: unit, bounds, default and documentation on the model's own fields.

Every model is a frozen dataclass whose user-settable fields are declared with :func:`parameter`::

    @dataclass(frozen=True)
    class FlapwiseModel(ModelBase):
        NAME: ClassVar[str] = "flapwise"
        rotor_speed: float = parameter(1.4, unit="rad/s", bounds=(0.0, 50.0), role="rotor_speed",
                                       label="Rotor speed", doc="Mean rotor speed Omega.")

The declaration (:class:`Parameter`, found by :func:`parameters_of`) is the single source from
which the command line (``engine.cli``) generates its options and the dashboard (``app``) its
controls, and from which :meth:`ModelBase.validate_parameters` checks every value (which parameter,
which range). Adding a field with :func:`parameter` to a model makes it appear in both.

Kinds (:attr:`Parameter.kind`, inferred from the default unless given):

- ``float``, ``int``, ``bool``;
- ``per_blade``: a tuple of one float per blade (``blade_stiffness_factors``);
- ``optional_float``: a float or ``None`` (``None`` means "from the operating schedule");
- ``text``: a string (the turbine's name or deck path); ``choices`` lists the values an interface
  offers (a page offers only those; the command line and the API also take other values, which the
  model checks, e.g. a deck path). A ``text`` parameter without ``choices`` (a file path) is set on
  the command line and in the API only, not on a page.

``isotropic`` gives the value of the parameter that removes its anisotropy (``0.0`` for shear,
``False`` for gravity, ``"mean"`` for a per-blade tuple): :meth:`ModelBase.isotropic_reference` is
the same operating point with every such parameter set to it. ``relevant_when`` names a boolean
attribute of the model, a declared boolean parameter or a property, that must be true for the
parameter to mean anything: ``"aero"`` for the shear exponent (nothing without aerodynamics), or a
property when it depends on more than one value (the turbine's ``uses_wind_speed``: the wind speed
sets the inflow, or the scheduled rotor speed and pitch; structure only with both set by hand, it
means nothing). :meth:`ModelBase.relevant` evaluates it on a model instance; interfaces then
neither require nor show the parameter. A model may describe, in :attr:`ModelBase.CONDITIONS`, when
such a property is false (for the messages of the interfaces).
"""
from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass
from typing import Any, ClassVar, Optional

from engine.core.naming import option_name
from engine.core.units import rad_s_to_rpm
from engine.core.validation import InputError, check_finite, require

__all__ = ["Parameter", "parameter", "parameters_of", "ModelBase", "SweepAxis", "ROTOR_SPEED"]

#: role of the parameter that sets the rotor speed (rad/s or rpm); the sweep axis ``rotor_speed``
ROTOR_SPEED = "rotor_speed"

_KINDS = ("float", "int", "bool", "per_blade", "optional_float", "text")
#: longest value of a ``text`` parameter
MAX_TEXT_LENGTH = 4096


@dataclass(frozen=True)
class Parameter:
    """Declaration of one model parameter (see the module docstring).

    Attributes
    ----------
    name : str
        Field name in the model dataclass (``shear_exponent``); CLI flag ``--shear-exponent``.
    default : object
    kind : str
        One of ``float``, ``int``, ``bool``, ``per_blade``, ``optional_float``.
    unit : str
        SI or customary unit of the value (``m/s``, ``rpm``, ``deg``, ``kg``, ``rad/s``, ``-``).
    bounds : tuple or None
        Inclusive (low, high) for numbers (each entry of a per-blade tuple); None: any finite value.
    doc : str
        One or two sentences: what it is and what it does to the rotor (CLI help, dashboard tooltip).
    label : str
        Short title (dashboard control), without unit.
    step : float or None
        Natural increment of a slider.
    role : str
        ``rotor_speed`` for the parameter that sets the rotor speed, else ``""``.
    isotropic : object
        Value removing this parameter's anisotropy (``"mean"`` for per-blade tuples); None: the
        parameter does not break the rotor's symmetry.
    relevant_when : str
        Name of a boolean attribute of the model (a declared boolean parameter or a property) that
        must be true for this one to have an effect, or ``""``.
    group : str
        ``operating``, ``anisotropy``, ``model`` (model configuration) or ``constants`` (physical
        constants of a reference model; advanced).
    positive : bool
        The value must be > 0 (strict lower bound; ``bounds[0]`` is then not attained).
    choices : tuple of str
        ``text`` parameters: the values an interface offers (module docstring).
    """

    name: str
    default: Any
    kind: str
    unit: str = ""
    bounds: Optional[tuple] = None
    doc: str = ""
    label: str = ""
    step: Optional[float] = None
    role: str = ""
    isotropic: Any = None
    relevant_when: str = ""
    group: str = "operating"
    positive: bool = False
    choices: tuple = ()

    @property
    def flag(self) -> str:
        """Command-line flag, ``--shear-exponent``."""
        return "--" + option_name(self.name)

    @property
    def title(self) -> str:
        """Label with unit, ``Wind speed (m/s)``."""
        label = self.label or self.name.replace("_", " ")
        return f"{label} ({self.unit})" if self.unit and self.unit != "-" else label

    def check(self, value, n_blades: int = 3):
        """``value`` validated and normalised (float, bool, tuple); InputError names the parameter
        and the allowed range."""
        if self.kind == "bool":
            require(isinstance(value, (bool, int)) and value in (0, 1, True, False),
                    f"{self.name} must be true or false, got {value!r}")
            return bool(value)
        if self.kind == "optional_float" and value is None:
            return None
        if self.kind == "text":
            require(isinstance(value, str), f"{self.name} must be text, got {value!r}")
            require(len(value) <= MAX_TEXT_LENGTH and "\x00" not in value,
                    f"{self.name} must be at most {MAX_TEXT_LENGTH} characters without NUL")
            return value
        if self.kind == "per_blade":
            try:
                values = tuple(value)
            except TypeError:
                raise InputError(f"{self.name} needs {n_blades} values (one per blade), got {value!r}") from None
            require(len(values) == n_blades,
                    f"{self.name} needs {n_blades} values (one per blade), got {len(values)}")
            return tuple(self._check_number(f"{self.name}[{j}]", v) for j, v in enumerate(values, start=1))
        number = self._check_number(self.name, value)
        if self.kind == "int":
            require(float(number).is_integer(), f"{self.name} must be an integer, got {value!r}")
            return int(number)
        return number

    def _check_number(self, name: str, value) -> float:
        if isinstance(value, bool):
            raise InputError(f"{name} must be a number, got {value!r}")
        x = check_finite(name, value)
        unit = f" {self.unit}" if self.unit and self.unit != "-" else ""
        if self.positive:
            require(x > 0, f"{name} must be > 0{unit}, got {x!r}")
        if self.bounds is not None:
            lo, hi = self.bounds
            require(lo <= x <= hi, f"{name} must be in [{lo:g}, {hi:g}]{unit}, got {x!r}")
        return x

    def isotropic_value(self, value):
        """The value of this parameter in the isotropic reference (``value`` when it has none)."""
        if self.isotropic is None:
            return value
        if self.isotropic == "mean":
            mean = math.fsum(value) / len(value)
            return tuple(mean for _ in value)
        return self.isotropic


def _infer_kind(default) -> str:
    if isinstance(default, bool):
        return "bool"
    if isinstance(default, int):
        return "int"
    if isinstance(default, tuple):
        return "per_blade"
    if default is None:
        return "optional_float"
    if isinstance(default, str):
        return "text"
    return "float"


def parameter(default, *, kind: str = "", **declaration):
    """A dataclass field carrying its :class:`Parameter` declaration (keyword arguments of
    :class:`Parameter` except ``name``, which is the field's)."""
    kind = kind or _infer_kind(default)
    require(kind in _KINDS, f"parameter kind must be one of {', '.join(_KINDS)}, got {kind!r}")
    decl = dict(declaration, default=default, kind=kind)
    return dataclasses.field(default=default, metadata={"parameter": decl})


def parameters_of(model) -> tuple:
    """The :class:`Parameter` declarations of a model class or instance, in field order."""
    cls = model if isinstance(model, type) else type(model)
    out = []
    for f in dataclasses.fields(cls):
        decl = f.metadata.get("parameter")
        if decl is not None:
            out.append(Parameter(name=f.name, **decl))
    return tuple(out)


@dataclass(frozen=True)
class SweepAxis:
    """A quantity a Campbell sweep (or a stability map) can vary.

    ``name`` is ``rotor_speed`` (rad/s internally, shown in ``unit``) or the name of a model
    parameter, or ``<parameter>_<j>`` for blade ``j``'s entry of a per-blade parameter; ``default``
    is the (start, stop, count) the interfaces offer, in ``unit``. ``parameter`` is the declared
    parameter the axis sets (the rotor-speed parameter for ``rotor_speed``, ``blade_stiffness_factors``
    for ``blade_stiffness_factors_1``) and ``blade`` the blade number of a per-blade entry (else None);
    :meth:`ModelBase.map_axes` fills both.
    """

    name: str
    unit: str
    default: tuple
    title: str = ""
    parameter: str = ""
    blade: Optional[int] = None

    @property
    def option(self) -> str:
        """The CLI's name of the axis (``rotor-speed``, ``blade-stiffness-factors-1``)."""
        return option_name(self.name)

    def caption(self, unit: Optional[str] = None) -> str:
        """The axis in words with its unit (``unit``, default its own): ``"Rotor speed (rpm)"``,
        ``"Blade stiffness factor, blade 1"`` (no unit for a dimensionless one)."""
        title = self.title or self.name.replace("_", " ")
        title = title[:1].upper() + title[1:]
        unit = self.unit if unit is None else unit
        return f"{title} ({unit})" if unit and unit != "-" else title


def _blade_component(params: dict, axis: str, n_blades: int):
    """``(name, j)`` when ``axis`` is ``<name>_<j>`` of a per-blade parameter ``name`` (1 <= j <=
    n_blades), else None."""
    name, _, j = axis.rpartition("_")
    p = params.get(name)
    if p is None or p.kind != "per_blade" or not j.isdigit():
        return None
    require(1 <= int(j) <= n_blades, f"{axis}: blade number must be in [1, {n_blades}], got {j}")
    return name, int(j)


class ModelBase:
    """Common behaviour of the engine's models (frozen dataclasses with :func:`parameter` fields).

    Class attributes a model sets: ``NAME`` (the CLI ``--model`` name), ``TITLE``, ``DESCRIPTION``,
    ``SWEEP_AXES`` (tuple of :class:`SweepAxis`, the first the default), ``N_BLADES``, and
    ``CONDITIONS``: property named by a ``relevant_when`` -> when it is false, in words
    (``"without aerodynamics when rpm and pitch are both set"``).
    A model implements ``system() -> PeriodicSystem`` at its own operating point.
    """

    NAME: ClassVar[str] = ""
    TITLE: ClassVar[str] = ""
    DESCRIPTION: ClassVar[str] = ""
    SWEEP_AXES: ClassVar[tuple] = ()
    N_BLADES: ClassVar[int] = 3
    CONDITIONS: ClassVar[dict] = {}

    # ---------------------------------------------------------------------------------------------
    def validate_parameters(self):
        """Check and normalise every declared parameter in place (call from ``__post_init__``)."""
        for p in parameters_of(self):
            object.__setattr__(self, p.name, p.check(getattr(self, p.name), self.N_BLADES))

    def interface_bounds(self) -> dict:
        """Ranges an interface offers in this configuration where they are narrower than the
        declared bounds (parameter name -> (low, high), e.g. the turbine's ice mass up to about
        its blade mass); empty by default."""
        return {}

    def parameter_values(self) -> dict:
        """Declared parameter name -> value (JSON-serialisable: tuples become lists)."""
        return {p.name: list(v) if isinstance(v := getattr(self, p.name), tuple) else v for p in parameters_of(self)}

    @classmethod
    def rotor_speed_parameter(cls) -> Optional[Parameter]:
        """The declaration with role ``rotor_speed`` (unit rad/s or rpm), or None (no rotor speed)."""
        return next((p for p in parameters_of(cls) if p.role == ROTOR_SPEED), None)

    def relevant(self, p: Parameter) -> bool:
        """Whether parameter ``p`` has an effect in this configuration (its ``relevant_when``
        attribute or property of this model is true)."""
        return not p.relevant_when or bool(getattr(self, p.relevant_when))

    @property
    def is_isotropic(self) -> bool:
        """No declared parameter breaks the rotor's symmetry (models may refine this)."""
        return self.isotropic_reference() is None

    def isotropic_reference(self):
        """The same operating point with every anisotropy parameter at its isotropic value (only
        those that have an effect here), or None when this model is isotropic already."""
        changes = {}
        for p in parameters_of(self):
            if p.isotropic is None or not self.relevant(p):
                continue
            value = getattr(self, p.name)
            iso = p.isotropic_value(value)
            if iso != value:
                changes[p.name] = iso
        return dataclasses.replace(self, **changes) if changes else None

    def at(self, axis: str, value: float):
        """This model at sweep value ``value`` of ``axis`` (rad/s for ``rotor_speed``, else the
        parameter's own unit); ``<name>_<j>`` is blade ``j``'s entry of a per-blade parameter
        (``blade_stiffness_factors_1``), the other blades keep theirs."""
        if axis == ROTOR_SPEED:
            p = self.rotor_speed_parameter()
            require(p is not None, f"model {self.NAME!r} has no rotor-speed parameter")
            v = rad_s_to_rpm(value) if p.unit == "rpm" else float(value)
            return dataclasses.replace(self, **{p.name: v})
        params = {p.name: p for p in parameters_of(self)}
        component = _blade_component(params, axis, self.N_BLADES)
        if component is not None:
            name, j = component
            values = list(getattr(self, name))
            values[j - 1] = value
            return dataclasses.replace(self, **{name: tuple(values)})
        require(axis in params, f"model {self.NAME!r} has no parameter {axis!r}; parameters: {', '.join(params)}")
        return dataclasses.replace(self, **{axis: value})

    @classmethod
    def map_axes(cls) -> tuple:
        """Every continuous quantity a sweep or a stability map can vary (:class:`SweepAxis`, the
        ``default`` range empty): ``rotor_speed`` in rad/s (when the model has a rotor speed),
        every float parameter in its unit, and each blade's entry of a per-blade parameter
        (``blade_stiffness_factors_1`` ...). Booleans and integers (configuration) are not axes."""
        axes = []
        speed = cls.rotor_speed_parameter()
        if speed is not None:
            axes.append(SweepAxis(ROTOR_SPEED, "rad/s", (), "rotor speed", parameter=speed.name))
        for p in parameters_of(cls):
            if p.name == ROTOR_SPEED:
                continue  # the axis above
            label = p.label or p.name.replace("_", " ")
            if p.kind in ("float", "optional_float"):
                axes.append(SweepAxis(p.name, p.unit, (), label, parameter=p.name))
            elif p.kind == "per_blade":
                axes.extend(SweepAxis(f"{p.name}_{j}", p.unit, (), f"{label}, blade {j}", parameter=p.name, blade=j)
                            for j in range(1, cls.N_BLADES + 1))
        return tuple(axes)

    @classmethod
    def map_axis(cls, name: str) -> SweepAxis:
        """The axis of :meth:`map_axes` called ``name`` (or its CLI form, ``blade-stiffness-factors-1``);
        InputError listing the axes (CLI names) when the model has none of that name."""
        key = option_name(str(name).strip()).replace("-", "_")
        axes = cls.map_axes()
        # parameter names may have capitals (the edgewise model's J_t); the CLI form has none
        axis = next((a for a in axes if option_name(a.name).replace("-", "_") == key), None)
        if axis is None:
            raise InputError(f"unknown axis {str(name).strip()!r} for model {cls.NAME!r}; "
                             f"choose one of {', '.join(a.option for a in axes)}")
        return axis

    def schedule_form(self):
        """This model with every optional parameter unset (the turbine's rpm and pitch: from the
        operating schedule): the form a sweep or map along the wind speed varies."""
        unset = {p.name: None for p in parameters_of(self) if p.kind == "optional_float"}
        return dataclasses.replace(self, **unset) if unset else self
