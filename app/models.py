"""Model registry of the dashboard: which controls a model needs and how it is analysed.

A model is a :class:`ModelEntry`: the names of the controls it uses (keys of :data:`CONTROLS`),
how one operating point is analysed (:meth:`ModelEntry.analyze_point`), how a Campbell sweep is
planned (:meth:`ModelEntry.plan_sweep`: a picklable point function and the swept values, so sweeps
can run in worker processes) and ``isotropic_settings(settings)``, the same operating point
without the rotor/inflow anisotropy (or ``None`` when the settings are isotropic already), which
the dashboard overlays as a reference.

Simple models only give ``factory(settings) -> (rotor_speed -> PeriodicSystem)``; the defaults of
:class:`ModelEntry` do the rest. Richer models (the aeroelastic turbine, :mod:`app.model_turbine`;
uploaded OpenFAST linearisations, :mod:`app.model_openfast`) override the hooks. New models are
added with :func:`register_model`; nothing else in the app needs to change.

No panel import here: the registry is plain data used by :mod:`app.state`.
"""
from __future__ import annotations

from dataclasses import dataclass, field
from typing import Callable, Optional

import numpy as np

from engine.core.units import RAD_S_PER_RPM
from engine.methods.registry import PERIODIC_METHODS, analyze
from engine.models import EdgewiseModel, FlapwiseModel
from engine.core.validation import InputError

from .sweep import FactoryPoint, SweepPlan, compact_result

__all__ = ["Control", "CONTROLS", "ModelEntry", "MODEL_REGISTRY", "register_model", "RPM", "PointData", "SystemView",
           "AXIS_TITLES", "ENGINE_METHODS", "DEFAULT_MODEL"]

#: rad/s per rpm
RPM = RAD_S_PER_RPM

#: the engine's methods (every built-in model offers them)
ENGINE_METHODS = ("floquet", "implicit-floquet", "hill", "coleman")

#: sweep axis -> (axis title, unit)
AXIS_TITLES = {"rotor_speed": ("rotor speed", "rpm"), "wind_speed": ("wind speed", "m/s")}


@dataclass(frozen=True)
class Control:
    """One user control: label with unit, tooltip, range and default (param bounds).
    ``kind`` is ``number`` (slider) or ``bool`` (checkbox; stored as 0/1 in the settings)."""

    name: str
    label: str
    unit: str
    tooltip: str
    default: float
    bounds: tuple
    step: float = 0.01
    kind: str = "number"

    @property
    def title(self) -> str:
        return f"{self.label} ({self.unit})" if self.unit else self.label


#: every control the dashboard knows; a model lists the ones it uses (in this order on the page)
CONTROLS = {c.name: c for c in [
    Control("rotor_speed_rpm", "Rotor speed", "rpm",
            "Mean rotor speed Omega of the operating point (the Campbell marker). 1 rpm = 2 pi/60 rad/s. "
            "For the turbine it follows the operating schedule unless 'Operating point from the schedule' "
            "is unchecked.", 12.0, (0.0, 30.0), 0.1),
    Control("wind_speed", "Wind speed", "m/s",
            "Hub-height wind speed V_H of the operating point. The NREL 5-MW schedule covers 3 to 28 m/s "
            "(cut-in 3, rated 11.4, cut-out 25).", 11.4, (0.0, 30.0), 0.1),
    Control("use_schedule", "Operating point from the schedule", "on/off",
            "Take rotor speed and collective pitch from the turbine's operating schedule at the wind speed "
            "(uncheck to set them yourself).", 1.0, (0.0, 1.0), 1.0, kind="bool"),
    Control("pitch_deg", "Blade pitch", "deg",
            "Collective blade pitch angle theta_p (positive to feather); -10 to 90 deg.", 0.0, (-10.0, 90.0), 0.5),
    Control("aero", "Aerodynamics", "on/off",
            "Aeroelastic model (BEM strip loads with Oye dynamic-stall states) or structure only.",
            1.0, (0.0, 1.0), 1.0, kind="bool"),
    Control("shear_exponent", "Wind shear exponent", "-",
            "Power-law shear V(z) = V_H (z/z_H)^a; a = 0 isotropic, 0.2 normal, 0.55 extreme. "
            "Shear makes the rotor anisotropic (periodic coefficients).", 0.0, (0.0, 1.0), 0.01),
    Control("yaw_error_deg", "Yaw error", "deg",
            "Angle between wind and rotor axis, -45 to 45 deg (anisotropic when non-zero).",
            0.0, (-45.0, 45.0), 1.0),
    Control("gravity", "Gravity", "on/off", "Include gravity loads (periodic blade loading, anisotropic).",
            0.0, (0.0, 1.0), 1.0, kind="bool"),
    Control("tilt", "Shaft tilt (5 deg)", "on/off",
            "The NREL 5-MW's 5 deg shaft tilt and the full effect of the tower-top rotation on the inflow "
            "(anisotropic: the blades see a 1P inflow variation). Off: zero tilt, isotropic inflow.",
            0.0, (0.0, 1.0), 1.0, kind="bool"),
    Control("ice_mass", "Ice mass on blade 1", "kg",
            "Added mass distributed along blade 1 (icing / mass unbalance; anisotropic when > 0).",
            0.0, (0.0, 5000.0), 10.0),
    Control("stiffness_factor_1", "Blade 1 stiffness factor", "-",
            "G_1 = F_1 G_b: bending stiffness of blade 1 relative to nominal (1 = nominal; the classic "
            "anisotropic case is 1.1, 0.95, 0.95).", 1.0, (0.5, 1.5), 0.01),
    Control("stiffness_factor_2", "Blade 2 stiffness factor", "-", "G_2 = F_2 G_b, relative to nominal.",
            1.0, (0.5, 1.5), 0.01),
    Control("stiffness_factor_3", "Blade 3 stiffness factor", "-", "G_3 = F_3 G_b, relative to nominal.",
            1.0, (0.5, 1.5), 0.01),
]}


