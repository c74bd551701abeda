"""Loaders of the aerodynamic OpenFAST input files (AeroDyn v15, airfoil tables, InflowWind).

Each loader returns a frozen dataclass of the file's content in SI units (angles kept in degrees
where the file gives degrees, named ``*_deg``). Malformed files raise
:class:`engine.core.validation.InputError` naming the file, the line and the field.

Files (OpenFAST documentation, AeroDyn v15 and InflowWind input formats):

- AeroDyn blade file: ``NumBlNds`` rows of ``BlSpn BlCrvAC BlSwpAC BlCrvAng BlTwist BlChord BlAFID``.
- Airfoil file (AirfoilInfo v1.01): ``Re``, ``InclUAdata`` with the unsteady coefficients
  (``alpha0``, ``C_nalpha``, ``T_f0``, ...), then ``NumAlf`` rows of ``Alpha Cl Cd Cm``.
- AeroDyn primary file: air density, BEM options (tip/hub loss, tangential induction, drag in the
  induction), airfoil and blade file names.
- InflowWind file: steady wind speed, reference height and power-law exponent.
"""
from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from types import MappingProxyType
from typing import Mapping, Optional

import numpy as np

from engine.core.validation import InputError

from engine.io.openfast_deck import PATH_COMMA_FORMAT, OpenFastFile, read_openfast_file

__all__ = ["AeroBladeFile", "AirfoilTable", "UnsteadyAirfoilCoefficients", "AeroDynSettings",
           "InflowWindSettings", "load_aero_blade", "load_airfoil", "load_aerodyn",
           "load_inflow_wind", "DEFAULT_AIR_DENSITY", "DEFAULT_KINEMATIC_VISCOSITY"]

#: AeroDyn's defaults when the file says "default" (OpenFAST glue code, sea-level air).
DEFAULT_AIR_DENSITY = 1.225          # kg/m^3
DEFAULT_KINEMATIC_VISCOSITY = 1.464e-5  # m^2/s
DEFAULT_SPEED_OF_SOUND = 335.0       # m/s


# ------------------------------------------------------------------------------------------------
@dataclass(frozen=True)
class AeroBladeFile:
    """Distributed aerodynamic blade properties (AeroDyn v15 blade file).

    Attributes
    ----------
    path : Path
    span : ndarray
        ``BlSpn``: distance along the blade pitch axis from the blade root, m (increasing).
    curve_ac, sweep_ac : ndarray
        Out-of-plane and in-plane offsets of the aerodynamic centre, m.
    curve_angle_deg : ndarray
        Local blade curvature angle, deg.
    twist_deg : ndarray
        Aerodynamic twist, deg, positive towards feather (reduces the angle of attack).
    chord : ndarray
        Chord length, m (> 0).
    airfoil_id : ndarray of int
        1-based index into the AeroDyn airfoil list.
    """

    path: Path
    span: np.ndarray
    curve_ac: np.ndarray
    sweep_ac: np.ndarray
    curve_angle_deg: np.ndarray
    twist_deg: np.ndarray
    chord: np.ndarray
    airfoil_id: np.ndarray

    @property
    def n_nodes(self) -> int:
        return int(self.span.size)


_BLADE_COLUMNS = ("BlSpn", "BlCrvAC", "BlSwpAC", "BlCrvAng", "BlTwist", "BlChord", "BlAFID")


