"""Steady blade-element momentum (BEM) theory of the rotor.

For each section (radius r along the blade) at each sampled blade azimuth, the free-wind velocity
normal to the coned rotor, V_x, and the tangential velocity V_y = Omega r cos(p) - V_wind . t
(:mod:`engine.models.turbine.aero.geometry`) give the inflow angle phi through

.. math:: \\tan\\phi = \\frac{V_x (1 - a)}{V_y (1 + a')}, \\qquad \\alpha = \\phi - (\\theta_{tw} + \\theta_p)

with the axial and tangential induction factors a, a' of momentum theory with Prandtl's tip and
hub loss F = F_tip F_hub,
:math:`F_{tip} = \\tfrac{2}{\\pi}\\arccos e^{-B (R - r)/(2 r |\\sin\\phi|)}`,
:math:`F_{hub} = \\tfrac{2}{\\pi}\\arccos e^{-B (r - R_h)/(2 R_h |\\sin\\phi|)}`, and

.. math:: k = \\frac{\\sigma' c_n}{4 F \\sin^2\\phi}, \\quad k' = \\frac{\\sigma' c_t}{4 F \\sin\\phi\\cos\\phi},
    \\quad \\sigma' = \\frac{B c}{2 \\pi r}, \\quad a = \\frac{k}{1 + k}\\;(k \\le 2/3),
    \\quad a' = \\frac{k'}{1 - k'}

(c_n = C_L cos phi + C_D sin phi, c_t = C_L sin phi - C_D cos phi; the drag terms only with
AeroDyn's AIDrag/TIDrag). For k > 2/3 (a > 0.4) Buhl's high-induction correction (Buhl,
NREL/TP-500-36834, 2005) replaces the momentum relation:

.. math:: a = \\frac{g_1 - \\sqrt{g_2}}{g_3}, \\; g_1 = 2 F k - (10/9 - F), \\;
    g_2 = 2 F k - F (4/3 - F), \\; g_3 = 2 F k - (25/9 - 2 F).

The equations are solved for phi alone, following Ning, "A simple solution method for the
blade element momentum equations with guaranteed convergence", Wind Energy 17 (2014), with the
residual :math:`R(\\phi) = \\sin\\phi/(1 - a) - (V_x/V_y)\\cos\\phi\\,(1 - k')`, bracketed in
(0, pi/2], else the propeller-brake region [-pi/4, 0), else [pi/2, pi); the bracketed roots of all
sections and azimuths are found at once with ``scipy.optimize.elementwise.find_root``
(Chandrupatla's method).

Loads per unit length: N' = q c c_n (normal to the cone), T' = q c c_t (driving), q = rho W^2/2,
:math:`W^2 = (V_x(1-a))^2 + (V_y(1+a'))^2`. Rotor thrust along the shaft, torque and power:
:math:`T = B\\,\\overline{\\sum_k N'_k \\cos p\\, \\Delta r_k}`,
:math:`Q = B\\,\\overline{\\sum_k T'_k r_k \\cos p\\, \\Delta r_k}`, P = Q Omega, the bar being the
mean over the sampled azimuths and Delta r_k the trapezoidal weights of the nodal loads
(:mod:`engine.models.turbine.aero.rotor`: AeroDyn v15 integrates its nodal loads node to node).

Not modelled: the skewed-wake correction of yawed/tilted inflow (AeroDyn's Pitt/Peters
``SkewMod = 2``); each section is solved as an annulus of its local V_x, V_y (as in CCBlade).

Sections whose hub or tip loss constant is zero (``rotor.fixed_induction``: the tip node, the
node at the hub radius) are not solved: as in AeroDyn 15 (BEMT.f90, ``FixedInductions``) their
inductions are a = 1, a' = 0, so phi = 0, alpha = -(theta_tw + theta_p), W = V_y, and their loads
enter the rotor loads like those of every node (:mod:`engine.models.turbine.aero.rotor`).

Where the rotor is parked (Omega = 0) or the local flow is not a windmill flow (V_x <= 0 or
V_y <= 0) the induction is set to zero and ``converged`` is False.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Optional

import numpy as np
from scipy.optimize import elementwise

from engine.core.units import rpm_to_rad_s
from engine.core.validation import InputError, check_finite, check_range

from engine.models.turbine.aero.geometry import rotor_frames
from engine.models.turbine.aero.inflow import free_wind
from engine.models.turbine.aero.rotor import AeroRotor

__all__ = ["BEMResult", "steady_bem", "rotor_polar_lookup", "induction"]

_EPS = 1e-6


@dataclass(frozen=True)
class BEMResult:
    """Steady BEM solution. Arrays of shape (P, n): P azimuths, n sections.

    Attributes
    ----------
    wind_speed : float
        Hub-height wind speed V_H, m/s.
    rpm : float
        Rotor speed, rev/min.
    pitch_deg : float
        Collective pitch, deg.
    shear_exponent, yaw_error_deg : float
    azimuth : ndarray (P,)
        Sampled blade azimuths, rad.
    radius : ndarray (n,)
        Section radii along the blade axis, m.
    axial_induction, tangential_induction : ndarray
        a and a'.
    inflow_angle, angle_of_attack : ndarray
        phi and alpha, rad.
    relative_speed : ndarray
        W, m/s.
    cl, cd, cm : ndarray
        Static coefficients at alpha.
    f_static : ndarray
        Oye static separation function at alpha (the steady separation state).
    loss_factor : ndarray
        Prandtl F.
    normal_velocity, tangential_velocity : ndarray
        V_x and V_y without induction, m/s.
    normal_force, tangential_force : ndarray
        N' and T' per unit blade length, N/m.
    converged : ndarray of bool
        Where a bracketed root was found (False: loads are from zero induction).
    blade_thrust, blade_torque : ndarray (P,)
        Thrust along the shaft (N) and torque (N m) of one blade at each azimuth.
    thrust, torque, power : float
        Rotor thrust along the shaft (N), aerodynamic torque (N m), power (W).
    thrust_coefficient, power_coefficient : float
        T / (q_H A), P / (q_H V_H A) with A = pi (R cos p)^2 (nan at V_H = 0).
    """

    wind_speed: float
    rpm: float
    pitch_deg: float
    shear_exponent: float
    yaw_error_deg: float
    azimuth: np.ndarray
    radius: np.ndarray
    axial_induction: np.ndarray
    tangential_induction: np.ndarray
    inflow_angle: np.ndarray
    angle_of_attack: np.ndarray
    relative_speed: np.ndarray
    cl: np.ndarray
    cd: np.ndarray
    cm: np.ndarray
    f_static: np.ndarray
    loss_factor: np.ndarray
    normal_velocity: np.ndarray
    tangential_velocity: np.ndarray
    normal_force: np.ndarray
    tangential_force: np.ndarray
    converged: np.ndarray
    blade_thrust: np.ndarray
    blade_torque: np.ndarray
    thrust: float
    torque: float
    power: float
    thrust_coefficient: float
    power_coefficient: float

    @property
    def axial_induced_velocity(self) -> np.ndarray:
        """a V_x, m/s: induced velocity opposite to the cone normal (frozen-wake input)."""
        return self.axial_induction * self.normal_velocity

    @property
    def tangential_induced_velocity(self) -> np.ndarray:
        """a' V_y, m/s: induced velocity opposite to the blade motion (frozen-wake input)."""
        return self.tangential_induction * self.tangential_velocity

    @property
    def success(self) -> bool:
        return bool(np.all(self.converged))


