"""The aeroelastic NREL 5-MW turbine model of the dashboard (MODELS.md section 3): one frozen
dataclass of operating and anisotropy parameters, with its steady state and its linear periodic
system.

::

    model = TurbineModel.operating_point(11.4)             # rpm and pitch from the schedule
    model.steady().thrust                                   # N, aerodynamic rotor thrust
    result = analyze(model.system(), method="floquet")      # engine modal analysis
    result = label_aerodynamic_modes(result)                # "aero lag" modes (see below)

Units of the fields: m/s, rpm, deg, kg (the units of the CLI and the dashboard sliders).

Isotropic conditions (:attr:`TurbineModel.is_isotropic`): no shear, no yaw error, no gravity,
``tilt=False`` (zero shaft tilt and the inflow following the steady tower-top rotation, see
:class:`engine.turbine.aeroelastic.AeroConditions`), no ice, equal blades. Then the steady state
is solved at one azimuth and the linear system is isotropic to round-off (Coleman = Floquet).
Otherwise the steady state is periodic (finite differences over one revolution).
"""
from __future__ import annotations

import dataclasses
import functools
import math
from dataclasses import dataclass
from functools import cached_property

import numpy as np

from ..modal import ModalResult, label_modes
from ..openfast.labels import openfast_labeler
from ..system import PeriodicSystem
from ..validation import check_finite, check_range, require
from .aero import integrate_rotor_loads, load_aero_rotor
from .aeroelastic import AeroConditions, AeroelasticModel
from .definition import load_turbine
from .linearization import linearize
from .schedule import load_operating_schedule
from .steady_state import SteadyState, solve_steady_state
from .structure import StructuralParameters, TurbineStructure

__all__ = ["TurbineModel", "SteadyResult", "WindSpeedSweep", "label_aerodynamic_modes",
           "AERO_LAG_LABEL", "AeroLagClassifier", "default_schedule"]

AERO_LAG_LABEL = "aero lag"
MAX_ICE_MASS = 20000.0   # kg; about the blade mass of the NREL 5-MW (17.7 t)


@functools.lru_cache(maxsize=2)
def _turbine(tilt: bool):
    t = load_turbine()
    return t if tilt else dataclasses.replace(t, shaft_tilt=0.0)


@functools.lru_cache(maxsize=2)
def _aero_rotor(tilt: bool):
    return load_aero_rotor(turbine=_turbine(tilt))


@functools.lru_cache(maxsize=1)
def default_schedule():
    """The NREL 5-MW operating schedule (cached)."""
    return load_operating_schedule()


def _triple(name, values, unit=""):
    vals = tuple(values)
    require(len(vals) == 3, f"{name} needs 3 values (one per blade), got {len(vals)}")
    return tuple(check_finite(f"{name}[{j}]", v) for j, v in enumerate(vals, start=1))


# ==================================================================================================
@dataclass(frozen=True)
class SteadyResult:
    """Steady operating state of the turbine.

    Attributes
    ----------
    thrust : float
        Aerodynamic rotor thrust along the shaft, N (mean over a revolution).
    torque : float
        Aerodynamic rotor torque about the shaft, N m (mean).
    power : float
        Aerodynamic power torque * Omega, W.
    tip_flap_deflection, tip_edge_deflection : float
        Blade-1 tip deflection out of the rotor plane (downwind positive) and in the rotor plane
        (towards the trailing edge, against the rotation), m (mean over a revolution).
    tip_flap_range, tip_edge_range : tuple
        (min, max) of blade 1 over the revolution, m.
    wind_speed, rpm, pitch : float
        m/s, rpm, deg.
    periodic : bool
        True for the periodic (anisotropic) steady state.
    residual : float
        Max-norm residual of the steady-state equations at the solution.
    iterations : int
        Newton iterations.
    """

    thrust: float
    torque: float
    power: float
    tip_flap_deflection: float
    tip_edge_deflection: float
    tip_flap_range: tuple
    tip_edge_range: tuple
    wind_speed: float
    rpm: float
    pitch: float
    periodic: bool
    residual: float
    iterations: int

    def to_dict(self) -> dict:
        d = dataclasses.asdict(self)
        d["tip_flap_range"] = list(self.tip_flap_range)
        d["tip_edge_range"] = list(self.tip_edge_range)
        return d