def load_aero_blade(path) -> AeroBladeFile:
    """Read an AeroDyn v15 blade file (``NumBlNds`` followed by two header lines and the table)."""
    f = read_openfast_file(path, PATH_COMMA_FORMAT)
    n = f.integer("NumBlNds", low=2, high=10**6)
    start = f.find("NumBlNds") + 3
    data, where = f.table(start, n, _BLADE_COLUMNS, "blade table")
    span, chord, afid = data[:, 0], data[:, 5], data[:, 6]
    for k in range(n):
        if k > 0 and span[k] <= span[k - 1]:
            raise f.error(where[k], f"blade table row {k + 1} column BlSpn",
                          f"must increase along the blade, got {span[k]:g} after {span[k - 1]:g}")
        if chord[k] <= 0:
            raise f.error(where[k], f"blade table row {k + 1} column BlChord",
                          f"must be > 0 m, got {chord[k]:g}")
        if afid[k] < 1 or afid[k] != int(afid[k]):
            raise f.error(where[k], f"blade table row {k + 1} column BlAFID",
                          f"must be an integer >= 1, got {afid[k]:g}")
    if span[0] < 0:
        raise f.error(where[0], "blade table row 1 column BlSpn", f"must be >= 0 m, got {span[0]:g}")
    return AeroBladeFile(path=f.path, span=span.copy(), curve_ac=data[:, 1].copy(),
                         sweep_ac=data[:, 2].copy(), curve_angle_deg=data[:, 3].copy(),
                         twist_deg=data[:, 4].copy(), chord=chord.copy(),
                         airfoil_id=afid.astype(int))


# ------------------------------------------------------------------------------------------------
@dataclass(frozen=True)
class UnsteadyAirfoilCoefficients:
    """Unsteady-aerodynamics coefficients of an airfoil table (AirfoilInfo ``InclUAdata``).

    Attributes
    ----------
    alpha0_deg : float
        Zero-lift angle of attack, deg.
    alpha1_deg, alpha2_deg : float
        Angles where the separation point is f = 0.7 above/below alpha0 (about the stall angles), deg.
    c_nalpha : float
        Slope of the normal-force coefficient curve, 1/rad.
    t_f0 : float
        Separation-point time constant (semi-chord time), -.
    cn1, cn2 : float
        Critical normal-force coefficients at leading-edge separation (positive/negative).
    cd0, cm0 : float
        Drag and quarter-chord moment coefficients at zero lift.
    values : Mapping[str, float or None]
        Every coefficient by its file key (``None`` where the file says "default").
    """

    alpha0_deg: float
    alpha1_deg: float
    alpha2_deg: float
    c_nalpha: float
    t_f0: float
    cn1: float
    cn2: float
    cd0: float
    cm0: float
    values: Mapping


_UA_KEYS = ("alpha0", "alpha1", "alpha2", "eta_e", "C_nalpha", "T_f0", "T_V0", "T_p", "T_VL", "b1",
            "b2", "b5", "A1", "A2", "A5", "S1", "S2", "S3", "S4", "Cn1", "Cn2", "St_sh", "Cd0", "Cm0",
            "k0", "k1", "k2", "k3", "k1_hat", "x_cp_bar", "UACutout", "filtCutOff")
_UA_DEFAULTS = {"T_f0": 3.0, "T_V0": 6.0, "T_p": 1.7, "T_VL": 11.0, "b1": 0.14, "b2": 0.53,
                "b5": 5.0, "A1": 0.3, "A2": 0.7, "A5": 1.0, "St_sh": 0.19, "x_cp_bar": 0.2,
                "UACutout": 45.0, "filtCutOff": 0.5, "eta_e": 1.0}


@dataclass(frozen=True)
class AirfoilTable:
    """Static polar of one airfoil (first table of an AirfoilInfo v1.01 file).

    Attributes
    ----------
    path : Path
    name : str
        File stem, e.g. ``"DU25_A17"``.
    reynolds_millions : float
        Reynolds number of the table, millions.
    alpha_deg : ndarray
        Angles of attack, deg, strictly increasing.
    cl, cd, cm : ndarray
        Lift, drag and quarter-chord pitching-moment (nose up positive) coefficients.
    unsteady : UnsteadyAirfoilCoefficients or None
        Present when the file has ``InclUAdata = True``.
    n_tables : int
        ``NumTabs`` of the file (only the first table is read: AeroDyn's ``AFTabMod = 1``).
    """

    path: Path
    name: str
    reynolds_millions: float
    alpha_deg: np.ndarray
    cl: np.ndarray
    cd: np.ndarray
    cm: np.ndarray
    unsteady: Optional[UnsteadyAirfoilCoefficients]
    n_tables: int = 1


