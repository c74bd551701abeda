"""Aerodynamic rotor: blade sections (radius, quadrature weight, chord, twist, polar), geometry.

AeroDyn v15 is node based: the blade file lists nodes (BlSpn from the blade root, the first node at
the root, r = HubRad, the last at the tip), the section loads are computed at the nodes and carried
between them on a line mesh with linear shape functions, so the rotor loads are the node-to-node
(trapezoidal) integral of the nodal loads per unit length. The aerodynamic *sections* used here
are all the nodes, root and tip included, with the trapezoidal weights

.. math:: w_k = \\tfrac12 (r_{k+1} - r_{k-1}), \\qquad w_0 = \\tfrac12 (r_1 - r_0), \\qquad
    w_N = \\tfrac12 (r_N - r_{N-1}),

so that :math:`\\int f\\,dr = \\sum_k f_k w_k` for a load linear between nodes; the weights sum to
the blade length.

The root and tip nodes are not unloaded. Where Prandtl's hub or tip loss constant is zero (the
node at the hub radius with HubLoss, the last node with TipLoss: AeroDyn's tip radius for the
loss is the last node, ``zTip``), AeroDyn fixes the inductions at a = 1, a' = 0
(OpenFAST modules/aerodyn/src/BEMT.f90, ``FixedInductions``; BEMTUncoupled.f90,
``BEMTU_InductionWithResidual``) and computes the node's loads as at every node: inflow angle
phi = atan2(V_x (1 - a), V_y (1 + a')) = 0, angle of attack -(twist + pitch), relative speed
V_y (``SetInputs_for_UA_AllNodes``, ``BEMT_CalcOutput``). This is also the limit of the BEM
solution as r approaches the tip (F -> 0 forces phi -> 0 and a -> 1), so the nodal load is
continuous there, not zero. Such sections have ``fixed_induction`` True. Above rated the tip node
is pitched to a strongly negative angle of attack: for the NREL 5-MW at 20 m/s it carries about
-12 kN of thrust and -82 kN m of torque (3.8 % and 2 % of the rotor's).

(Earlier versions of this model took the root and tip nodes as unloaded, with the interior
weights only; AeroDyn v13 was element based, a constant load over each element ``DRNodes``
around its centre, which over-predicted the loads by 1.4 % in thrust and 1.2 % in torque at
16 m/s, 12.1 rpm, 11.89 deg pitch.)
"""
from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Optional

import numpy as np

from engine.core.validation import InputError

from engine.models.turbine.aero.inputs import (AeroBladeFile, AeroDynSettings, load_aero_blade,
                     load_aerodyn, load_airfoil, load_inflow_wind)
from engine.models.turbine.aero.polar import DEFAULT_TAU_F, AirfoilPolar

__all__ = ["AeroRotor", "load_aero_rotor", "sections_from_blade", "fixed_induction_sections", "DATA_DIR"]

from engine.models.turbine.definition import DATA_DIR  # noqa: E402


