"""Turbine definition (structure): the project's own frozen dataclasses, loaded from OpenFAST files.

All quantities are SI: lengths in m, angles in rad, masses in kg, inertias in kg m^2, stiffnesses in
N m^2 (bending) or N m/rad (torsion), damping ratios as fractions of critical (not percent).

Frames (docs/turbine_derivation.md): inertial x downwind, z up, y = z x x; the rotor spins about the
shaft axis pointing downwind; blade-1 azimuth zero pointing down.
"""
from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

from engine.core.units import rpm_to_rad_s
from engine.io import PACKAGE_DATA

import numpy as np

from engine.core.validation import InputError, require
from engine.io.archive_path import as_input_path
from engine.io.openfast_deck import OpenFastFile, read_openfast_file

__all__ = ["BladeStructure", "TowerStructure", "TurbineDefinition", "load_turbine", "DATA_DIR",
           "DEFAULT_ELASTODYN"]

DATA_DIR = PACKAGE_DATA / "nrel5mw"
DEFAULT_ELASTODYN = DATA_DIR / "ElastoDyn.dat"


@dataclass(frozen=True, eq=False)
class BladeStructure:
    """Distributed structural properties of one blade (ElastoDyn blade file).

    Attributes
    ----------
    span_fraction : ndarray
        Station positions as a fraction of the blade length (0 root, 1 tip), increasing.
    structural_twist : ndarray
        Structural twist of the principal axes, rad (positive towards feather, like pitch).
    mass_per_length : ndarray
        Mass per unit length, kg/m (already multiplied by ``AdjBlMs``).
    flap_stiffness, edge_stiffness : ndarray
        Principal bending stiffnesses EI, N m^2 (already multiplied by ``AdjFlSt``/``AdjEdSt``).
    flap_damping_ratio : tuple of float
        Structural damping ratio of flap modes 1 and 2, fraction of critical.
    edge_damping_ratio : float
        Structural damping ratio of edge mode 1, fraction of critical.
    source : str
        File the data came from.
    """

    span_fraction: np.ndarray
    structural_twist: np.ndarray
    mass_per_length: np.ndarray
    flap_stiffness: np.ndarray
    edge_stiffness: np.ndarray
    flap_damping_ratio: tuple = (0.0, 0.0)
    edge_damping_ratio: float = 0.0
    source: str = ""

    def __post_init__(self):
        x = np.asarray(self.span_fraction, dtype=float)
        require(x.ndim == 1 and x.size >= 2, "blade needs at least 2 stations")
        require(abs(x[0]) < 1e-12 and abs(x[-1] - 1) < 1e-12 and np.all(np.diff(x) > 0),
                f"{self.source}: blade span fractions must increase from 0 to 1")
        for name in ("mass_per_length", "flap_stiffness", "edge_stiffness"):
            v = np.asarray(getattr(self, name), dtype=float)
            require(v.shape == x.shape and np.all(v > 0),
                    f"{self.source}: blade {name} must be > 0 at every station")

    def total_mass(self, length: float) -> float:
        """Blade mass in kg for blade length ``length`` (m), trapezoidal rule on the stations."""
        return float(np.trapezoid(self.mass_per_length, self.span_fraction * length))