def _read_unsteady(f: OpenFastFile, start: int) -> UnsteadyAirfoilCoefficients:
    values = {key: f.number(key, default=_UA_DEFAULTS.get(key), start=start) for key in _UA_KEYS}
    return UnsteadyAirfoilCoefficients(
        alpha0_deg=values["alpha0"], alpha1_deg=values["alpha1"], alpha2_deg=values["alpha2"],
        c_nalpha=values["C_nalpha"], t_f0=values["T_f0"], cn1=values["Cn1"], cn2=values["Cn2"],
        cd0=values["Cd0"], cm0=values["Cm0"], values=MappingProxyType(values))


def load_airfoil(path, n_columns: int = 4) -> AirfoilTable:
    """Read the first table of an AirfoilInfo v1.01 file.

    Parameters
    ----------
    path : path-like
    n_columns : int
        3 (alpha, Cl, Cd) or 4 (with Cm, as AeroDyn's ``InCol_Cm = 4``).
    """
    f = read_openfast_file(path, PATH_COMMA_FORMAT)
    n_tables = f.integer("NumTabs", low=1, high=10**6)
    start = f.find("NumTabs")
    re_m = f.number("Re", start=start, low=0.0)
    has_ua = f.flag("InclUAdata", start=start)
    ua = _read_unsteady(f, f.find("InclUAdata", start)) if has_ua else None
    n_alpha = f.integer("NumAlf", start=start, low=2, high=10**6)
    first = f.find("NumAlf", start) + 1
    cols = ("Alpha", "Cl", "Cd", "Cm")[:n_columns]
    data, where = f.table(first, n_alpha, cols, "polar table")
    alpha = data[:, 0]
    for k in range(1, n_alpha):
        if alpha[k] <= alpha[k - 1]:
            raise f.error(where[k], f"polar table row {k + 1} column Alpha",
                          f"must increase, got {alpha[k]:g} deg after {alpha[k - 1]:g} deg")
    if alpha[0] > -180.0 + 1e-9 or alpha[-1] < 180.0 - 1e-9:
        if not (alpha[0] <= -179.999 and alpha[-1] >= 179.999):
            raise f.error(where[0], "polar table column Alpha",
                          f"must cover [-180, 180] deg, got [{alpha[0]:g}, {alpha[-1]:g}]")
    if np.any(data[:, 2] < 0):
        k = int(np.argmax(data[:, 2] < 0))
        raise f.error(where[k], f"polar table row {k + 1} column Cd",
                      f"must be >= 0, got {data[k, 2]:g}")
    cm = data[:, 3].copy() if n_columns >= 4 else np.zeros(n_alpha)
    return AirfoilTable(path=f.path, name=f.path.stem, reynolds_millions=re_m,
                        alpha_deg=alpha.copy(), cl=data[:, 1].copy(), cd=data[:, 2].copy(), cm=cm,
                        unsteady=ua, n_tables=n_tables)


# ------------------------------------------------------------------------------------------------
@dataclass(frozen=True)
class AeroDynSettings:
    """Settings of the AeroDyn v15 primary input file used by the steady BEM.

    Attributes
    ----------
    path : Path
    air_density : float
        kg/m^3 (``AirDens``; "default" = 1.225).
    kinematic_viscosity : float
        m^2/s (``KinVisc``).
    wake_model : int
        ``WakeMod`` (1 = BEMT).
    tip_loss, hub_loss : bool
        Prandtl tip and hub loss (``TipLoss``, ``HubLoss``).
    tangential_induction : bool
        ``TanInd``: include the tangential induction a'.
    drag_in_axial_induction, drag_in_tangential_induction : bool
        ``AIDrag``, ``TIDrag``: include the drag term in the induction equations.
    induction_tolerance : float or None
        ``IndToler`` (None = default).
    max_iterations : int
        ``MaxIter``.
    airfoil_files : tuple of str
        ``AFNames`` as written in the file (relative to the file's folder).
    table_mode : int
        ``AFTabMod`` (1 = first table of each airfoil file only, the model's interpolation; 2 and 3
        interpolate between tables, which the model does not: it uses the first table).
    blade_files : tuple of str
        ``ADBlFile(1..3)``.
    """

    path: Path
    air_density: float
    kinematic_viscosity: float
    wake_model: int
    tip_loss: bool
    hub_loss: bool
    tangential_induction: bool
    drag_in_axial_induction: bool
    drag_in_tangential_induction: bool
    induction_tolerance: Optional[float]
    max_iterations: int
    airfoil_files: tuple
    blade_files: tuple
    table_mode: int = 1