def rotor_polar_lookup(rotor: AeroRotor, section, alpha, separation: bool = True):
    """``(cl, cd, cm, f_st)`` for sections ``section`` (int array) at ``alpha`` (rad), same shape.

    With ``separation=False`` f_st is not evaluated (returned as NaN).
    """
    sec = np.asarray(section, dtype=int)
    alpha = np.asarray(alpha, dtype=float)
    af = rotor.airfoil_index[sec]
    cl, cd, cm, fst = (np.empty(alpha.shape) for _ in range(4))
    for k in np.unique(af):
        m = af == k
        p = rotor.polars[k]
        cl[m], cd[m], cm[m] = p.static(alpha[m])
        fst[m] = p.separation(alpha[m])[0] if separation else np.nan
    return cl, cd, cm, fst


def _loss_factor(rotor: AeroRotor, phi, sec):
    """Prandtl's tip and hub loss factor F (>= 1e-12) at inflow angle phi (rad) of sections ``sec``."""
    B = rotor.n_blades
    r = rotor.radius[sec]
    abs_s = np.maximum(np.abs(np.sin(phi)), 1e-12)
    F = np.ones_like(phi)
    if rotor.tip_loss:
        ftip = B / 2.0 * np.maximum(rotor.loss_tip_radius - r, 0.0) / (r * abs_s)
        F = F * 2.0 / np.pi * np.arccos(np.clip(np.exp(-ftip), 0.0, 1.0))
    if rotor.hub_loss:
        fhub = B / 2.0 * (r - rotor.hub_radius) / (rotor.hub_radius * abs_s)
        F = F * 2.0 / np.pi * np.arccos(np.clip(np.exp(-fhub), 0.0, 1.0))
    return np.maximum(F, 1e-12)