# ==================================================================================================
@dataclass(frozen=True)
class TurbineModel:
    """NREL 5-MW aeroelastic model at one operating point.

    Attributes
    ----------
    wind_speed : float
        Hub-height wind speed, m/s, in [0, 50].
    rpm : float or None
        Rotor speed, rev/min, in [0, 30]; None: from the operating schedule at ``wind_speed``.
    pitch : float or None
        Collective pitch, deg, in [-10, 90]; None: from the schedule.
    shear_exponent : float
        Power-law wind shear exponent, in [0, 1].
    yaw_error : float
        Yaw error, deg, in [-45, 45] (no skewed-wake correction in the BEM).
    ice_mass : float
        Ice mass on blade 1, kg, in [0, 20000] (IEC distribution, :func:`ice_mass_distribution`).
    gravity : bool
    aero : bool
        False: structure only.
    blade_stiffness_factors : tuple of 3 float
        Factors on the bending stiffness of each blade, > 0.
    pitch_offsets : tuple of 3 float
        Pitch misalignment of each blade, deg, in [-10, 10].
    dynamic_stall : bool
        Oye separation states (True) or quasi-steady lift.
    tilt : bool
        True: the turbine's shaft tilt (5 deg) and the full effect of the tower-top rotation on the
        inflow; False: zero tilt and the steady tower-top rotation folded into the inflow
        direction (no tilt effects; isotropic if nothing else breaks the symmetry).
    n_tower_modes : int
        1 or 2 bending modes per tower direction.
    n_intervals : int
        Finite-difference intervals of the periodic steady state.
    """

    wind_speed: float = 11.4
    rpm: float | None = None
    pitch: float | None = None
    shear_exponent: float = 0.0
    yaw_error: float = 0.0
    ice_mass: float = 0.0
    gravity: bool = True
    aero: bool = True
    blade_stiffness_factors: tuple = (1.0, 1.0, 1.0)
    pitch_offsets: tuple = (0.0, 0.0, 0.0)
    dynamic_stall: bool = True
    tilt: bool = True
    n_tower_modes: int = 2
    n_intervals: int = 48

    def __post_init__(self):
        ws = check_range("wind_speed", self.wind_speed, 0.0, 50.0, "m/s")
        rpm, pitch = self.rpm, self.pitch
        if rpm is None or pitch is None:
            op = default_schedule().at(ws)
            rpm = op.rpm if rpm is None else rpm
            pitch = op.pitch_deg if pitch is None else pitch
        rpm = check_range("rpm", rpm, 0.0, 30.0, "rpm")
        pitch = check_range("pitch", pitch, -10.0, 90.0, "deg")
        check_range("shear_exponent", self.shear_exponent, 0.0, 1.0)
        check_range("yaw_error", self.yaw_error, -45.0, 45.0, "deg")
        check_range("ice_mass", self.ice_mass, 0.0, MAX_ICE_MASS, "kg")
        factors = _triple("blade_stiffness_factors", self.blade_stiffness_factors)
        for j, f in enumerate(factors, start=1):
            check_range(f"blade_stiffness_factors[{j}]", f, 0.1, 10.0)
        offsets = _triple("pitch_offsets", self.pitch_offsets)
        for j, o in enumerate(offsets, start=1):
            check_range(f"pitch_offsets[{j}]", o, -10.0, 10.0, "deg")
        require(self.n_tower_modes in (1, 2), f"n_tower_modes must be 1 or 2, got {self.n_tower_modes!r}")
        require(isinstance(self.n_intervals, (int, np.integer)) and 8 <= self.n_intervals <= 512,
                f"n_intervals must be an integer in [8, 512], got {self.n_intervals!r}")
        if self.aero:
            require(rpm > 0, f"the aerodynamic model needs rpm > 0 (got {rpm:g}); use aero=False "
                             f"(--no-aero) at standstill")
        for name, v in (("rpm", rpm), ("pitch", pitch), ("wind_speed", ws),
                        ("shear_exponent", float(self.shear_exponent)), ("yaw_error", float(self.yaw_error)),
                        ("ice_mass", float(self.ice_mass)), ("blade_stiffness_factors", factors),
                        ("pitch_offsets", offsets), ("gravity", bool(self.gravity)), ("aero", bool(self.aero)),
                        ("dynamic_stall", bool(self.dynamic_stall)), ("tilt", bool(self.tilt))):
            object.__setattr__(self, name, v)

    @classmethod
    def operating_point(cls, wind_speed: float, **overrides) -> "TurbineModel":
        """Model at the schedule's rotor speed and pitch for ``wind_speed`` (m/s); an unknown or
        out-of-range wind speed raises InputError."""
        op = default_schedule().at(wind_speed)
        return cls(wind_speed=op.wind_speed, rpm=op.rpm, pitch=op.pitch_deg, **overrides)

    # ---------------------------------------------------------------------------------------------
    @property
    def rotor_speed(self) -> float:
        """rad/s."""
        return self.rpm * math.pi / 30.0

    @property
    def is_isotropic(self) -> bool:
        """Axisymmetric conditions and an isotropic rotor (module docstring)."""
        rotor = (self.ice_mass == 0 and len(set(self.blade_stiffness_factors)) == 1
                 and len(set(self.pitch_offsets)) == 1 and not self.gravity)
        if not self.aero:
            return rotor
        return rotor and self.shear_exponent == 0 and self.yaw_error == 0 and not self.tilt

    def parameters(self) -> dict:
        """JSON-serialisable parameters for reporting."""
        d = dataclasses.asdict(self)
        d["blade_stiffness_factors"] = list(self.blade_stiffness_factors)
        d["pitch_offsets"] = list(self.pitch_offsets)
        d["isotropic"] = self.is_isotropic
        return d

    @cached_property
    def structure(self) -> TurbineStructure:
        params = StructuralParameters(
            rotor_speed=self.rotor_speed, pitch=math.radians(self.pitch),
            pitch_offsets=tuple(math.radians(o) for o in self.pitch_offsets),
            blade_stiffness_factors=self.blade_stiffness_factors, ice_mass=self.ice_mass,
            gravity=self.gravity, generator="locked", n_tower_modes=self.n_tower_modes)
        return TurbineStructure(_turbine(self.tilt), params)

    @cached_property
    def aeroelastic(self) -> AeroelasticModel:
        require(self.aero, "this model is structure only (aero=False)")
        cond = AeroConditions(wind_speed=self.wind_speed, shear_exponent=self.shear_exponent,
                              yaw_error=math.radians(self.yaw_error), dynamic_stall=self.dynamic_stall,
                              inflow_follows_tower_top=not self.tilt)
        return AeroelasticModel(self.structure, _aero_rotor(self.tilt), cond)

    @cached_property
    def steady_state(self) -> SteadyState:
        """Steady state of the aeroelastic model (constant or periodic)."""
        return solve_steady_state(self.aeroelastic, self.is_isotropic, n_intervals=self.n_intervals)

    def system(self, name: str = "turbine") -> PeriodicSystem:
        """Linear periodic system about the steady state (structure only with ``aero=False``)."""
        if not self.aero:
            sys_ = dataclasses.replace(self.structure.system(name), parameters=self.parameters())
        else:
            sys_ = linearize(self.aeroelastic, self.steady_state, name=name, parameters=self.parameters())
        # labels: kinetic-energy share and the aero lag modes of the Oye states (engine.modal)
        has_lag_states = any(s.order is None for s in sys_.states)
        return dataclasses.replace(sys_, mode_labeler=openfast_labeler, label_weights=self.label_mass_weights(),
                                   mode_classifier=AeroLagClassifier() if has_lag_states else None)

    def label_mass_weights(self) -> dict:
        """Generalised mass of every coordinate (local name -> diagonal of M, azimuth mean), kg,
        for the energy-based labels of :func:`label_aerodynamic_modes`."""
        s = self.structure
        m = s.mck(2 * np.pi * np.arange(3) / 3)[0].mean(axis=0)
        return {c.local: float(m[i, i]) for i, c in enumerate(s.coordinates)}

    def modes(self, method: str = "floquet", **options) -> ModalResult:
        """Modal analysis of :meth:`system` (engine method ``method``) with the turbine labels.
        The Floquet methods use 256 Magnus steps unless ``n_steps`` is given (the automatic count,
        driven by the fast Oye states, is 2048 and changes the eigenvalues by < 1e-7)."""
        from ..analysis import analyze
        if method in ("floquet", "implicit-floquet"):
            options.setdefault("n_steps", 256)
        return analyze(self.system(), method=method, **options)

    def steady(self) -> SteadyResult:
        """Thrust, torque, power and blade-tip deflections of the steady state."""
        if not self.aero:
            return self._structural_steady()
        am = self.aeroelastic
        st = self.steady_state
        psi = st.azimuths
        y = st.states
        terms = am.aero_terms(psi, y)
        thrust, torque = [], []
        for i in range(psi.size):
            rl = integrate_rotor_loads(am.rotor, terms.section_force[i], terms.section_position[i],
                                       np.zeros(3), am.kinematics.shaft)
            thrust.append(rl.thrust)
            torque.append(rl.torque)
        tip = am.tip_deflection(y[:, :am.n])[:, 0, :]
        tq = float(np.mean(torque))
        return SteadyResult(thrust=float(np.mean(thrust)), torque=tq, power=tq * self.rotor_speed,
                            tip_flap_deflection=float(tip[:, 0].mean()),
                            tip_edge_deflection=float(tip[:, 1].mean()),
                            tip_flap_range=(float(tip[:, 0].min()), float(tip[:, 0].max())),
                            tip_edge_range=(float(tip[:, 1].min()), float(tip[:, 1].max())),
                            wind_speed=self.wind_speed, rpm=self.rpm, pitch=self.pitch,
                            periodic=st.periodic, residual=st.residual, iterations=st.iterations)

    def _structural_steady(self) -> SteadyResult:
        """Structure only: quasi-static deflection K(psi) q = F_s(psi) (centrifugal, gravity) at
        the nodes of one revolution (dynamic amplification of the 1P gravity load neglected)."""
        s = self.structure
        psi = 2 * np.pi * np.arange(self.n_intervals) / self.n_intervals
        _, _, k = s.mck(psi)
        q = np.linalg.solve(k, s.steady_load(psi)[..., None])[..., 0]
        b = s.basis
        tip = np.stack([b.blade_shapes[-4], b.blade_shapes[-2]])
        d = q[:, :3] @ tip.T
        be = s.params.blade_pitch[0]
        flap = d[:, 0] * math.cos(be) + d[:, 1] * math.sin(be)
        edge = -d[:, 0] * math.sin(be) + d[:, 1] * math.cos(be)
        return SteadyResult(thrust=0.0, torque=0.0, power=0.0, tip_flap_deflection=float(flap.mean()),
                            tip_edge_deflection=float(edge.mean()), tip_flap_range=(float(flap.min()), float(flap.max())),
                            tip_edge_range=(float(edge.min()), float(edge.max())), wind_speed=self.wind_speed,
                            rpm=self.rpm, pitch=self.pitch, periodic=not self.is_isotropic, residual=0.0,
                            iterations=0)