@dataclass(frozen=True, eq=False)
class TowerStructure:
    """Distributed tower properties (ElastoDyn tower file).

    Attributes
    ----------
    height_fraction : ndarray
        Station heights as a fraction of the tower height above its base (0 base, 1 top).
    mass_per_length : ndarray
        kg/m (times ``AdjTwMa``).
    fa_stiffness, ss_stiffness : ndarray
        Fore-aft and side-side bending stiffness EI, N m^2 (times ``AdjFASt``/``AdjSSSt``).
    fa_damping_ratio, ss_damping_ratio : tuple of float
        Structural damping ratios of modes 1 and 2, fraction of critical.
    """

    height_fraction: np.ndarray
    mass_per_length: np.ndarray
    fa_stiffness: np.ndarray
    ss_stiffness: np.ndarray
    fa_damping_ratio: tuple = (0.0, 0.0)
    ss_damping_ratio: tuple = (0.0, 0.0)
    source: str = ""

    def __post_init__(self):
        x = np.asarray(self.height_fraction, dtype=float)
        require(x.ndim == 1 and x.size >= 2 and abs(x[0]) < 1e-12 and abs(x[-1] - 1) < 1e-12
                and np.all(np.diff(x) > 0), f"{self.source}: tower height fractions must increase from 0 to 1")
        for name in ("mass_per_length", "fa_stiffness", "ss_stiffness"):
            v = np.asarray(getattr(self, name), dtype=float)
            require(v.shape == x.shape and np.all(v > 0), f"{self.source}: tower {name} must be > 0")


@dataclass(frozen=True, eq=False)
class TurbineDefinition:
    """Structural definition of a three-bladed upwind turbine (ElastoDyn configuration).

    Attributes
    ----------
    n_blades : int
    tip_radius : float
        Rotor apex to blade tip along the (coned) blade axis, m.
    hub_radius : float
        Rotor apex to blade root, m.
    precone : float
        Cone angle, rad (ElastoDyn sign: positive tilts the blades downwind).
    shaft_tilt : float
        Shaft tilt, rad (ElastoDyn sign: negative for an upwind rotor whose apex is raised).
    overhang : float
        Distance from the yaw axis to the rotor apex along the shaft, m (negative upwind).
    twr2shft : float
        Vertical distance from the tower top to the shaft, m.
    tower_height, tower_base_height : float
        Tower top and base heights above ground, m.
    hub_mass, hub_inertia : float
        kg and kg m^2 (about the shaft axis).
    hub_cm : float
        Apex to hub centre of mass along the shaft (positive downwind), m.
    nacelle_mass, nacelle_yaw_inertia : float
        kg and kg m^2.
    nacelle_cm : tuple
        Nacelle centre of mass relative to the tower top (downwind, lateral, vertical), m.
    generator_inertia : float
        Generator inertia about the high-speed shaft, kg m^2.
    gearbox_ratio : float
        High-speed / low-speed shaft speed ratio.
    drivetrain_stiffness, drivetrain_damping : float
        Low-speed-shaft torsional spring (N m/rad) and damper (N m s/rad).
    rated_rotor_speed : float
        ElastoDyn's initial (rated) rotor speed, rad/s.
    blades : tuple of BladeStructure
        One per blade.
    tower : TowerStructure
    source : str
    yaw_bearing_mass : float
        Point mass at the tower top (``YawBrMass``), kg; carried with the nacelle (:attr:`top_mass`).
    notes : tuple of str
        What the model leaves out of the deck (e.g. the support structure below the tower base).
    """

    n_blades: int
    tip_radius: float
    hub_radius: float
    precone: float
    shaft_tilt: float
    overhang: float
    twr2shft: float
    tower_height: float
    tower_base_height: float
    hub_mass: float
    hub_inertia: float
    hub_cm: float
    nacelle_mass: float
    nacelle_yaw_inertia: float
    nacelle_cm: tuple
    generator_inertia: float
    gearbox_ratio: float
    drivetrain_stiffness: float
    drivetrain_damping: float
    rated_rotor_speed: float
    blades: tuple
    tower: TowerStructure
    source: str = ""
    yaw_bearing_mass: float = 0.0
    notes: tuple = ()

    @property
    def blade_length(self) -> float:
        """Blade length (root to tip), m."""
        return self.tip_radius - self.hub_radius

    @property
    def tower_length(self) -> float:
        """Flexible tower length (base to top), m."""
        return self.tower_height - self.tower_base_height

    @property
    def hub_height(self) -> float:
        """Height of the rotor apex above ground, m."""
        return self.tower_height + self.twr2shft + self.overhang * np.sin(self.shaft_tilt)

    @property
    def top_mass(self) -> float:
        """Nacelle plus yaw-bearing mass, kg (one rigid body on the tower top)."""
        return self.nacelle_mass + self.yaw_bearing_mass

    @property
    def top_mass_cm(self) -> tuple:
        """Centre of mass of :attr:`top_mass` relative to the tower top (the yaw bearing sits on
        the tower axis at the tower top), m."""
        if self.yaw_bearing_mass == 0:
            return tuple(self.nacelle_cm)
        return tuple(self.nacelle_mass * c / self.top_mass for c in self.nacelle_cm)

    @property
    def blade_mass(self) -> float:
        """Mass of blade 1, kg."""
        return self.blades[0].total_mass(self.blade_length)

    @property
    def rotor_mass(self) -> float:
        """Blades plus hub, kg."""
        return sum(b.total_mass(self.blade_length) for b in self.blades) + self.hub_mass

    @property
    def generator_inertia_lss(self) -> float:
        """Generator inertia seen from the low-speed shaft, GenIner * GBRatio^2, kg m^2."""
        return self.generator_inertia * self.gearbox_ratio ** 2


