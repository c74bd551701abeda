"""AeroDyn 15's tower potential flow and its disk-averaged inflow (RtVAvgxh), for comparisons with
OpenFAST. Independent of the engine's aerodynamics (numpy only; the engine's file readers give the
blade nodes and the turbine geometry).

Sources (OpenFAST repository, ``modules/aerodyn/src``):

- ``AeroDyn.f90``, ``SetInputs``: with ``TwrPotent /= 0`` or ``TwrShadow`` the inflow the BEM sees,
  ``DisturbedInflow``, is the undisturbed InflowWind velocity plus the tower influence (``TwrInfl``);
  otherwise it is the undisturbed velocity.
- ``AeroDyn.f90``, ``SetInputsForBEMT``: ``V_DiskAvg`` is the plain mean, over all blades and *all*
  blade nodes (root and tip included, no area weighting), of ``DisturbedInflow`` minus the nodes'
  structural velocity; ``AeroDyn_IO.f90``, ``Calc_WriteOutput``: ``RtVAvgxh`` is its component along
  the hub x axis (the downwind shaft axis).
- ``AeroDyn.f90``, ``TwrInfl`` with ``TwrPotent = 1`` (baseline potential flow): in the frame of the
  nearest tower element (x along the wind relative to the tower, normal to the tower axis; y = z x x),
  with ``xbar, ybar`` the node's distance from the tower axis over the local tower radius,

  .. math:: u = \\frac{\\bar y^2 - \\bar x^2}{(\\bar x^2 + \\bar y^2)^2}, \\qquad
            v = \\frac{-2 \\bar x \\bar y}{(\\bar x^2 + \\bar y^2)^2}, \\qquad
            \\Delta\\mathbf V = W_{tower} (u\\,\\hat x + v\\,\\hat y)

  at every node that projects orthogonally onto a tower element (whatever its distance); a node
  above the tower top (or below its base) takes the end node (``TwrInfl_NearestPoint``, option
  2b): ``zbar`` = axial distance over the end radius, and for ``|zbar| < 1`` ``xbar, ybar`` are
  divided by ``cos(pi/2 zbar)``; beyond one radius there is no influence.

Here: rigid rotor and tower, tower axis vertical at x = y = 0 from the AeroDyn tower table, uniform
wind along +x (then x_hat = +x, W_tower = the wind speed), blade nodes on the pitch axis (the
NREL 5-MW's aerodynamic-centre offsets BlCrvAC/BlSwpAC, at most 0.6 m, are left out), rotor apex
at ``(OverHang cos(ShftTilt), 0, hub height)`` from ElastoDyn.
"""
from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np

__all__ = ["TowerTable", "read_tower_table", "potential_flow", "tower_disturbance",
           "rotor_points", "disk_inflow_at", "disk_averaged_inflow"]


@dataclass(frozen=True)
class TowerTable:
    """AeroDyn tower nodes: elevation above ground (m) and diameter (m), increasing elevation."""

    elevation: np.ndarray
    diameter: np.ndarray


def read_tower_table(aerodyn_file) -> TowerTable:
    """Read ``NumTwrNds`` and the TwrElev/TwrDiam columns of an AeroDyn 15 primary file."""
    lines = Path(aerodyn_file).read_text().splitlines()
    k = next(i for i, ln in enumerate(lines) if "NumTwrNds" in ln)
    n = int(lines[k].split()[0])
    rows = np.array([[float(x) for x in ln.split()[:2]] for ln in lines[k + 3:k + 3 + n]])
    return TowerTable(elevation=rows[:, 0], diameter=rows[:, 1])


def potential_flow(xbar, ybar):
    """AeroDyn's baseline potential-flow factors (u, v) of the module docstring."""
    xbar, ybar = np.asarray(xbar, float), np.asarray(ybar, float)
    den = (xbar ** 2 + ybar ** 2) ** 2
    return (ybar ** 2 - xbar ** 2) / den, -2.0 * xbar * ybar / den


