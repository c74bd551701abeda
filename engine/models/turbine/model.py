"""The aeroelastic turbine model of the dashboard (MODELS.md section 3): one frozen dataclass of the
turbine, its operating and anisotropy parameters, with its steady state and its linear periodic
system. The turbine is a built-in reference turbine (``turbine="nrel5mw"``, the default, or
``"iea15mw"``) or any OpenFAST deck by the path of its main file (``turbine="path/Main.fst"``,
optionally ``schedule="ops.csv"``), see :mod:`engine.models.turbine.catalog`.

::

    model = TurbineModel.operating_point(11.4)             # rpm and pitch from the schedule
    model = TurbineModel.operating_point(9.0, turbine="iea15mw")
    model.steady().thrust                                   # N, aerodynamic rotor thrust
    result = analyze(model.system(), method="floquet")      # engine modal analysis
    result = label_aerodynamic_modes(result)                # "aero lag" modes (see below)

Units of the fields: m/s, rpm, deg, kg (the units of the CLI and the dashboard sliders).

Isotropic conditions (:attr:`TurbineModel.is_isotropic`): no shear, no yaw error, no gravity,
``tilt=False`` (zero shaft tilt and the inflow following the steady tower-top rotation, see
:class:`engine.models.turbine.aeroelastic.AeroConditions`), no ice, equal blades. Then the steady state
is solved at one azimuth and the linear system is isotropic to round-off (Coleman = Floquet).
Otherwise the steady state is periodic (finite differences over one revolution).
"""
from __future__ import annotations

import dataclasses
import functools
import math
from dataclasses import dataclass
from typing import ClassVar
from functools import cached_property

import numpy as np

from engine.modal.labels import Labelling, label_modes
from engine.modal.results import ModalResult
from engine.modal.openfast_labels import openfast_labeler
from engine.core.propagator import shape_sample_count
from engine.core.system import PeriodicSystem
from engine.core.units import rpm_to_rad_s
from engine.core.validation import check_range, require
from engine.io.archive_path import is_archive_key
from engine.models.parameters import ROTOR_SPEED, ModelBase, SweepAxis, parameter
from engine.models.turbine.aero import integrate_rotor_loads, load_aero_rotor
from engine.models.turbine.aeroelastic import AeroConditions, AeroelasticModel
from engine.models.turbine.catalog import BUILT_IN_TURBINES, DEFAULT_TURBINE, TurbineDeck, turbine_deck
from engine.models.turbine.linearization import linearize
from engine.models.turbine.schedule import load_operating_schedule
from engine.models.turbine.steady_state import SteadyState, solve_steady_state
from engine.models.turbine.structure import StructuralParameters, TurbineStructure, structural_basis

__all__ = ["TurbineModel", "SteadyResult", "label_aerodynamic_modes",
           "AERO_LAG_LABEL", "AeroLagClassifier", "default_schedule", "floquet_step_count", "multiblade_step_count"]

AERO_LAG_LABEL = "aero lag"
#: declared upper bound of the ice mass, kg; each turbine accepts up to about its blade mass
#: (:attr:`TurbineDeck.max_ice_mass`: 20 t for the NREL 5-MW, 70 t for the IEA 15-MW)
MAX_ICE_MASS = 100000.0


@functools.lru_cache(maxsize=8)
def _turbine(deck: TurbineDeck, tilt: bool):
    t = deck.definition
    return t if tilt else dataclasses.replace(t, shaft_tilt=0.0)


@functools.lru_cache(maxsize=8)
def _structure(deck: TurbineDeck, tilt: bool, params: StructuralParameters) -> TurbineStructure:
    """The structural model, built once per process, turbine and structural parameters: it does not
    depend on the inflow (wind speed, shear, yaw), so a change of those reuses it. Read-only."""
    return TurbineStructure(_turbine(deck, tilt), params)


@functools.lru_cache(maxsize=8)
def _aero_rotor(deck: TurbineDeck, tilt: bool):
    require(deck.has_aerodynamics, f"turbine {deck.name!r} has no aerodynamics (CompAero = 0): use "
                                   f"aero=False (--no-aero)")
    return load_aero_rotor(deck.aerodyn_file, deck.inflow_file, turbine=_turbine(deck, tilt))


@functools.lru_cache(maxsize=1)
def default_schedule():
    """The NREL 5-MW operating schedule (cached)."""
    return load_operating_schedule()


