"""NREL 5-MW entries of the dashboard registry (issue 3).

- ``nrel5mw``: the aeroelastic turbine (:class:`engine.models.turbine.model.TurbineModel`), the default
  model. Wind speed with rotor speed and pitch from the operating schedule (or set by hand), shear,
  yaw error, gravity, shaft tilt, ice on blade 1, blade stiffness factors, aerodynamics on/off.
  Campbell sweeps along the schedule (versus wind speed) or versus rotor speed at fixed wind speed
  and pitch. The steady state (thrust, torque, power, tip deflections) is shown with the modes.
  Modes and labels are the engine's (:meth:`TurbineModel.modes`); the modes of the dynamic-stall
  states, labelled "aero lag", are hidden unless asked for.
- ``nrel5mw-structure``: the structural model alone (engine.models.turbine.structure).

The isotropic reference of the aeroelastic turbine is the same operating point (wind speed, rotor
speed, pitch) without shear, yaw error, gravity, tilt and ice, every blade at the mean stiffness.
"""
from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass
from typing import Optional

import numpy as np

from engine.core.units import rad_s_to_rpm
from engine.core.validation import InputError

from .sweep import MAX_HARMONIC, SWEEP_HARMONIC, SweepPlan, compact_result

__all__ = ["register_aeroelastic", "register_structure", "turbine_model", "TurbineSweepPoint",
           "TurbineStructureFactory", "AERO_LAG"]

AERO_LAG = "aero lag"

_GEOMETRY = {"flap1": "flap", "flap2": "flap", "edge1": "edge", "tower_fa1": "tower_fa", "tower_fa2": "tower_fa",
             "tower_ss1": "tower_ss", "tower_ss2": "tower_ss", "drivetrain": "azimuth"}

_ANISOTROPY = ("shear_exponent", "yaw_error_deg", "gravity", "tilt", "ice_mass")


def _factors(settings: dict) -> tuple:
    return tuple(float(settings[f"stiffness_factor_{j}"]) for j in (1, 2, 3))


def turbine_model(settings: dict, rpm: float):
    """The :class:`~engine.models.turbine.model.TurbineModel` of the dashboard settings (rpm and pitch
    from the schedule when ``use_schedule``); bad values raise the engine's InputError."""
    from engine.models.turbine.model import TurbineModel
    scheduled = bool(settings.get("use_schedule", 1.0))
    return TurbineModel(wind_speed=float(settings["wind_speed"]), rpm=None if scheduled else float(rpm),
                        pitch=None if scheduled else float(settings["pitch_deg"]),
                        shear_exponent=float(settings["shear_exponent"]), yaw_error=float(settings["yaw_error_deg"]),
                        ice_mass=float(settings["ice_mass"]), gravity=bool(settings["gravity"]),
                        aero=bool(settings["aero"]), blade_stiffness_factors=_factors(settings),
                        tilt=bool(settings["tilt"]))


def _labelled(model, method: str, max_harmonic: int = MAX_HARMONIC):
    """The engine's turbine analysis (:meth:`TurbineModel.modes`: its labels, aero-lag modes and
    Floquet step count), compacted."""
    return compact_result(model.modes(method), max_harmonic)


def _steady_details(model) -> dict:
    st = model.steady()
    d = {"operating point": f"{model.wind_speed:.2f} m/s, {model.operating_rpm:.3f} rpm, pitch {model.operating_pitch:.2f} deg"}
    if model.aero:
        d["aerodynamic thrust"] = f"{st.thrust / 1e3:.1f} kN"
        d["aerodynamic torque"] = f"{st.torque / 1e3:.1f} kN m"
        d["aerodynamic power"] = f"{st.power / 1e6:.3f} MW"
    for name, mean, (lo, hi) in (("blade-1 tip flap deflection", st.tip_flap_deflection, st.tip_flap_range),
                                 ("blade-1 tip edge deflection", st.tip_edge_deflection, st.tip_edge_range)):
        d[name] = f"{mean:.3f} m" + (f" (over a revolution {lo:.3f} to {hi:.3f} m)" if st.periodic else "")
    d["steady state"] = (("periodic over one revolution" if st.periodic else "constant (isotropic)")
                         + (f", residual {st.residual:.1e}" if model.aero else ""))
    return d


