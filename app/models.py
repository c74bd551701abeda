"""Model registry of the dashboard: which controls a model needs and how it builds its system.

A model is a :class:`ModelEntry`: the names of the controls it uses (keys of :data:`CONTROLS`),
``factory(settings) -> (rotor_speed -> PeriodicSystem)`` (picklable, so sweeps can run in worker
processes) and ``isotropic_settings(settings)``, the same operating point without the rotor/inflow
anisotropy (or ``None`` when the settings are isotropic already), which the dashboard overlays as
a reference. New models (the aeroelastic turbine, OpenFAST linearisations) are added with
:func:`register_model`; nothing else in the app needs to change.

No panel import here: the registry is plain data used by :mod:`app.state`.
"""
from __future__ import annotations

from dataclasses import dataclass, field
from typing import Callable, Optional

import numpy as np

from engine.models import EdgewiseModel, FlapwiseModel

__all__ = ["Control", "CONTROLS", "ModelEntry", "MODEL_REGISTRY", "register_model", "RPM"]

#: rad/s per rpm
RPM = 2 * np.pi / 60.0


@dataclass(frozen=True)
class Control:
    """One user control: label with unit, tooltip, range and default (param bounds)."""

    name: str
    label: str
    unit: str
    tooltip: str
    default: float
    bounds: tuple
    step: float = 0.01

    @property
    def title(self) -> str:
        return f"{self.label} ({self.unit})" if self.unit else self.label