_TURBINE_DOC = ("Turbine: " + ", ".join(f"{k} ({v.title})" for k, v in BUILT_IN_TURBINES.items())
                + ", the path of an OpenFAST main file (.fst) whose ElastoDyn, AeroDyn 15 and "
                  "InflowWind files are read (tower clamped at its base height), or of a zipped deck (.zip: "
                  "its one .fst file, and its one .csv file as the operating schedule).")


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
_AERO = dict(relevant_when="aero")


@dataclass(frozen=True)
class TurbineModel(ModelBase):
    """Aeroelastic turbine model (the NREL 5-MW by default) at one operating point.

    Every field is a declared :func:`~engine.models.parameters.parameter` (unit, bounds, doc: the
    command line and the dashboard are generated from them). ``rpm`` and ``pitch`` may be None:
    then they come from the operating schedule at ``wind_speed`` (:attr:`operating_rpm`,
    :attr:`operating_pitch`), also along a wind-speed sweep.
    """

    NAME: ClassVar[str] = "turbine"
    TITLE: ClassVar[str] = "Aeroelastic turbine"
    DESCRIPTION: ClassVar[str] = (
        "Reference turbine (NREL 5-MW, IEA Wind 15-MW) or any OpenFAST deck: flexible "
        "blades (1st/2nd flap, 1st edge), tower fore-aft and "
        "side-side bending, drivetrain torsion; BEM aerodynamics with Oye dynamic stall about the steady "
        "(or, with anisotropy, periodic) operating state. Shear, yaw error, gravity, shaft tilt, ice on "
        "blade 1, unequal blade stiffness and pitch offsets make the rotor anisotropic.")
    SWEEP_AXES: ClassVar[tuple] = (SweepAxis("wind_speed", "m/s", (4.0, 24.0, 11), "wind speed"),
                                   SweepAxis("rotor_speed", "rpm", (4.0, 14.0, 11), "rotor speed"))
    CONDITIONS: ClassVar[dict] = {"uses_wind_speed": "without aerodynamics when rpm and pitch are both set"}

    wind_speed: float = parameter(
        11.4, unit="m/s", bounds=(0.0, 50.0), step=0.1, label="Wind speed", relevant_when="uses_wind_speed",
        doc="Hub-height wind speed V_H. The schedules cover 3 to 25 m/s (NREL 5-MW, rated 11.4) and "
            "0.5 to 25 m/s (IEA 15-MW, rated 10.7).")
    rpm: float | None = parameter(
        None, kind="optional_float", unit="rpm", bounds=(0.0, 30.0), step=0.1, role=ROTOR_SPEED, label="Rotor speed",
        doc="Mean rotor speed Omega; unset: from the operating schedule at the wind speed.")
    pitch: float | None = parameter(
        None, kind="optional_float", unit="deg", bounds=(-10.0, 90.0), step=0.5, label="Blade pitch",
        doc="Collective blade pitch (positive to feather); unset: from the operating schedule.")
    shear_exponent: float = parameter(
        0.0, unit="-", bounds=(0.0, 1.0), step=0.01, isotropic=0.0, group="anisotropy", label="Wind shear exponent",
        doc="Power-law shear V(z) = V_H (z/z_H)^a: 0 isotropic, 0.2 normal, 0.55 extreme.", **_AERO)
    yaw_error: float = parameter(
        0.0, unit="deg", bounds=(-45.0, 45.0), step=1.0, isotropic=0.0, group="anisotropy", label="Yaw error",
        doc="Angle between wind and rotor axis (no skewed-wake correction in the BEM).", **_AERO)
    ice_mass: float = parameter(
        0.0, unit="kg", bounds=(0.0, MAX_ICE_MASS), step=10.0, isotropic=0.0, group="anisotropy",
        label="Ice mass on blade 1",
        doc="Added mass along blade 1 (IEC ice distribution): icing or mass unbalance; up to about the "
            "blade mass (20 t NREL 5-MW, 70 t IEA 15-MW).")
    gravity: bool = parameter(True, isotropic=False, group="anisotropy", label="Gravity",
                              doc="Gravity loads (periodic in the rotating blades).")
    aero: bool = parameter(True, group="model", label="Aerodynamics",
                           doc="BEM strip aerodynamics with Oye dynamic stall; off: structure only.")
    blade_stiffness_factors: tuple = parameter(
        (1.0, 1.0, 1.0), unit="-", bounds=(0.1, 10.0), step=0.01, isotropic="mean", group="anisotropy",
        label="Blade stiffness factors", doc="Factors on the bending stiffness of each blade.")
    pitch_offsets: tuple = parameter(
        (0.0, 0.0, 0.0), unit="deg", bounds=(-10.0, 10.0), step=0.1, isotropic="mean", group="anisotropy",
        label="Pitch offsets", doc="Pitch misalignment of each blade, added to the collective pitch.")
    dynamic_stall: bool = parameter(True, group="model", label="Dynamic stall",
                                    doc="Oye separation states; off: quasi-steady lift.", **_AERO)
    tilt: bool = parameter(
        True, isotropic=False, group="anisotropy", label="Shaft tilt",
        doc="The turbine's shaft tilt (5 deg NREL 5-MW, 6 deg IEA 15-MW) and the full "
            "effect of the tower-top rotation on the inflow; "
            "off: zero tilt, the steady tower-top rotation folded into the inflow direction.", **_AERO)
    n_tower_modes: int = parameter(2, bounds=(1, 2), group="model", label="Tower modes per direction",
                                   doc="Bending modes per tower direction (fore-aft and side-side).")
    n_intervals: int = parameter(48, bounds=(8, 512), group="model", label="Steady-state intervals",
                                 doc="Finite-difference intervals per revolution of the periodic steady state.")
    turbine: str = parameter(
        DEFAULT_TURBINE, kind="text", choices=tuple(BUILT_IN_TURBINES), group="turbine", label="Turbine",
        doc=_TURBINE_DOC)
    schedule: str = parameter(
        "", kind="text", group="turbine", label="Operating schedule",
        doc="CSV file wind_speed_m_s,rotor_speed_rpm,pitch_deg of the turbine's steady schedule; empty: the "
            "built-in turbine's own (a deck given by path has none: then set rpm and pitch).")

    def __post_init__(self):
        self.validate_parameters()
        deck = self.deck  # loads the turbine (InputError naming file, line and field)
        require(self.ice_mass <= deck.max_ice_mass,
                f"ice_mass must be in [0, {deck.max_ice_mass:g}] kg for turbine {self.turbine!r} (about its "
                f"blade mass, {deck.definition.blade_mass:.0f} kg), got {self.ice_mass!r}")
        rpm = self.operating_rpm  # resolves the schedule (InputError outside it)
        self.operating_pitch
        if self.aero:
            require(rpm > 0, f"the aerodynamic model needs rpm > 0 (got {rpm:g}); use aero=False "
                             f"(--no-aero) at standstill")
            require(deck.has_aerodynamics, f"turbine {self.turbine!r} has no aerodynamics (CompAero = 0): "
                                           f"use aero=False (--no-aero)")

    def __getstate__(self):
        """Pickled state: the declared fields only. The cached turbine data, structure and steady
        state stay behind (a worker process loads the turbine once, from its own cache); a zipped
        deck loaded from bytes (``turbine="zip:..."``) travels with its archive, which a worker
        unpacks once per archive (:mod:`engine.io.archive_path`)."""
        names = {f.name for f in dataclasses.fields(self)}
        state = {k: v for k, v in self.__dict__.items() if k in names}
        if is_archive_key(self.turbine):
            state["_archive"] = self.deck.archive
        return state

    def __setstate__(self, state):
        # the archive stays referenced by the model, so the process holds it until the deck is loaded
        self.__dict__.update(state)

    @cached_property
    def deck(self) -> TurbineDeck:
        """The turbine (:func:`engine.models.turbine.catalog.turbine_deck`, cached per process)."""
        return turbine_deck(self.turbine, self.schedule or None)

    def preload(self) -> None:
        """Load what every operating point of this turbine shares within a process (the deck,
        the structural mode basis, the aerodynamic rotor with its polars), so worker processes
        forked afterwards (a sweep's process pool) inherit it instead of each loading it again."""
        structural_basis(_turbine(self.deck, self.tilt))
        if self.aero:
            _aero_rotor(self.deck, self.tilt)

    def interface_bounds(self) -> dict:
        """Slider ranges of this turbine: the ice mass up to about its blade mass, the rotor speed
        up to about 2.5 times its rated speed (:class:`TurbineDeck`)."""
        d = self.deck
        return {"ice_mass": (0.0, d.max_ice_mass), "rpm": (0.0, d.max_rotor_speed_rpm)}

    def drawing_proportions(self) -> dict:
        """The turbine's proportions for a drawing with tower length 1 (rotor radius, shaft height
        above the tower top, overhang upwind; :attr:`TurbineDeck.geometry`)."""
        return dict(self.deck.geometry)

    @property
    def notes(self) -> tuple:
        """What the model leaves out of the turbine's deck (for the interfaces to show)."""
        return self.deck.notes

    @cached_property
    def _scheduled(self):
        if self.rpm is not None and self.pitch is not None:
            return None
        return self.deck.require_schedule().at(self.wind_speed)

    @property
    def uses_wind_speed(self) -> bool:
        """Whether the wind speed has an effect: it sets the inflow of the aerodynamics and, when
        rpm or pitch is unset, the scheduled rotor speed and pitch. Structure only (``aero=False``)
        with rpm and pitch both set, it means nothing."""
        return self.aero or self.rpm is None or self.pitch is None

    @property
    def operating_rpm(self) -> float:
        """Rotor speed of the operating point, rpm (set, or from the schedule)."""
        return self.rpm if self.rpm is not None else check_range("rpm", self._scheduled.rpm, 0.0, 30.0, "rpm")

    @property
    def operating_pitch(self) -> float:
        """Collective pitch of the operating point, deg (set, or from the schedule)."""
        return self.pitch if self.pitch is not None else self._scheduled.pitch_deg

    @classmethod
    def operating_point(cls, wind_speed: float, **overrides) -> "TurbineModel":
        """Model at the schedule's rotor speed and pitch for ``wind_speed`` (m/s) of the turbine
        in ``overrides`` (default NREL 5-MW); an unknown or out-of-range wind speed, or a turbine
        without a schedule, raises InputError."""
        deck = turbine_deck(overrides.get("turbine", DEFAULT_TURBINE), overrides.get("schedule") or None)
        op = deck.require_schedule().at(wind_speed)
        return cls(wind_speed=op.wind_speed, rpm=op.rpm, pitch=op.pitch_deg, **overrides)

    # ---------------------------------------------------------------------------------------------
    @property
    def rotor_speed(self) -> float:
        """rad/s."""
        return rpm_to_rad_s(self.operating_rpm)

    def parameters(self) -> dict:
        """JSON-serialisable parameters for reporting (the operating rpm and pitch resolved)."""
        d = self.parameter_values()
        d.update(rpm=self.operating_rpm, pitch=self.operating_pitch, isotropic=self.is_isotropic)
        return d

    @cached_property
    def structure(self) -> TurbineStructure:
        params = StructuralParameters(
            rotor_speed=self.rotor_speed, pitch=math.radians(self.operating_pitch),
            pitch_offsets=tuple(math.radians(o) for o in self.pitch_offsets),
            blade_stiffness_factors=self.blade_stiffness_factors, ice_mass=self.ice_mass,
            gravity=self.gravity, generator="locked", n_tower_modes=self.n_tower_modes)
        return _structure(self.deck, self.tilt, params)

    @cached_property
    def aeroelastic(self) -> AeroelasticModel:
        require(self.aero, "this model is structure only (aero=False)")
        cond = AeroConditions(wind_speed=self.wind_speed, shear_exponent=self.shear_exponent,
                              yaw_error=math.radians(self.yaw_error), dynamic_stall=self.dynamic_stall,
                              inflow_follows_tower_top=not self.tilt)
        return AeroelasticModel(self.structure, _aero_rotor(self.deck, self.tilt), cond)

    @cached_property
    def steady_state(self) -> SteadyState:
        """Steady state of the aeroelastic model (constant or periodic)."""
        return solve_steady_state(self.aeroelastic, self.is_isotropic, n_intervals=self.n_intervals)

    def system(self, name: str = "turbine") -> PeriodicSystem:
        """Linear periodic system about the steady state (structure only with ``aero=False``);
        built once per model (its derived caches, e.g. the isotropy check, are kept with it)."""
        sys_ = self._system
        return sys_ if name == sys_.name else dataclasses.replace(sys_, name=name)

    @cached_property
    def _system(self) -> PeriodicSystem:
        if not self.aero:
            sys_ = dataclasses.replace(self.structure.system("turbine"), parameters=self.parameters())
        else:
            sys_ = linearize(self.aeroelastic, self.steady_state, name="turbine", parameters=self.parameters())
            self.aeroelastic.forget_azimuth_terms()
        return sys_

    def labelling(self) -> Labelling:
        """The turbine's mode labels: OpenFAST vocabulary, kinetic-energy shares with the
        structure's generalised masses, and aero lag modes of the Oye states (when aerodynamic)."""
        has_lag_states = any(s.order is None for s in self.system().states)
        return Labelling(labeler=openfast_labeler, weights=self.label_mass_weights(),
                         classifier=AeroLagClassifier() if has_lag_states else None)

    def label_mass_weights(self) -> dict:
        """Generalised mass of every coordinate (local name -> diagonal of M, azimuth mean), kg,
        for the energy-based labels of :func:`label_aerodynamic_modes`."""
        s = self.structure
        m = s.mck(2 * np.pi * np.arange(3) / 3)[0].mean(axis=0)
        return {c.local: float(m[i, i]) for i, c in enumerate(s.coordinates)}

    def modes(self, method: str = "floquet", **options) -> ModalResult:
        """Modal analysis of :meth:`system` (engine method ``method``) with the turbine labels.

        The classical Floquet analysis integrates in multi-blade coordinates (unless
        ``multiblade=False``) with :func:`multiblade_step_count` Magnus steps and the shape
        samples of :func:`floquet_step_count`, the implicit one with :func:`floquet_step_count`
        steps, unless ``n_steps`` is given; an isotropic model's classical Floquet analysis uses
        the closed-form factorisation (engine.methods.floquet, no integration) unless
        ``closed_form=False``.
        """
        from engine.methods.registry import analyze
        system = self.system()
        if method == "floquet":
            options.setdefault("closed_form", True)
            options.setdefault("multiblade", True)
            if "n_steps" not in options:
                options["n_steps"] = (multiblade_step_count(system) if options["multiblade"]
                                      else floquet_step_count(system))
                # the shapes keep the samples of the blade-frame step count (harmonics of fast modes)
                options.setdefault("n_samples", shape_sample_count(system, floquet_step_count(system)))
        elif method == "implicit-floquet" and "n_steps" not in options:
            options["n_steps"] = floquet_step_count(system)
        return analyze(system, method=method, labelling=self.labelling(), **options)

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
                            wind_speed=self.wind_speed, rpm=self.operating_rpm, pitch=self.operating_pitch,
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
                            tip_edge_deflection=float(edge.mean()),
                            tip_flap_range=(float(flap.min()), float(flap.max())),
                            tip_edge_range=(float(edge.min()), float(edge.max())), wind_speed=self.wind_speed,
                            rpm=self.operating_rpm, pitch=self.operating_pitch, periodic=not self.is_isotropic,
                            residual=0.0,
                            iterations=0)