@dataclass(frozen=True)
class PointData:
    """One analysed operating point: the modal result, the system it came from (states, blades:
    whirl table and animation), ``details`` (label -> formatted value, e.g. steady loads) and the
    wind speed in m/s (NaN when the model has none; the marker of a wind-speed Campbell sweep)."""

    result: object
    system: object
    details: dict = field(default_factory=dict)
    wind_speed: float = float("nan")


@dataclass(frozen=True)
class SystemView:
    """What the dashboard keeps of a system (whirl table, animation): its states and blade count.
    The cached results keep this instead of the system itself (a turbine system carries several MB
    of Fourier coefficients)."""

    states: tuple
    n_blades: int

    @classmethod
    def of(cls, system) -> "SystemView":
        return cls(tuple(system.states), int(system.n_blades))

    @classmethod
    def of_result(cls, result) -> "SystemView":
        """From a ModalResult's state descriptions (blades numbered 1..B)."""
        return cls(tuple(result.states), max([s.coordinate.blade or 0 for s in result.states] + [1]))


def _rotor_speed_values(entry, method, lo, hi, n) -> np.ndarray:
    """Rotor speeds of a sweep in rad/s (validated; the periodic methods need Omega > 0)."""
    if not (np.isfinite(lo) and np.isfinite(hi)) or hi <= lo:
        raise InputError(f"sweep range must have max > min, got {lo:g} to {hi:g} rpm")
    if n < 2:
        raise InputError(f"sweep points must be >= 2, got {n}")
    floor = max(entry.min_rpm, 0.1 if method in PERIODIC_METHODS else 0.0)
    lo = max(float(lo), floor)
    if hi <= lo:
        raise InputError(f"sweep max must be > {lo:g} rpm for model {entry.name!r} with method {method!r}")
    return np.linspace(lo, float(hi), int(n)) * RPM


@dataclass(frozen=True)
class ModelEntry:
    """A model the dashboard can analyse.

    Attributes
    ----------
    name, title : str
        Registry key and human-readable name.
    controls : tuple of str
        Keys of :data:`CONTROLS` shown for this model (rotor speed always first).
    factory : callable
        ``settings -> (rotor_speed in rad/s -> PeriodicSystem)`` (used by the default hooks).
    isotropic_settings : callable
        ``settings -> settings`` of the isotropic reference, or ``None`` when isotropic already.
    sweep_defaults : dict
        Sweep axis -> default (min, max, points) of the Campbell sweep (rpm or m/s); the keys are
        the axes the model can sweep, the first is its default axis.
    min_rpm : float
        Smallest rotor speed the model accepts, rpm (the edgewise model is scaled by Omega > 0).
    methods, default_method
        Method names offered for this model and the one chosen when the model is selected.
    point : callable, optional
        ``(settings, rpm, method, source) -> PointData``; default: ``analyze(factory(settings)(Omega))``.
    sweep : callable, optional
        ``(settings, axis, lo, hi, n, method, source) -> SweepPlan``; default: rotor-speed sweep of
        ``factory``.
    sweep_inputs : callable, optional
        ``(settings, axis) -> settings`` a sweep depends on (a wind-speed sweep does not depend on
        the wind speed); default: all settings.
    hidden_labels : tuple of str
        Mode labels hidden unless the user asks for them (the turbine's "aero lag" modes).
    needs_source : bool
        The model analyses a per-session object (uploaded files) given as ``source``.
    description : str
        One paragraph shown in the page.
    geometry : dict
        Local coordinate name -> how the animation draws it (``flap``, ``edge``, ``tilt``, ``yaw``,
        ``tower_ss``, ``tower_fa``, ``azimuth``); names not listed are guessed from their spelling.
    """

    name: str
    title: str
    controls: tuple
    factory: Optional[Callable] = None
    isotropic_settings: Callable = lambda settings: None
    sweep_defaults: dict = field(default_factory=lambda: {"rotor_speed": (1.0, 30.0, 25)})
    min_rpm: float = 0.0
    methods: tuple = ENGINE_METHODS
    default_method: str = "floquet"
    point: Optional[Callable] = None
    sweep: Optional[Callable] = None
    sweep_inputs: Optional[Callable] = None
    hidden_labels: tuple = ()
    needs_source: bool = False
    description: str = ""
    geometry: dict = field(default_factory=dict)
    tower_height: float = 1.0
    rotor_radius: float = 0.6

    @property
    def sweep_axes(self) -> tuple:
        return tuple(self.sweep_defaults)

    def analyze_point(self, settings: dict, rpm: float, method: str, source=None) -> PointData:
        """Modal analysis at one operating point (raises InputError on bad input)."""
        if self.point is not None:
            return self.point(settings, rpm, method, source)
        system = self.factory(settings)(float(rpm) * RPM)
        return PointData(compact_result(analyze(system, method=method)), system)

    def plan_sweep(self, settings: dict, axis: str, lo: float, hi: float, n: int, method: str,
                   source=None) -> SweepPlan:
        """The point function and values of a Campbell sweep along ``axis``."""
        if axis not in self.sweep_defaults:
            raise InputError(f"model {self.name!r} cannot sweep {axis!r}; axes: {', '.join(self.sweep_axes)}")
        if self.sweep is not None:
            return self.sweep(settings, axis, lo, hi, n, method, source)
        speeds = _rotor_speed_values(self, method, lo, hi, n)
        return SweepPlan(FactoryPoint(self.factory(settings)), tuple(speeds), speeds, "rotor_speed")

    def inputs_of_sweep(self, settings: dict, axis: str) -> dict:
        return self.sweep_inputs(settings, axis) if self.sweep_inputs is not None else dict(settings)