def _point(settings: dict, rpm: float, method: str, source=None):
    from .models import PointData, SystemView
    model = turbine_model(settings, rpm)
    result = _labelled(model, method)
    return PointData(result, SystemView.of_result(result), _steady_details(model), model.wind_speed)


@dataclass(frozen=True)
class TurbineSweepPoint:
    """Picklable sweep point: ``template`` (a TurbineModel) at wind speed ``value`` along the
    schedule (``axis="wind_speed"``) or at rotor speed ``value`` rad/s (``axis="rotor_speed"``),
    analysed and labelled like a single point."""

    template: object
    axis: str

    def model(self, value: float):
        if self.axis == "wind_speed":
            return dataclasses.replace(self.template, wind_speed=float(value), rpm=None, pitch=None)
        return dataclasses.replace(self.template, rpm=rad_s_to_rpm(value))

    def __call__(self, value: float, method: str):
        return _labelled(self.model(value), method, SWEEP_HARMONIC)


def _sweep(settings: dict, axis: str, lo: float, hi: float, n: int, method: str, source=None) -> SweepPlan:
    from .models import RPM
    if not (np.isfinite(lo) and np.isfinite(hi)) or hi <= lo:
        unit = "m/s" if axis == "wind_speed" else "rpm"
        raise InputError(f"sweep range must have max > min, got {lo:g} to {hi:g} {unit}")
    if n < 2:
        raise InputError(f"sweep points must be >= 2, got {n}")
    if axis == "wind_speed":
        values = np.linspace(float(lo), float(hi), int(n))
        template = turbine_model({**settings, "wind_speed": float(values[0]), "use_schedule": 1.0}, 0.0)
        point = TurbineSweepPoint(template, axis)
        for v in values:  # every point on the schedule (else the engine's message, before the sweep)
            point.model(v)
        return SweepPlan(point, tuple(values), values, "wind_speed")
    # rotor speed at the fixed wind speed and pitch (the schedule's pitch at that wind speed)
    base = turbine_model(settings, max(float(lo), 0.1))
    if base.aero and lo <= 0:
        lo = 0.1  # the aerodynamic model needs a turning rotor
    template = base  # rpm and pitch resolved (from the schedule when use_schedule)
    speeds = np.linspace(float(lo), float(hi), int(n)) * RPM
    point = TurbineSweepPoint(template, axis)
    point.model(speeds[0]), point.model(speeds[-1])  # validate the range
    return SweepPlan(point, tuple(speeds), speeds, "rotor_speed")


def _sweep_inputs(settings: dict, axis: str) -> dict:
    if axis == "wind_speed":  # along the schedule: independent of the operating point
        return {k: v for k, v in settings.items() if k not in ("wind_speed", "pitch_deg", "use_schedule")}
    return dict(settings)


def _isotropic(settings: dict) -> Optional[dict]:
    """Same operating point without shear, yaw, gravity, tilt and ice, blades at the mean stiffness."""
    f = _factors(settings)
    inflow = ("shear_exponent", "yaw_error_deg", "tilt") if settings.get("aero", 1.0) else ()
    if all(float(settings[k]) == 0 for k in inflow + ("gravity", "ice_mass")) and max(f) == min(f):
        return None
    mean = float(np.mean(f))
    return {**settings, **{k: 0.0 for k in _ANISOTROPY}, **{f"stiffness_factor_{j}": mean for j in (1, 2, 3)}}