@dataclass(frozen=True, eq=False)
class AeroRotor:
    """Aerodynamic description of a rotor, in SI units (angles in rad).

    Attributes
    ----------
    n_blades : int
    hub_radius, tip_radius : float
        Rotor apex to blade root / tip along the coned blade axis, m.
    precone : float
        Cone angle, rad (ElastoDyn sign: negative cones the blades upwind).
    shaft_tilt : float
        Shaft tilt, rad (ElastoDyn sign: negative raises the upwind end, the rotor apex).
    hub_height : float
        Height of the rotor apex above ground, m.
    radius : ndarray, shape (n,)
        Section (AeroDyn node) positions along the blade axis from the rotor apex, m.
    width : ndarray, shape (n,)
        Quadrature weights along the blade axis, m: the trapezoidal weights of the nodal loads
        (see the module docstring; they sum to the span of the nodes).
    chord : ndarray, shape (n,)
        m.
    twist : ndarray, shape (n,)
        Aerodynamic twist, rad, positive towards feather.
    airfoil_index : ndarray of int, shape (n,)
        Index into ``polars`` per section.
    polars : tuple of AirfoilPolar
    air_density : float
        kg/m^3.
    reference_height : float
        Reference height z_H of the power-law shear profile, m.
    shear_exponent : float
        Default power-law exponent from the InflowWind file.
    tip_loss, hub_loss, tangential_induction : bool
        BEM options (AeroDyn ``TipLoss``, ``HubLoss``, ``TanInd``).
    drag_in_axial_induction, drag_in_tangential_induction : bool
        AeroDyn ``AIDrag``, ``TIDrag``.
    tau_f : float
        Oye separation time constant (non-dimensional, semi-chord time).
    source : str
    fixed_induction : ndarray of bool, shape (n,), optional
        Sections whose hub or tip loss constant is zero: inductions fixed at a = 1, a' = 0
        (module docstring). Default: none.
    """

    n_blades: int
    hub_radius: float
    tip_radius: float
    precone: float
    shaft_tilt: float
    hub_height: float
    radius: np.ndarray
    width: np.ndarray
    chord: np.ndarray
    twist: np.ndarray
    airfoil_index: np.ndarray
    polars: tuple
    air_density: float
    reference_height: float
    shear_exponent: float = 0.0
    tip_loss: bool = True
    hub_loss: bool = True
    tangential_induction: bool = True
    drag_in_axial_induction: bool = False
    drag_in_tangential_induction: bool = False
    tau_f: float = DEFAULT_TAU_F
    source: str = ""
    fixed_induction: Optional[np.ndarray] = None

    def __post_init__(self):
        fixed = (np.zeros(self.radius.shape, dtype=bool) if self.fixed_induction is None
                 else np.asarray(self.fixed_induction, dtype=bool))
        if fixed.shape != self.radius.shape:
            raise InputError(f"fixed_induction must have one entry per section "
                             f"({self.radius.size}), got shape {fixed.shape}")
        object.__setattr__(self, "fixed_induction", fixed)

    @property
    def loss_tip_radius(self) -> float:
        """Tip radius of Prandtl's tip loss, m: the last section (AeroDyn's ``zTip``, the last
        blade node)."""
        return float(self.radius[-1])

    @property
    def n_sections(self) -> int:
        return int(self.radius.size)

    @property
    def has_dynamic_stall(self) -> np.ndarray:
        """Per section: True where the polar has lift (f affects the loads) and the inductions are
        not fixed; False on cylinders and at the root and tip nodes, which are quasi-steady (the tip
        node's separation time c tau_f / (2 W), small chord at the full tip speed, is about 1 % of
        a rotor period or less: the state would be a stiff, nearly instantaneous one)."""
        return np.array([self.polars[i].has_lift for i in self.airfoil_index]) & ~self.fixed_induction

    @property
    def swept_area(self) -> float:
        """pi R^2 with R the tip radius projected on the rotor plane, m^2."""
        return float(np.pi * (self.tip_radius * np.cos(self.precone)) ** 2)


def _resolve_airfoil(settings: AeroDynSettings, name: str, k: int, airfoil_dir: Optional[Path]) -> Path:
    base = settings.path.parent
    candidates = [base / name]
    stem = Path(name.replace("\\", "/")).name
    if airfoil_dir is not None:
        candidates.append(Path(airfoil_dir) / stem)
    candidates += [base / "Airfoils" / stem, base / stem]
    for c in candidates:
        if c.exists():
            return c
    raise InputError(f"{settings.path}, field AFNames({k + 1}): airfoil file {name!r} not found "
                     f"(also looked for {stem} in {base / 'Airfoils'} and {base})")


def sections_from_blade(blade: AeroBladeFile, hub_radius: float, tip_radius: float):
    """The blade nodes between the hub and tip radius and their trapezoidal weights (module docstring).

    Returns ``(index of the nodes, radius, weight)``.
    """
    r = hub_radius + blade.span
    tol = 1e-3
    nodes = np.flatnonzero((r > hub_radius - tol) & (r < tip_radius + tol))
    if nodes.size < 2:
        raise InputError(f"{blade.path}: need at least two blade nodes between the hub "
                         f"radius {hub_radius:g} m and the tip radius {tip_radius:g} m")
    ri = r[nodes]
    if not np.all(np.diff(ri) > 0):
        k = int(np.argmax(np.diff(ri) <= 0)) + 1
        raise InputError(f"{blade.path}, field BlSpn: blade nodes must increase along the span, "
                         f"got {ri[k - 1] - hub_radius:g} m then {ri[k] - hub_radius:g} m")
    ends = np.concatenate([[ri[0]], ri, [ri[-1]]])
    return nodes, ri, 0.5 * (ends[2:] - ends[:-2])