def load_aerodyn(path) -> AeroDynSettings:
    """Read the AeroDyn v15 primary input file."""
    f = read_openfast_file(path, PATH_COMMA_FORMAT)
    rho = f.number("AirDens", default=DEFAULT_AIR_DENSITY, low=1e-6, high=2000.0)
    nu = f.number("KinVisc", default=DEFAULT_KINEMATIC_VISCOSITY, low=0.0)
    wake = f.integer("WakeMod", low=0, high=3)
    tol_token, tol_line = f.raw("IndToler")
    tol = None if tol_token.lower() == "default" else f.number("IndToler", low=0.0)
    n_af = f.integer("NumAFfiles", low=1, high=1000)
    i0 = f.find("NumAFfiles") + 1
    names = []
    for k in range(n_af):
        i = i0 + k
        if i >= len(f.lines) or not f.lines[i].strip():
            raise f.error(i if i < len(f.lines) else None, f"AFNames({k + 1})",
                          f"expected {n_af} airfoil file names, found {k}")
        token = f.lines[i].split()[0]
        if not (token.startswith('"') and token.endswith('"')):
            raise f.error(i, f"AFNames({k + 1})", f"expected a quoted file name, got {token!r}")
        names.append(token.strip('"'))
    blades = []
    for b in (1, 2, 3):
        try:
            blades.append(f.string(f"ADBlFile({b})"))
        except InputError:
            if b == 1:
                raise
    return AeroDynSettings(path=f.path, air_density=rho, kinematic_viscosity=nu, wake_model=wake,
                           tip_loss=f.flag("TipLoss"), hub_loss=f.flag("HubLoss"),
                           tangential_induction=f.flag("TanInd"),
                           drag_in_axial_induction=f.flag("AIDrag"),
                           drag_in_tangential_induction=f.flag("TIDrag"),
                           induction_tolerance=tol,
                           max_iterations=f.integer("MaxIter", low=1, high=10**6),
                           airfoil_files=tuple(names), blade_files=tuple(blades),
                           table_mode=f.integer("AFTabMod", low=1, high=3) if f.has("AFTabMod") else 1)


# ------------------------------------------------------------------------------------------------
@dataclass(frozen=True)
class InflowWindSettings:
    """Steady-wind settings of an InflowWind input file.

    Attributes
    ----------
    path : Path
    wind_type : int
        ``WindType`` (1 = steady).
    wind_speed : float
        ``HWindSpeed``: horizontal wind speed at the reference height, m/s.
    reference_height : float
        ``RefHt``: reference height of the power-law profile, m (the hub height, 90 m for the
        NREL 5-MW).
    shear_exponent : float
        ``PLExp``: power-law exponent a of V(z) = V_H (z / z_H)^a.
    propagation_direction_deg : float
        ``PropagationDir``, deg.
    upflow_angle_deg : float
        ``VFlowAng``, deg.
    """

    path: Path
    wind_type: int
    wind_speed: float
    reference_height: float
    shear_exponent: float
    propagation_direction_deg: float
    upflow_angle_deg: float


def load_inflow_wind(path) -> InflowWindSettings:
    """Read the steady-wind parameters of an InflowWind input file."""
    f = read_openfast_file(path, PATH_COMMA_FORMAT)
    return InflowWindSettings(
        path=f.path, wind_type=f.integer("WindType", low=1, high=7),
        wind_speed=f.number("HWindSpeed", low=0.0, high=200.0),
        reference_height=f.number("RefHt", low=1e-3, high=1e4),
        shear_exponent=f.number("PLExp", low=-1.0, high=2.0),
        propagation_direction_deg=f.number("PropagationDir", low=-360.0, high=360.0),
        upflow_angle_deg=f.number("VFlowAng", low=-90.0, high=90.0))