# ==================================================================================================
@dataclass(frozen=True)
class WindSpeedSweep:
    """Picklable ``wind_speed -> PeriodicSystem`` along the operating schedule (rpm and pitch from
    the schedule, every other parameter from ``template``), for :func:`engine.campbell.campbell_sweep`."""

    template: TurbineModel

    def model(self, wind_speed: float) -> TurbineModel:
        return dataclasses.replace(self.template, wind_speed=float(wind_speed), rpm=None, pitch=None)

    def __call__(self, wind_speed: float) -> PeriodicSystem:
        return self.model(wind_speed).system()


@dataclass(frozen=True)
class AeroLagClassifier:
    """``mode_classifier`` of the aeroelastic system: a mode whose participation factors lie
    mostly (> 1/2) in the dynamic-stall (Oye) states (``Mode.first_order_share``, independent of
    the states' units) is an aerodynamic lag mode, labelled ``"aero lag"`` instead of pushing the
    counts of the structural modes ("1st flap FW (6)"). Measured at rated: lag modes have shares
    of 1.00, structural modes 0.00 (tests/test_turbine_aeroelastic_modes.py)."""

    threshold: float = 0.5

    def __call__(self, mode) -> str | None:
        return AERO_LAG_LABEL if mode.first_order_share > self.threshold else None


def label_aerodynamic_modes(result: ModalResult, mass_weights: dict | None = None,
                            labeler=openfast_labeler) -> ModalResult:
    """Relabel a result of a turbine system built without the labelling hooks of
    :meth:`TurbineModel.system` (e.g. the reference model): aero lag modes by
    :class:`AeroLagClassifier` (when the system has first-order states), the others by the
    kinetic-energy share with ``mass_weights`` (engine.modal.label_modes)."""
    has_lag_states = any(s.order is None for s in result.states)
    n_blades = max([s.coordinate.blade or 0 for s in result.states] + [1])
    classifier = AeroLagClassifier() if has_lag_states else None
    modes = label_modes(result.modes, labeler, mass_weights, classifier, n_blades)
    return dataclasses.replace(result, modes=tuple(modes))