def induction(rotor: AeroRotor, phi, sec, vx, vy, theta):
    """Induction factors and residual of Ning (2014) for inflow angle phi (all arrays one shape)."""
    B = rotor.n_blades
    r = rotor.radius[sec]
    chord = rotor.chord[sec]
    alpha = phi - theta
    cl, cd, _, _ = rotor_polar_lookup(rotor, sec, alpha, separation=False)
    sphi, cphi = np.sin(phi), np.cos(phi)
    cd_a = cd if rotor.drag_in_axial_induction else 0.0
    cd_t = cd if rotor.drag_in_tangential_induction else 0.0
    cn = cl * cphi + cd_a * sphi
    ct = cl * sphi - cd_t * cphi
    F = _loss_factor(rotor, phi, sec)
    sigma = B * chord / (2.0 * np.pi * r)
    k = sigma * cn / (4.0 * F * sphi * sphi)
    kp = sigma * ct / (4.0 * F * sphi * cphi)
    if not rotor.tangential_induction:
        kp = np.zeros_like(kp)
    # momentum region, Buhl's correction, propeller brake
    g1 = 2.0 * F * k - (10.0 / 9.0 - F)
    g2 = np.maximum(2.0 * F * k - F * (4.0 / 3.0 - F), 0.0)
    g3 = 2.0 * F * k - (25.0 / 9.0 - 2.0 * F)
    g3_safe = np.where(np.abs(g3) < 1e-6, 1.0, g3)
    a_buhl = np.where(np.abs(g3) < 1e-6, 1.0 - 0.5 / np.sqrt(np.maximum(g2, 1e-300)),
                      (g1 - np.sqrt(g2)) / g3_safe)
    a_mom = k / (1.0 + k)
    a_brake = np.where(k > 1.0, k / np.where(k > 1.0, k - 1.0, 1.0), 0.0)
    positive = phi > 0
    a = np.where(positive, np.where(k <= 2.0 / 3.0, a_mom, a_buhl), a_brake)
    ap = kp / (1.0 - kp)
    lam = vy / vx
    residual = np.where(positive, sphi / (1.0 - a) - cphi / lam * (1.0 - kp),
                        sphi * (1.0 - k) - cphi / lam * (1.0 - kp))
    return residual, a, ap, F, alpha