# ==================================================================================================
#: error measure (h rho)^6 (Omega/rho)^2 allowed in the turbine's Floquet analyses (see below)
FLOQUET_ERROR_MEASURE = 0.15
#: largest h rho (convergence of the Magnus series needs the step's integral of |A| below pi)
FLOQUET_MAX_STEP_RADIUS = 3.0
#: fewest Magnus steps per period of the turbine's Floquet analyses
FLOQUET_MIN_STEPS = 64


def floquet_step_count(system: PeriodicSystem) -> int:
    """Sixth-order Magnus steps per period for the aeroelastic turbine: the smallest power of two
    n >= 64 with ``(h rho)^6 (Omega/rho)^2 <= 0.15`` and ``h rho <= 3``, h = T / n, rho the
    spectral radius of A(psi) (1/s), Omega the rotor speed.

    The measure is the generic rule's (:func:`engine.core.propagator.step_count`: the error
    vanishes for constant A and grows with the rate Omega at which A varies), whose bound 1e-6 was
    calibrated on the reference models to about 1e-9 and asks 512 to 2048 steps here. The turbine's
    error constant is far smaller; measured against 2048 steps (eigenvalues of the structural
    modes, relative): rated, 64 steps (measure 0.12): 3.9e-7; 6 m/s, 64 steps (0.63): 2.3e-6,
    128 steps: 3.3e-8; 4 m/s (2.4 rpm), 128 steps (h rho = 4.7): labels change, 256 steps: 7e-8;
    the same with ice + gravity + tilt. So the bound keeps the shown modes within 1e-6 relative
    of the converged values along the schedule (tests/models/turbine/test_fast_paths.py).
    """
    return _doubled_step_count(system, FLOQUET_MAX_STEP_RADIUS, FLOQUET_ERROR_MEASURE)