def tower_disturbance(points, wind_speed: float, tower: TowerTable) -> np.ndarray:
    """Velocity added by the tower's potential flow at ``points`` (..., 3), m/s, for a uniform
    wind ``wind_speed`` along +x and a rigid vertical tower at x = y = 0."""
    p = np.asarray(points, dtype=float)
    x, y, z = p[..., 0], p[..., 1], p[..., 2]
    z0, z1 = tower.elevation[0], tower.elevation[-1]
    on_tower = (z >= z0) & (z <= z1)
    diam = np.interp(z, tower.elevation, tower.diameter)
    # beyond an end of the tower: the end node, tapered over one end radius
    end_diam = np.where(z > z1, tower.diameter[-1], tower.diameter[0])
    zbar = np.where(on_tower, 0.0, 2.0 * np.where(z > z1, z - z1, z - z0) / end_diam)
    near = on_tower | (np.abs(zbar) < 1.0)
    taper = np.where(on_tower, 1.0, np.cos(0.5 * np.pi * np.clip(zbar, -0.999, 0.999)))
    radius = np.where(on_tower, 0.5 * diam, 0.5 * end_diam) * taper
    u, v = potential_flow(x / radius, y / radius)
    out = np.zeros(p.shape)
    out[..., 0] = np.where(near, u, 0.0) * wind_speed
    out[..., 1] = np.where(near, v, 0.0) * wind_speed
    return out


def rotor_points(azimuth, radius, apex, shaft_tilt: float, precone: float) -> np.ndarray:
    """Inertial positions (P, n, 3) of points at ``radius`` (m from the apex along the coned blade
    axis) of a blade at azimuths ``azimuth`` (rad, 0 pointing down); angles in rad, ElastoDyn signs
    (negative tilt raises the apex, negative precone cones the blades upwind)."""
    psi = np.atleast_1d(np.asarray(azimuth, float))[:, None]
    st, ct = np.sin(shaft_tilt), np.cos(shaft_tilt)
    shaft = np.array([ct, 0.0, st])
    up = np.array([-st, 0.0, ct])           # rotor-plane 'up', normal to the shaft
    lateral = np.array([0.0, 1.0, 0.0])
    radial = -np.cos(psi)[..., None] * up + np.sin(psi)[..., None] * lateral
    span = np.cos(precone) * radial + np.sin(precone) * shaft
    return np.asarray(apex, float) + np.asarray(radius, float)[None, :, None] * span


def disk_inflow_at(azimuth: float, wind_speed: float, node_radius, apex, shaft_tilt: float,
                   precone: float, tower: TowerTable | None, n_blades: int = 3,
                   shear_exponent: float = 0.0, reference_height: float = 90.0) -> float:
    """AeroDyn's RtVAvgxh (m/s) of the rigid rotor standing with blade 1 at ``azimuth`` (rad): the
    plain node mean over all blades and nodes of the disturbed inflow along the shaft. The free
    wind is V_H (z / reference_height)^shear_exponent along +x; the tower's potential flow (none
    for ``tower=None``) scales with the free wind at the node's height (AeroDyn's W_tower, the
    inflow at the tower at that height)."""
    psi = azimuth + 2.0 * np.pi * np.arange(n_blades) / n_blades
    pts = rotor_points(psi, node_radius, apex, shaft_tilt, precone)
    speed = wind_speed * (pts[..., 2] / reference_height) ** shear_exponent
    wind = np.zeros(pts.shape)
    wind[..., 0] = speed
    if tower is not None:
        wind = wind + tower_disturbance(pts, 1.0, tower) * speed[..., None]
    shaft = np.array([np.cos(shaft_tilt), 0.0, np.sin(shaft_tilt)])
    return float(np.mean(wind @ shaft))


def disk_averaged_inflow(wind_speed: float, node_radius, apex, shaft_tilt: float, precone: float,
                         tower: TowerTable | None, n_blades: int = 3, n_azimuths: int = 360,
                         shear_exponent: float = 0.0, reference_height: float = 90.0) -> float:
    """Time mean of :func:`disk_inflow_at` over a revolution of the rotor turning steadily
    (``n_azimuths`` rotor positions over 2 pi / n_blades; the structural velocities of a balanced
    rigid rotor cancel in the node mean)."""
    psi = 2.0 * np.pi * np.arange(n_azimuths) / (n_azimuths * n_blades)
    return float(np.mean([disk_inflow_at(p, wind_speed, node_radius, apex, shaft_tilt, precone, tower,
                                         n_blades, shear_exponent, reference_height) for p in psi]))