def steady_bem(rotor: AeroRotor, wind_speed: float, rpm: float, pitch_deg: float,
               shear_exponent: Optional[float] = None, yaw_error_deg: float = 0.0,
               azimuths=None, n_azimuths: Optional[int] = None, extra_inflow=None) -> BEMResult:
    """Steady BEM of the rigid rotor (see the module docstring for the equations).

    Parameters
    ----------
    rotor : AeroRotor
    wind_speed : float
        Hub-height wind speed, m/s, in [0, 100].
    rpm : float
        Rotor speed, rev/min, in [0, 100].
    pitch_deg : float
        Collective pitch, deg, in [-10, 90], positive towards feather.
    shear_exponent : float, optional
        Power-law exponent in [0, 1] (default: the rotor's InflowWind value).
    yaw_error_deg : float
        Yaw error, deg, in [-90, 90].
    azimuths : array, optional
        Blade azimuths (rad) at which the sections are solved; default ``n_azimuths`` equally
        spaced from 0.
    n_azimuths : int, optional
        Default 1 for an axisymmetric inflow (no shear, tilt or yaw), else 4 B.
    extra_inflow : array, optional
        Velocity added to the free wind at the sections, m/s, in the inertial frame, broadcastable
        to (P, n, 3) (P azimuths, n sections): a disturbance of the free stream that the shear law
        does not describe, e.g. the potential flow around the tower. Give ``azimuths`` with it.
    """
    v = check_range("wind_speed", wind_speed, 0.0, 100.0, "m/s")
    n_rpm = check_range("rpm", rpm, 0.0, 100.0, "rpm")
    pitch = np.deg2rad(check_range("pitch", pitch_deg, -10.0, 90.0, "deg"))
    shear = rotor.shear_exponent if shear_exponent is None else shear_exponent
    shear = check_range("shear_exponent", shear, 0.0, 1.0)
    yaw = np.deg2rad(check_range("yaw_error", yaw_error_deg, -90.0, 90.0, "deg"))
    if azimuths is None:
        if n_azimuths is None:
            symmetric = shear == 0.0 and yaw == 0.0 and rotor.shaft_tilt == 0.0
            n_azimuths = 1 if symmetric else 4 * rotor.n_blades
        azimuths = 2.0 * np.pi * np.arange(int(n_azimuths)) / int(n_azimuths)
    psi = np.atleast_1d(np.asarray(azimuths, dtype=float))
    omega = rpm_to_rad_s(n_rpm)

    frames = rotor_frames(psi, rotor.shaft_tilt, rotor.precone)
    P, n = psi.size, rotor.n_sections
    r = rotor.radius
    pos = r[None, :, None] * frames.span[:, None, :]                       # (P, n, 3) from apex
    wind = free_wind(rotor.hub_height + pos[..., 2], v, shear, rotor.reference_height, yaw)
    if extra_inflow is not None:
        extra = np.asarray(extra_inflow, dtype=float)
        try:
            extra = np.broadcast_to(extra, wind.shape)
        except ValueError:
            raise InputError(f"extra_inflow must broadcast to (azimuths, sections, 3) = {wind.shape}, "
                             f"got shape {extra.shape}") from None
        check_finite("extra_inflow", float(np.sum(extra)))
        wind = wind + extra
    vx = np.einsum("pnk,pk->pn", wind, frames.cone_normal)
    vy = omega * r[None, :] * np.cos(rotor.precone) - np.einsum("pnk,pk->pn", wind,
                                                                 frames.tangential)
    sec = np.broadcast_to(np.arange(n), (P, n))
    theta = np.broadcast_to(rotor.twist + pitch, (P, n))

    phi = np.arctan2(vx, vy)            # no-induction fallback
    a = np.zeros((P, n))
    ap = np.zeros((P, n))
    converged = np.zeros((P, n), dtype=bool)
    # a parked rotor (or reversed local flow) has no momentum balance: zero induction there
    active = (vx > _EPS) & (vy > _EPS) & (omega > 0.0)
    # AeroDyn's fixed inductions hold whatever the local flow (zero residual at every phi)
    fixed = np.broadcast_to(rotor.fixed_induction[None, :] & (omega > 0.0), (P, n))
    active = active & ~fixed
    a[fixed] = 1.0
    phi[fixed] = np.arctan2(0.0, vy[fixed])
    converged[fixed] = True
    if np.any(active):
        idx = np.flatnonzero(active)
        args = (sec.ravel()[idx], vx.ravel()[idx], vy.ravel()[idx], theta.ravel()[idx])

        def residual(x, s, vxs, vys, ths):
            return induction(rotor, x, s.astype(int), vxs, vys, ths)[0]

        solved = np.zeros(idx.size, dtype=bool)
        root = np.zeros(idx.size)
        for lo, hi in ((_EPS, np.pi / 2), (-np.pi / 4, -_EPS), (np.pi / 2, np.pi - _EPS)):
            todo = np.flatnonzero(~solved)
            if todo.size == 0:
                break
            sub = tuple(x[todo] for x in args)
            flo = residual(np.full(todo.size, lo), *sub)
            fhi = residual(np.full(todo.size, hi), *sub)
            ok = np.sign(flo) * np.sign(fhi) <= 0
            if not np.any(ok):
                continue
            good = todo[ok]
            sub = tuple(x[good] for x in args)
            res = elementwise.find_root(residual, (np.full(good.size, lo), np.full(good.size, hi)),
                                        args=sub, tolerances={"xatol": 1e-12, "xrtol": 1e-12})
            root[good] = res.x
            solved[good] = res.success
        sol = idx[solved]
        flat_phi = phi.ravel()
        flat_phi[sol] = root[solved]
        phi = flat_phi.reshape(P, n)
        _, a_s, ap_s, _, _ = induction(rotor, root[solved], *(x[solved] for x in args))
        a.ravel()[sol] = a_s
        ap.ravel()[sol] = ap_s
        converged.ravel()[sol] = True
    # loss factor and coefficients at the solution
    F = _loss_factor(rotor, phi.ravel(), sec.ravel())
    alpha = phi - theta
    cl, cd, cm, fst = rotor_polar_lookup(rotor, sec, alpha)
    w2 = (vx * (1.0 - a)) ** 2 + (vy * (1.0 + ap)) ** 2
    q = 0.5 * rotor.air_density * w2 * rotor.chord[None, :]
    sphi, cphi = np.sin(phi), np.cos(phi)
    fn = q * (cl * cphi + cd * sphi)
    ft = q * (cl * sphi - cd * cphi)
    cp = np.cos(rotor.precone)
    blade_thrust = np.sum(fn * cp * rotor.width[None, :], axis=1)
    blade_torque = np.sum(ft * r[None, :] * cp * rotor.width[None, :], axis=1)
    thrust = rotor.n_blades * float(np.mean(blade_thrust))
    torque = rotor.n_blades * float(np.mean(blade_torque))
    power = torque * omega
    q_h = 0.5 * rotor.air_density * v * v * rotor.swept_area
    ct = thrust / q_h if v > 0 else float("nan")
    cpow = power / (q_h * v) if v > 0 else float("nan")
    return BEMResult(
        wind_speed=v, rpm=n_rpm, pitch_deg=float(pitch_deg), shear_exponent=float(shear),
        yaw_error_deg=float(yaw_error_deg), azimuth=psi, radius=r.copy(), axial_induction=a,
        tangential_induction=ap, inflow_angle=phi, angle_of_attack=alpha,
        relative_speed=np.sqrt(w2), cl=cl, cd=cd, cm=cm, f_static=fst,
        loss_factor=F.reshape(P, n), normal_velocity=vx, tangential_velocity=vy, normal_force=fn,
        tangential_force=ft, converged=converged, blade_thrust=blade_thrust,
        blade_torque=blade_torque, thrust=thrust, torque=torque, power=power,
        thrust_coefficient=ct, power_coefficient=cpow)