def _doubled_step_count(system: PeriodicSystem, max_step_radius: float, error_measure: float) -> int:
    """The smallest power of two n >= FLOQUET_MIN_STEPS (at most MAX_STEPS) with the step's
    h rho <= ``max_step_radius`` and (h rho)^6 (Omega/rho)^2 <= ``error_measure`` (rho: the
    spectral radius of A(psi), at least Omega; h = T/n)."""
    from engine.core.propagator import MAX_STEPS, spectral_radius
    om = system.rotor_speed
    rho = max(spectral_radius(system), om)
    n = FLOQUET_MIN_STEPS
    while n < MAX_STEPS:
        hr = system.period / n * rho
        if hr <= max_step_radius and hr ** 6 * (om / rho) ** 2 <= error_measure:
            break
        n *= 2
    return n


#: relaxed bounds of the multi-blade integration (measure, h rho, largest variation of A_B)
MULTIBLADE_ERROR_MEASURE = 1.5
MULTIBLADE_MAX_STEP_RADIUS = 5.0
MULTIBLADE_MAX_VARIATION = 1e-2


def multiblade_step_count(system: PeriodicSystem) -> int:
    """Sixth-order Magnus steps per period for the turbine's Floquet analysis in multi-blade
    coordinates (engine.methods.floquet, ``multiblade=True``): the smallest power of two n >= 64
    with ``(h rho)^6 (Omega/rho)^2 <= 1.5`` and ``h rho <= 5`` when the relative variation of
    A_B over azimuth (:func:`engine.core.coleman.isotropy_check`) is at most 1e-2, else
    :func:`floquet_step_count`.

    In multi-blade coordinates the Magnus error follows the variation of A_B, the anisotropy,
    instead of the 1P-3P blade-tower coupling of A, so the bounds of :func:`floquet_step_count`
    relax tenfold (the step radius to 5: at a slow rotor A_B changes little over a step even
    where the structural modes turn several radians in it). Measured against 4096 blade-frame
    steps (eigenvalues of the shown modes, relative; shear 0.3, 500 kg ice + gravity + tilt,
    shear 0.6 + 20 deg yaw): 4 m/s (2.4 rpm), 128 steps: 2.3e-8 to 3.3e-8 (the blade frame: 256
    steps); 6 and 8 m/s, 64 steps: 1.4e-9 to 2.9e-8 (blade frame: 128); rated to 25 m/s, 64 steps:
    1.5e-9 to 9e-8 (blade frame 64 steps: up to 9.8e-7 at 18 m/s). With more anisotropy (5 t
    of ice, stiffness factors 1.3/0.8/1) the halved counts reach 2e-6, hence the variation bound
    (tests/models/turbine/test_fast_paths.py).
    """
    from engine.core.coleman import isotropy_check
    if isotropy_check(system).variation > MULTIBLADE_MAX_VARIATION:
        return floquet_step_count(system)
    return _doubled_step_count(system, MULTIBLADE_MAX_STEP_RADIUS, MULTIBLADE_ERROR_MEASURE)