#: every control the dashboard knows; a model lists the ones it uses
CONTROLS = {c.name: c for c in [
    Control("rotor_speed_rpm", "Rotor speed", "rpm",
            "Mean rotor speed Omega of the operating point (the Campbell marker). 1 rpm = 2 pi/60 rad/s.",
            12.0, (0.0, 30.0), 0.1),
    Control("pitch_deg", "Blade pitch", "deg", "Collective blade pitch angle theta_p (positive to feather).",
            0.0, (-5.0, 30.0), 0.5),
    Control("wind_speed", "Wind speed", "m/s", "Hub-height wind speed V_H of the operating point.",
            11.4, (3.0, 25.0), 0.1),
    Control("shear_exponent", "Wind shear exponent", "-",
            "Power-law shear V(z) = V_H (z/z_H)^a; a = 0 isotropic, 0.2 normal, 0.55 extreme. "
            "Shear makes the rotor anisotropic (periodic coefficients).", 0.0, (0.0, 0.6), 0.01),
    Control("yaw_error_deg", "Yaw error", "deg", "Angle between wind and rotor axis (anisotropic when non-zero).",
            0.0, (-30.0, 30.0), 1.0),
    Control("gravity", "Gravity", "on/off", "Include gravity loads (periodic blade loading, anisotropic).",
            0.0, (0.0, 1.0), 1.0),
    Control("ice_mass", "Ice mass on blade 1", "kg",
            "Added mass distributed along blade 1 (icing / mass unbalance; anisotropic when > 0).",
            0.0, (0.0, 2000.0), 10.0),
    Control("stiffness_factor_1", "Blade 1 stiffness factor", "-",
            "G_1 = F_1 G_b: flap stiffness of blade 1 relative to nominal (1 = nominal; the classic "
            "anisotropic case is 1.1, 0.95, 0.95).", 1.0, (0.5, 1.5), 0.01),
    Control("stiffness_factor_2", "Blade 2 stiffness factor", "-", "G_2 = F_2 G_b, relative to nominal.",
            1.0, (0.5, 1.5), 0.01),
    Control("stiffness_factor_3", "Blade 3 stiffness factor", "-", "G_3 = F_3 G_b, relative to nominal.",
            1.0, (0.5, 1.5), 0.01),
]}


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
        ``settings -> (rotor_speed in rad/s -> PeriodicSystem)``.
    isotropic_settings : callable
        ``settings -> settings`` of the isotropic reference, or ``None`` when isotropic already.
    sweep_rpm : (float, float)
        Default Campbell sweep range, rpm.
    min_rpm : float
        Smallest rotor speed the model accepts, rpm (the edgewise model is scaled by Omega > 0).
    description : str
        One paragraph shown in the page.
    geometry : dict
        Local coordinate name -> how the animation draws it (``flap``, ``edge``, ``tilt``, ``yaw``,
        ``tower_ss``, ``tower_fa``, ``azimuth``); names not listed are guessed from their spelling.
    """

    name: str
    title: str
    controls: tuple
    factory: Callable
    isotropic_settings: Callable = lambda settings: None
    sweep_rpm: tuple = (1.0, 30.0)
    min_rpm: float = 0.0
    description: str = ""
    geometry: dict = field(default_factory=dict)
    tower_height: float = 1.0
    rotor_radius: float = 0.6


MODEL_REGISTRY: dict = {}


def register_model(entry: ModelEntry) -> ModelEntry:
    """Add (or replace) a model of the dashboard."""
    unknown = [c for c in entry.controls if c not in CONTROLS]
    if unknown:
        raise ValueError(f"model {entry.name!r}: unknown controls {unknown}; known: {', '.join(CONTROLS)}")
    MODEL_REGISTRY[entry.name] = entry
    return entry


register_model(ModelEntry(
    name="flapwise", title="Flapwise reference model (5 DOF)",
    controls=("rotor_speed_rpm", "stiffness_factor_1", "stiffness_factor_2", "stiffness_factor_3"),
    factory=_flapwise_factory, isotropic_settings=_flapwise_isotropic, sweep_rpm=(1.0, 30.0),
    description="Three rigid flap-hinged blades on a tilting and yawing nacelle (MODELS.md section 1). "
                "Unequal blade stiffness factors make the rotor anisotropic.",
    geometry={"flap": "flap", "tilt": "tilt", "yaw": "yaw"}))

register_model(ModelEntry(
    name="edgewise", title="Edgewise reference model (4 DOF, non-dimensional)",
    controls=("rotor_speed_rpm",), factory=_edgewise_factory, sweep_rpm=(1.0, 30.0), min_rpm=0.01,
    description="Three rigid edgewise-hinged blades on a laterally moving tower top (MODELS.md "
                "section 2). The model is non-dimensional in time, so every frequency scales with the "
                "rotor speed: the Campbell lines are straight rays.",
    geometry={"edge": "edge", "tower": "tower_ss"}))



# --------------------------------------------------------------------------------------------------
# NREL 5-MW structural model (engine.turbine.structure, issue 3). The aeroelastic model (aero +
# dynamic stall, wind speed, shear, yaw) will be registered the same way once engine.turbine
# exposes its system builder; its controls (wind_speed, shear_exponent, yaw_error_deg) already exist.
@dataclass(frozen=True)
class TurbineStructureFactory:
    """``rotor_speed -> PeriodicSystem`` of the NREL 5-MW structure (picklable; the turbine data and
    the beam modes are loaded once per process)."""

    pitch_deg: float = 0.0
    gravity: bool = False
    ice_mass: float = 0.0
    blade_stiffness_factors: tuple = (1.0, 1.0, 1.0)

    def __call__(self, rotor_speed: float):
        import math

        from engine.turbine.structure import StructuralParameters, TurbineStructure
        turbine, basis = _turbine_data()
        params = StructuralParameters(rotor_speed=rotor_speed, pitch=math.radians(self.pitch_deg),
                                      gravity=self.gravity, ice_mass=self.ice_mass,
                                      blade_stiffness_factors=self.blade_stiffness_factors)
        return TurbineStructure(turbine, params, basis).system()


def _turbine_data():
    global _TURBINE_DATA
    if _TURBINE_DATA is None:
        from engine.turbine.definition import load_turbine
        from engine.turbine.structure import structural_basis
        turbine = load_turbine()
        _TURBINE_DATA = (turbine, structural_basis(turbine))
    return _TURBINE_DATA


_TURBINE_DATA = None


def _turbine_structure_factory(settings: dict):
    return TurbineStructureFactory(
        pitch_deg=float(settings["pitch_deg"]), gravity=bool(settings["gravity"]),
        ice_mass=float(settings["ice_mass"]),
        blade_stiffness_factors=tuple(float(settings[f"stiffness_factor_{j}"]) for j in (1, 2, 3)))


def _turbine_structure_isotropic(settings: dict) -> Optional[dict]:
    """Isotropic reference: no gravity, no ice, every blade at the mean stiffness factor."""
    f = [float(settings[f"stiffness_factor_{j}"]) for j in (1, 2, 3)]
    if not settings["gravity"] and settings["ice_mass"] == 0 and max(f) == min(f):
        return None
    mean = float(np.mean(f))
    return {**settings, "gravity": 0.0, "ice_mass": 0.0, **{f"stiffness_factor_{j}": mean for j in (1, 2, 3)}}


try:  # the turbine package is optional for the dashboard
    import engine.turbine.structure  # noqa: F401
    _HAS_TURBINE = True
except ImportError:  # pragma: no cover
    _HAS_TURBINE = False

if _HAS_TURBINE:
    register_model(ModelEntry(
        name="nrel5mw-structure", title="NREL 5-MW structure (no aerodynamics)",
        controls=("rotor_speed_rpm", "pitch_deg", "gravity", "ice_mass", "stiffness_factor_1",
                  "stiffness_factor_2", "stiffness_factor_3"),
        factory=_turbine_structure_factory, isotropic_settings=_turbine_structure_isotropic, sweep_rpm=(1.0, 15.0),
        description="NREL 5-MW reference turbine, structural model of issue 3: flexible blades (1st/2nd flap, "
                    "1st edge), tower fore-aft and side-side bending, drivetrain torsion; gravity, ice on blade 1 "
                    "and blade stiffness factors make it anisotropic. No aerodynamic damping yet (the aeroelastic "
                    "model follows). Hill is slow here (about 8 s per point).",
        geometry={"flap1": "flap", "flap2": "flap", "edge1": "edge", "tower_fa1": "tower_fa", "tower_fa2": "tower_fa",
                  "tower_ss1": "tower_ss", "tower_ss2": "tower_ss", "drivetrain": "azimuth"}))