def register_aeroelastic():
    from .models import ModelEntry, register_model
    try:
        import engine.models.turbine.model  # noqa: F401
    except ImportError:  # pragma: no cover - the turbine package is optional for the dashboard
        return
    register_model(ModelEntry(
        name="nrel5mw", title="NREL 5-MW aeroelastic turbine",
        controls=("rotor_speed_rpm", "wind_speed", "use_schedule", "pitch_deg", "aero", "shear_exponent",
                  "yaw_error_deg", "gravity", "tilt", "ice_mass", "stiffness_factor_1", "stiffness_factor_2",
                  "stiffness_factor_3"),
        point=_point, sweep=_sweep, sweep_inputs=_sweep_inputs, isotropic_settings=_isotropic,
        sweep_defaults={"wind_speed": (4.0, 24.0, 11), "rotor_speed": (4.0, 14.0, 11)}, min_rpm=0.1,
        default_method="coleman", hidden_labels=(AERO_LAG,),
        description="NREL 5-MW reference turbine (issue 3): flexible blades (1st/2nd flap, 1st edge), tower "
                    "fore-aft and side-side bending, drivetrain torsion; BEM aerodynamics with Oye dynamic stall "
                    "about the steady (or, with anisotropy, periodic) operating state. Shear, yaw error, "
                    "gravity, shaft tilt, ice on blade 1 and unequal blade stiffness make the rotor anisotropic. "
                    "One operating point takes about 0.2 s with Coleman and 0.7 s with Floquet (the periodic "
                    "steady state of anisotropic conditions adds about 0.5 s), Hill about 8 s, implicit Floquet "
                    "about 10 s (the few least damped modes); sweeps run in the background.",
        geometry=_GEOMETRY))


# --------------------------------------------------------------------------------------------------
# NREL 5-MW structural model alone (engine.models.turbine.structure)
@dataclass(frozen=True)
class TurbineStructureFactory:
    """``rotor_speed -> PeriodicSystem`` of the NREL 5-MW structure (picklable; the turbine data and
    the beam modes are loaded once per process)."""

    pitch_deg: float = 0.0
    gravity: bool = False
    ice_mass: float = 0.0
    blade_stiffness_factors: tuple = (1.0, 1.0, 1.0)

    def __call__(self, rotor_speed: float):
        from engine.models.turbine.structure import StructuralParameters, TurbineStructure
        turbine, basis = _turbine_data()
        params = StructuralParameters(rotor_speed=rotor_speed, pitch=math.radians(self.pitch_deg),
                                      gravity=self.gravity, ice_mass=self.ice_mass,
                                      blade_stiffness_factors=self.blade_stiffness_factors)
        return TurbineStructure(turbine, params, basis).system()


_TURBINE_DATA = None


def _turbine_data():
    global _TURBINE_DATA
    if _TURBINE_DATA is None:
        from engine.models.turbine.definition import load_turbine
        from engine.models.turbine.structure import structural_basis
        turbine = load_turbine()
        _TURBINE_DATA = (turbine, structural_basis(turbine))
    return _TURBINE_DATA


def _structure_factory(settings: dict):
    return TurbineStructureFactory(pitch_deg=float(settings["pitch_deg"]), gravity=bool(settings["gravity"]),
                                   ice_mass=float(settings["ice_mass"]), blade_stiffness_factors=_factors(settings))


def _structure_isotropic(settings: dict) -> Optional[dict]:
    """Isotropic reference: no gravity, no ice, every blade at the mean stiffness factor."""
    f = _factors(settings)
    if not settings["gravity"] and settings["ice_mass"] == 0 and max(f) == min(f):
        return None
    mean = float(np.mean(f))
    return {**settings, "gravity": 0.0, "ice_mass": 0.0, **{f"stiffness_factor_{j}": mean for j in (1, 2, 3)}}


def register_structure():
    from .models import ModelEntry, register_model
    try:
        import engine.models.turbine.structure  # noqa: F401
    except ImportError:  # pragma: no cover
        return
    register_model(ModelEntry(
        name="nrel5mw-structure", title="NREL 5-MW structure (no aerodynamics)",
        controls=("rotor_speed_rpm", "pitch_deg", "gravity", "ice_mass", "stiffness_factor_1",
                  "stiffness_factor_2", "stiffness_factor_3"),
        factory=_structure_factory, isotropic_settings=_structure_isotropic,
        sweep_defaults={"rotor_speed": (1.0, 15.0, 15)}, default_method="coleman",
        description="NREL 5-MW reference turbine, structural model only: flexible blades (1st/2nd flap, 1st edge), "
                    "tower fore-aft and side-side bending, drivetrain torsion; gravity, ice on blade 1 and blade "
                    "stiffness factors make it anisotropic. Hill is slow here (about 8 s per point).",
        geometry=_GEOMETRY))