MODEL_REGISTRY: dict = {}


def register_model(entry: ModelEntry) -> ModelEntry:
    """Add (or replace) a model of the dashboard."""
    unknown = [c for c in entry.controls if c not in CONTROLS]
    if unknown:
        raise ValueError(f"model {entry.name!r}: unknown controls {unknown}; known: {', '.join(CONTROLS)}")
    if entry.default_method not in entry.methods:
        raise ValueError(f"model {entry.name!r}: default method {entry.default_method!r} not in {entry.methods}")
    MODEL_REGISTRY[entry.name] = entry
    return entry


# --------------------------------------------------------------------------------------------------
# reference models (MODELS.md sections 1 and 2)
def _flapwise_factory(settings: dict):
    factors = tuple(float(settings[f"stiffness_factor_{j}"]) for j in (1, 2, 3))
    return FlapwiseModel(blade_stiffness_factors=factors).system


def _flapwise_isotropic(settings: dict) -> Optional[dict]:
    """Isotropic reference: every blade at the mean stiffness factor (same mean stiffness)."""
    f = [float(settings[f"stiffness_factor_{j}"]) for j in (1, 2, 3)]
    if max(f) - min(f) == 0:
        return None
    mean = float(np.mean(f))
    return {**settings, **{f"stiffness_factor_{j}": mean for j in (1, 2, 3)}}


def _edgewise_factory(settings: dict):
    return EdgewiseModel().system


def _register_reference_models():
    register_model(ModelEntry(
        name="flapwise", title="Flapwise reference model (5 DOF)",
        controls=("rotor_speed_rpm", "stiffness_factor_1", "stiffness_factor_2", "stiffness_factor_3"),
        factory=_flapwise_factory, isotropic_settings=_flapwise_isotropic,
        sweep_defaults={"rotor_speed": (1.0, 30.0, 25)},
        description="Three rigid flap-hinged blades on a tilting and yawing nacelle (MODELS.md section 1). "
                    "Unequal blade stiffness factors make the rotor anisotropic.",
        geometry={"flap": "flap", "tilt": "tilt", "yaw": "yaw"}))
    register_model(ModelEntry(
        name="edgewise", title="Edgewise reference model (4 DOF, non-dimensional)",
        controls=("rotor_speed_rpm",), factory=_edgewise_factory, sweep_defaults={"rotor_speed": (1.0, 30.0, 25)},
        min_rpm=0.01,
        description="Three rigid edgewise-hinged blades on a laterally moving tower top (MODELS.md "
                    "section 2). The model is non-dimensional in time, so every frequency scales with the "
                    "rotor speed: the Campbell lines are straight rays.",
        geometry={"edge": "edge", "tower": "tower_ss"}))


# the aeroelastic turbine first (the default model), then the reference models, the structure-only
# turbine and the OpenFAST upload
from . import model_turbine  # noqa: E402

model_turbine.register_aeroelastic()
_register_reference_models()
model_turbine.register_structure()

from . import model_openfast  # noqa: E402

model_openfast.register()

#: the model shown when the page opens
DEFAULT_MODEL = "nrel5mw" if "nrel5mw" in MODEL_REGISTRY else "flapwise"