@dataclass(frozen=True)
class AeroLagClassifier:
    """``classifier`` of the turbine's Labelling: a mode whose participation factors lie
    mostly (> 1/2) in the dynamic-stall (Oye) states (``Mode.first_order_share``, independent of
    the states' units) is an aerodynamic lag mode, labelled ``"aero lag"`` instead of pushing the
    counts of the structural modes ("1st flap FW (6)"). Measured at rated: lag modes have shares
    of 1.00, structural modes 0.00 (tests/models/turbine/test_aeroelastic_modes.py)."""

    threshold: float = 0.5

    def __call__(self, mode) -> str | None:
        return AERO_LAG_LABEL if mode.first_order_share > self.threshold else None


def label_aerodynamic_modes(result: ModalResult, mass_weights: dict | None = None,
                            labeler=openfast_labeler) -> ModalResult:
    """Relabel a result of a turbine system built without the labelling hooks of
    :meth:`TurbineModel.system` (e.g. the reference model): aero lag modes by
    :class:`AeroLagClassifier` (when the system has first-order states), the others by the
    kinetic-energy share with ``mass_weights`` (engine.modal.labels.label_modes)."""
    has_lag_states = any(s.order is None for s in result.states)
    n_blades = max([s.coordinate.blade or 0 for s in result.states] + [1])
    classifier = AeroLagClassifier() if has_lag_states else None
    modes = label_modes(result.modes, labeler, mass_weights, classifier, n_blades)
    return dataclasses.replace(result, modes=tuple(modes))