def fixed_induction_sections(radius, hub_radius: float, tip_loss: bool, hub_loss: bool):
    """AeroDyn's ``FixedInductions``: the last node with the tip loss (its tip loss constant
    B (zTip - z)/(2 z) is zero, zTip being the last node), the node at the hub radius with the hub
    loss (B (z - zHub)/(2 zHub) zero); bool array, one per section."""
    r = np.asarray(radius, dtype=float)
    fixed = np.zeros(r.shape, dtype=bool)
    if tip_loss:
        fixed[-1] = True
    if hub_loss:
        fixed |= np.abs(r - hub_radius) < 1e-3
    return fixed


def load_aero_rotor(aerodyn_file=None, inflow_file=None, turbine=None, airfoil_dir=None,
                    tau_f: float = DEFAULT_TAU_F) -> AeroRotor:
    """Build the aerodynamic rotor from AeroDyn/InflowWind files and the turbine geometry.

    Parameters
    ----------
    aerodyn_file, inflow_file : path, optional
        Default: the NREL 5-MW files in ``engine/data/nrel5mw``.
    turbine : object, optional
        Anything with ``n_blades, hub_radius, tip_radius, precone, shaft_tilt, hub_height`` (rad and
        m), e.g. :class:`engine.models.turbine.definition.TurbineDefinition`; default
        ``engine.models.turbine.definition.load_turbine()``.
    airfoil_dir : path, optional
        Folder in which to look for the airfoil files by name when the relative paths in the
        AeroDyn file do not exist (default: ``Airfoils/`` next to the AeroDyn file).
    tau_f : float
        Oye separation time constant.
    """
    settings = load_aerodyn(aerodyn_file if aerodyn_file is not None else DATA_DIR / "AeroDyn.dat")
    inflow = load_inflow_wind(inflow_file if inflow_file is not None else DATA_DIR / "InflowWind.dat")
    if turbine is None:
        from engine.models.turbine.definition import load_turbine
        turbine = load_turbine()
    base = settings.path.parent
    blade_name = settings.blade_files[0]
    blade_path = base / blade_name
    if not blade_path.exists():
        blade_path = base / Path(blade_name.replace("\\", "/")).name
    if not blade_path.exists():
        raise InputError(f"{settings.path}, field ADBlFile(1): blade file {blade_name!r} not found")
    if len(set(settings.blade_files)) != 1:
        raise InputError(f"{settings.path}, field ADBlFile: different blade files per blade are not "
                         f"supported, got {settings.blade_files}")
    blade = load_aero_blade(blade_path)
    polars = tuple(AirfoilPolar.from_table(load_airfoil(_resolve_airfoil(settings, n, k, airfoil_dir)))
                   for k, n in enumerate(settings.airfoil_files))
    if blade.airfoil_id.max() > len(polars):
        k = int(np.argmax(blade.airfoil_id > len(polars)))
        raise InputError(f"{blade.path}, field blade table row {k + 1} column BlAFID: must be in "
                         f"1..{len(polars)} (NumAFfiles of {settings.path.name}), got "
                         f"{blade.airfoil_id[k]}")
    nodes, radius, width = sections_from_blade(blade, turbine.hub_radius, turbine.tip_radius)
    return AeroRotor(
        n_blades=int(turbine.n_blades), hub_radius=float(turbine.hub_radius),
        tip_radius=float(turbine.tip_radius), precone=float(turbine.precone),
        shaft_tilt=float(turbine.shaft_tilt), hub_height=float(turbine.hub_height),
        radius=radius, width=width, chord=blade.chord[nodes].copy(),
        twist=np.deg2rad(blade.twist_deg[nodes]), airfoil_index=blade.airfoil_id[nodes] - 1,
        polars=polars, air_density=settings.air_density,
        reference_height=inflow.reference_height, shear_exponent=inflow.shear_exponent,
        tip_loss=settings.tip_loss, hub_loss=settings.hub_loss,
        tangential_induction=settings.tangential_induction,
        drag_in_axial_induction=settings.drag_in_axial_induction,
        drag_in_tangential_induction=settings.drag_in_tangential_induction,
        tau_f=float(tau_f), source=settings.path.name,
        fixed_induction=fixed_induction_sections(radius, turbine.hub_radius, settings.tip_loss,
                                                 settings.hub_loss))