# --------------------------------------------------------------------------------------------------
def _resolve(base: Path, name: str, ed: OpenFastFile, field_name: str) -> Path:
    rel = Path(name.replace("\\", "/"))
    p = base / rel  # an absolute ``rel`` replaces the folder (not in an archive)
    if p.is_file():
        return p
    alt = base / rel.name
    if alt.is_file():
        return alt
    raise InputError(f"{ed.path.name}, line {ed.find(field_name) + 1}: field {field_name}: file "
                     f"{name!r} not found (looked in {str(base)!r})")


def _percent(f: OpenFastFile, *keys: str) -> float:
    """A damping ratio given in percent of critical under one of the spellings ``keys``
    (``BldFlDmp(1)`` in the NREL 5-MW files, ``BldFlDmp1`` in newer ones), as a fraction."""
    return f.number(f.key_of(*keys), 0, 100) / 100


def _read_blade(path: Path) -> BladeStructure:
    f = read_openfast_file(path)
    n = f.integer("NBlInpSt", low=2)
    t = f.section_table("DISTRIBUTED BLADE PROPERTIES", n,
                ("BlFract", "StrcTwst", "BMassDen", "FlpStff", "EdgStff"))
    adj_m = f.number("AdjBlMs", 1e-6)
    adj_f = f.number("AdjFlSt", 1e-6)
    adj_e = f.number("AdjEdSt", 1e-6)
    return BladeStructure(
        span_fraction=t["BlFract"], structural_twist=np.radians(t["StrcTwst"]),
        mass_per_length=adj_m * t["BMassDen"], flap_stiffness=adj_f * t["FlpStff"],
        edge_stiffness=adj_e * t["EdgStff"],
        flap_damping_ratio=(_percent(f, "BldFlDmp(1)", "BldFlDmp1"), _percent(f, "BldFlDmp(2)", "BldFlDmp2")),
        edge_damping_ratio=_percent(f, "BldEdDmp(1)", "BldEdDmp1"), source=path.name)


def _read_tower(path: Path) -> TowerStructure:
    f = read_openfast_file(path)
    n = f.integer("NTwInpSt", low=2)
    t = f.section_table("DISTRIBUTED TOWER PROPERTIES", n, ("HtFract", "TMassDen", "TwFAStif", "TwSSStif"))
    return TowerStructure(
        height_fraction=t["HtFract"], mass_per_length=f.number("AdjTwMa", 1e-6) * t["TMassDen"],
        fa_stiffness=f.number("AdjFASt", 1e-6) * t["TwFAStif"],
        ss_stiffness=f.number("AdjSSSt", 1e-6) * t["TwSSStif"],
        fa_damping_ratio=(_percent(f, "TwrFADmp(1)", "TwrFADmp1"), _percent(f, "TwrFADmp(2)", "TwrFADmp2")),
        ss_damping_ratio=(_percent(f, "TwrSSDmp(1)", "TwrSSDmp1"), _percent(f, "TwrSSDmp(2)", "TwrSSDmp2")),
        source=path.name)


