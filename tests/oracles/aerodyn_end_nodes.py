"""Loads of AeroDyn 15's blade root and tip nodes on the rigid rotor, for comparisons with OpenFAST.
Independent of the engine's aerodynamics (numpy only; the engine's file readers give the blade
table and the airfoil tables).

Sources (OpenFAST repository, ``modules/aerodyn/src``):

- ``BEMT.f90``, ``BEMT_SetParameters``: ``FixedInductions`` is set at the nodes whose tip loss
  constant ``B (zTip - zLocal) / (2 zLocal)`` (TipLoss) or hub loss constant
  ``B (zLocal - zHub) / (2 zHub)`` (HubLoss) is zero; ``AeroDyn.f90``, ``Init_BEMTmodule``: zTip is
  the last blade node's distance from the apex, zHub the blade root's, so these are the tip node
  and the node at BlSpn = 0.
- ``BEMTUncoupled.f90``, ``BEMTU_InductionWithResidual``: at those nodes the inductions are
  a = 1, a' = 0 whatever phi (zero residual); ``BEMT.f90``, ``SetInputs_for_UA_AllNodes``: phi is
  recomputed from the inductions, ``phi = atan2(V_x (1 - a), V_y (1 + a')) = 0``, the angle of attack
  is ``phi - theta = -theta`` (theta = twist + pitch) and the relative speed ``V_y``;
  ``BEMT_CalcOutput``: ``Cx = Cl cos(phi) + Cd sin(phi) = Cl``, ``Cy = Cl sin(phi) - Cd cos(phi) = -Cd``
  (drag always included in the loads); the node's loads per unit length are
  ``q c (Cx, Cy)``, ``q = rho V_y^2 / 2``, integrated node to node like every node's.
- Airfoil tables interpolated linearly in the angle of attack (AirfoilInfo ``InterpOrd``
  "default" = 1 in the NREL 5-MW files).

Here: rigid rotor (blade axis along the coned radial direction), uniform wind along +x, so
``V_y = Omega r cos(precone) + V sin(psi) sin(shaft tilt)`` at blade azimuth psi (0 pointing down),
and the contributions to the rotor thrust (along the shaft) and torque of the two end nodes,
their trapezoidal weights being half their adjacent intervals.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

__all__ = ["EndNodeLoads", "end_node_loads"]


@dataclass(frozen=True)
class EndNodeLoads:
    """Loads of one end node (root or tip) of every blade, averaged over the azimuths.

    Attributes
    ----------
    angle_of_attack_deg : float
        -(twist + pitch), deg.
    normal_force, tangential_force : ndarray (P,)
        Per unit length, N/m, at each azimuth: q c C_l (normal to the cone) and -q c C_d (driving).
    thrust, torque : float
        Contribution of the node on all blades to the rotor thrust (N) and torque (N m).
    """

    angle_of_attack_deg: float
    normal_force: np.ndarray
    tangential_force: np.ndarray
    thrust: float
    torque: float


def end_node_loads(node: str, wind_speed: float, rpm: float, pitch_deg: float, *, span, twist_deg,
                   chord, airfoil_alpha_deg, airfoil_cl, airfoil_cd, hub_radius: float,
                   precone: float, shaft_tilt: float, n_blades: int = 3, air_density: float = 1.225,
                   azimuths=None) -> EndNodeLoads:
    """Loads of the ``node`` ("root" or "tip") of the AeroDyn blade table (span, twist, chord of
    all nodes; the polar of that node's airfoil) on the rigid rotor (module docstring)."""
    span = np.asarray(span, dtype=float)
    k, nb = (0, 1) if node == "root" else (span.size - 1, span.size - 2)
    r = hub_radius + span[k]
    weight = 0.5 * abs(span[k] - span[nb])
    psi = np.asarray(azimuths if azimuths is not None else 2 * np.pi * np.arange(360) / 360, dtype=float)
    omega = rpm * 2 * np.pi / 60
    v_y = omega * r * np.cos(precone) + wind_speed * np.sin(psi) * np.sin(shaft_tilt)
    alpha = -(twist_deg[k] + pitch_deg)
    cl = np.interp(alpha, airfoil_alpha_deg, airfoil_cl)
    cd = np.interp(alpha, airfoil_alpha_deg, airfoil_cd)
    q = 0.5 * air_density * v_y ** 2
    fn, ft = q * chord[k] * cl, -q * chord[k] * cd
    thrust = n_blades * float(np.mean(fn)) * np.cos(precone) * weight
    torque = n_blades * float(np.mean(ft)) * r * np.cos(precone) * weight
    return EndNodeLoads(angle_of_attack_deg=float(alpha), normal_force=fn, tangential_force=ft,
                        thrust=thrust, torque=torque)