def load_turbine(elastodyn_file=None) -> TurbineDefinition:
    """Load a turbine from an OpenFAST ElastoDyn input file and its blade and tower files.

    Parameters
    ----------
    elastodyn_file : path, optional
        ElastoDyn main input file; default the NREL 5-MW file shipped in ``engine/data/nrel5mw``.

    Raises
    ------
    InputError
        Missing file, missing field or malformed value (the message names file, line and field).
    """
    path = as_input_path(elastodyn_file) if elastodyn_file is not None else DEFAULT_ELASTODYN
    ed = read_openfast_file(path)
    nb = ed.integer("NumBl", low=1)
    require(nb == 3, f"{path.name}, line {ed.find('NumBl') + 1}: field NumBl: only 3-bladed rotors are "
                     f"supported, got {nb}")
    tip = ed.number("TipRad", 0)
    hub = ed.number("HubRad", 0)
    require(tip > hub, f"{path.name}, line {ed.find('TipRad') + 1}: field TipRad: must exceed HubRad "
                       f"({hub:g} m), got {tip:g}")
    precones = [ed.number(ed.key_of(f"PreCone({j})", f"PreCone{j}"), -45, 45) for j in range(1, nb + 1)]
    require(len(set(precones)) == 1, f"{path.name}: PreCone must be the same for every blade, got {precones}")
    base = path.parent
    blade_keys = [ed.key_of(f"BldFile({j})", f"BldFile{j}") for j in range(1, nb + 1)]
    blade_files = [_resolve(base, ed.string(k), ed, k) for k in blade_keys]
    cache = {}
    blades = []
    for bf in blade_files:
        if bf not in cache:
            cache[bf] = _read_blade(bf)
        blades.append(cache[bf])
    tower = _read_tower(_resolve(base, ed.string("TwrFile"), ed, "TwrFile"))
    tower_height = ed.number("TowerHt", 0)
    tower_base = ed.number("TowerBsHt", -1e3, 1e3)
    require(tower_height > tower_base, f"{path.name}, line {ed.find('TowerHt') + 1}: field TowerHt: must "
                                       f"exceed TowerBsHt ({tower_base:g} m), got {tower_height:g}")
    notes = ()
    if tower_base != 0:
        notes = (f"the tower is clamped at its base height {tower_base:g} m (TowerBsHt); the support "
                 f"structure below it is not modelled",)
    return TurbineDefinition(
        n_blades=nb, tip_radius=tip, hub_radius=hub, precone=np.radians(precones[0]),
        shaft_tilt=np.radians(ed.number("ShftTilt", -90, 90)), overhang=ed.number("OverHang"),
        twr2shft=ed.number("Twr2Shft"), tower_height=tower_height, tower_base_height=tower_base,
        hub_mass=ed.number("HubMass", 0), hub_inertia=ed.number("HubIner", 0), hub_cm=ed.number("HubCM"),
        nacelle_mass=ed.number("NacMass", 0), nacelle_yaw_inertia=ed.number("NacYIner", 0),
        nacelle_cm=(ed.number("NacCMxn"), ed.number("NacCMyn"), ed.number("NacCMzn")),
        generator_inertia=ed.number("GenIner", 0), gearbox_ratio=ed.number("GBRatio", 1e-6),
        drivetrain_stiffness=ed.number("DTTorSpr", 1e-6), drivetrain_damping=ed.number("DTTorDmp", 0),
        rated_rotor_speed=rpm_to_rad_s(ed.number("RotSpeed", 0)), blades=tuple(blades), tower=tower,
        source=path.name, yaw_bearing_mass=ed.number("YawBrMass", 0) if ed.has("YawBrMass") else 0.0,
        notes=notes)
