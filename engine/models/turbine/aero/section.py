"""Aerodynamic section loads for the aeroelastic model (strip theory, frozen induction, Oye stall).

For every aerodynamic section (one entry per blade section, over any leading dimensions such as
azimuth and blade), given in the inertial frame

- the free wind ``wind`` (shear and yaw included, :func:`engine.models.turbine.aero.inflow.free_wind`),
- the frozen induced velocity ``induced`` (:func:`frozen_induced_velocity` from a steady BEM),
- the section's inertial velocity ``velocity`` (rigid rotation plus structural motion),
- the section orientation: ``chord_axis`` (leading edge -> trailing edge, includes twist and
  pitch, :func:`engine.models.turbine.aero.geometry.chord_axis`) and ``span_axis`` (along the blade
  axis, root -> tip),
- the Oye separation state ``separation`` (None for the quasi-steady model),

the relative air velocity and the angle of attack are

.. math::
    \\mathbf W = \\mathbf V_{wind} + \\mathbf V_{ind} - \\mathbf V_{sec}, \\quad
    \\mathbf W_p = \\mathbf W - (\\mathbf W\\cdot\\mathbf e_s)\\,\\mathbf e_s, \\quad
    \\mathbf e_n = \\mathbf e_c \\times \\mathbf e_s,\\quad
    \\alpha = \\operatorname{atan2}(\\mathbf W_p\\cdot\\mathbf e_n, \\mathbf W_p\\cdot\\mathbf e_c)

(e_c the chord axis made orthogonal to e_s, e_n the chord normal pointing to the suction side;
the spanwise flow component is discarded, as in strip theory). With q = rho |W_p|^2 / 2 the force
and moment per unit length are

.. math::
    \\mathbf f = q c \\left(C_L \\hat{\\mathbf W}_p \\times \\mathbf e_s + C_D \\hat{\\mathbf W}_p\\right),
    \\qquad m = q c^2 C_M \\;\\text{(about } \\mathbf e_s\\text{, nose-up positive)},

    \\dot f = \\frac{2 |W_p|}{\\tau_f c} (f_{st}(\\alpha) - f)

with C_L from :meth:`AirfoilPolar.lift` (Oye). The force acts at the section's reference point
(the aerodynamic centre offsets of the AeroDyn file are not modelled).

All operations are elementwise and smooth in the inputs (except at W_p = 0), so finite-difference
derivatives with respect to positions/velocities/orientation/f are well defined; the loads do not
depend on positions except through the inputs the caller evaluates (wind at the section height).
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from engine.core.units import rpm_to_rad_s
from engine.core.validation import require

from engine.models.turbine.aero.bem import BEMResult
from engine.models.turbine.aero.geometry import chord_axis as _chord_axis
from engine.models.turbine.aero.geometry import rotor_frames
from engine.models.turbine.aero.inflow import free_wind
from engine.models.turbine.aero.rotor import AeroRotor

__all__ = ["SectionLoads", "SectionInputs", "section_loads", "frozen_induced_velocity",
           "rigid_section_inputs", "RotorLoads", "integrate_rotor_loads"]


@dataclass(frozen=True)
class SectionLoads:
    """Section loads; scalars of shape S = leading shape (..., n), vectors of shape S + (3,).

    Attributes
    ----------
    angle_of_attack : ndarray
        alpha, rad.
    relative_speed : ndarray
        |W_p|, m/s.
    relative_velocity : ndarray (..., 3)
        W_p, inertial, m/s (air relative to the section, in the section plane).
    cl, cd, cm : ndarray
        Coefficients used (C_L with the separation state, C_D and C_M static).
    f_static : ndarray
        Static separation function f_st(alpha).
    lift, drag : ndarray
        N/m (lift perpendicular to W_p, drag along W_p).
    moment : ndarray
        Pitching moment about the span axis, N m/m, nose-up positive.
    force : ndarray (..., 3)
        Aerodynamic force per unit length, inertial, N/m.
    chordwise_force, normal_force : ndarray
        Force components along the chord axis (towards the trailing edge) and along the chord
        normal e_n (towards the suction side), N/m.
    separation_rate : ndarray
        df/dt, 1/s (zero for the quasi-steady model).
    """

    angle_of_attack: np.ndarray
    relative_speed: np.ndarray
    relative_velocity: np.ndarray
    cl: np.ndarray
    cd: np.ndarray
    cm: np.ndarray
    f_static: np.ndarray
    lift: np.ndarray
    drag: np.ndarray
    moment: np.ndarray
    force: np.ndarray
    chordwise_force: np.ndarray
    normal_force: np.ndarray
    separation_rate: np.ndarray


def _dot(a, b):
    return np.einsum("...k,...k->...", a, b)


def section_loads(rotor: AeroRotor, wind, induced, velocity, chord_axis, span_axis,
                  separation=None, sections=None) -> SectionLoads:
    """Loads per unit length of aerodynamic sections (equations in the module docstring).

    Parameters
    ----------
    rotor : AeroRotor
        Chords and polars of the sections.
    wind, induced, velocity : array (..., n, 3)
        Free wind, frozen induced velocity and section inertial velocity, m/s.
    chord_axis, span_axis : array (..., n, 3)
        Unit (or nearly unit) vectors: leading edge -> trailing edge, root -> tip.
    separation : array (..., n), optional
        Oye separation state f in [0, 1]; None gives the quasi-steady model (f = f_st(alpha)) and
        zero separation rate, and so does NaN for a single entry (a section without a state).
    sections : int array (n,), optional
        Rotor section index of each entry of the last scalar axis (default ``arange(n_sections)``).

    Returns
    -------
    SectionLoads
    """
    wind, induced, velocity = (np.asarray(x, dtype=float) for x in (wind, induced, velocity))
    e_s = np.asarray(span_axis, dtype=float)
    e_c = np.asarray(chord_axis, dtype=float)
    shape = np.broadcast_shapes(wind.shape, induced.shape, velocity.shape, e_s.shape, e_c.shape)
    require(len(shape) >= 2 and shape[-1] == 3,
            f"section vectors must have shape (..., n, 3), got {shape}")
    sec = np.arange(rotor.n_sections) if sections is None else np.asarray(sections, dtype=int)
    require(sec.ndim == 1 and sec.size == shape[-2],
            f"sections must have one index per section (n = {shape[-2]}), got shape {sec.shape}")
    require(np.all((sec >= 0) & (sec < rotor.n_sections)),
            f"sections must be in 0..{rotor.n_sections - 1}")
    e_s = np.broadcast_to(e_s, shape)
    e_s = e_s / np.linalg.norm(e_s, axis=-1, keepdims=True)
    e_c = np.broadcast_to(e_c, shape)
    e_c = e_c - _dot(e_c, e_s)[..., None] * e_s
    e_c = e_c / np.linalg.norm(e_c, axis=-1, keepdims=True)
    e_n = np.cross(e_c, e_s)

    w = wind + induced - velocity
    w_p = w - _dot(w, e_s)[..., None] * e_s
    speed = np.linalg.norm(w_p, axis=-1)
    require(np.all(speed > 0), "relative velocity in the section plane must be non-zero")
    alpha = np.arctan2(_dot(w_p, e_n), _dot(w_p, e_c))
    w_hat = w_p / speed[..., None]

    sshape = shape[:-1]
    cl = np.empty(sshape)
    cd = np.empty(sshape)
    cm = np.empty(sshape)
    fst = np.empty(sshape)
    af = rotor.airfoil_index[sec]
    f_in = None if separation is None else np.broadcast_to(np.asarray(separation, dtype=float), sshape)
    for k in np.unique(af):
        cols = af == k
        p = rotor.polars[k]
        a_k = alpha[..., cols]
        c_l, c_d, c_m = p.static(a_k)
        f_st, cl_fa, cl_fs = p.separation(a_k)
        if f_in is not None and p.has_lift:
            f_k = f_in[..., cols]
            c_l = c_l + (cl_fa - cl_fs) * np.where(np.isnan(f_k), 0.0, f_k - f_st)
        cl[..., cols], cd[..., cols], cm[..., cols], fst[..., cols] = c_l, c_d, c_m, f_st

    chord = rotor.chord[sec]
    qc = 0.5 * rotor.air_density * speed ** 2 * chord
    lift, drag = qc * cl, qc * cd
    force = lift[..., None] * np.cross(w_hat, e_s) + drag[..., None] * w_hat
    moment = qc * chord * cm
    if f_in is None:
        rate = np.zeros(sshape)
    else:
        rate = np.where(np.isnan(f_in), 0.0, 2.0 * speed / (rotor.tau_f * chord) * (fst - f_in))
    return SectionLoads(angle_of_attack=alpha, relative_speed=speed, relative_velocity=w_p,
                        cl=cl, cd=cd, cm=cm, f_static=fst, lift=lift, drag=drag, moment=moment,
                        force=force, chordwise_force=_dot(force, e_c), normal_force=_dot(force, e_n),
                        separation_rate=rate)


def frozen_induced_velocity(rotor: AeroRotor, bem: BEMResult, frames=None) -> np.ndarray:
    """Steady induced velocity of a BEM solution as inertial vectors, shape (P, n, 3), m/s.

    .. math:: \\mathbf V_{ind} = -a V_x\\, \\mathbf e_x - a' V_y\\, \\mathbf t

    at the BEM's azimuths (e_x cone normal, t direction of blade motion of the rigid rotor,
    :mod:`engine.models.turbine.aero.geometry`). Frozen at these values for the linearisation.
    """
    fr = frames if frames is not None else rotor_frames(bem.azimuth, rotor.shaft_tilt, rotor.precone)
    return (-bem.axial_induced_velocity[..., None] * fr.cone_normal[:, None, :]
            - bem.tangential_induced_velocity[..., None] * fr.tangential[:, None, :])


@dataclass(frozen=True)
class SectionInputs:
    """Inputs of :func:`section_loads` for the undeformed rotor, shape (P, n, 3) each.

    Attributes
    ----------
    position : ndarray
        Section positions, inertial, m (ground below the apex is the origin).
    wind, induced, velocity : ndarray
        Free wind, frozen induced velocity, rigid-rotation velocity Omega r cos(p) t, m/s.
    chord_axis, span_axis : ndarray
        Unit vectors (twist + pitch included).
    """

    position: np.ndarray
    wind: np.ndarray
    induced: np.ndarray
    velocity: np.ndarray
    chord_axis: np.ndarray
    span_axis: np.ndarray

    def loads(self, rotor: AeroRotor, separation=None) -> SectionLoads:
        return section_loads(rotor, self.wind, self.induced, self.velocity, self.chord_axis,
                             self.span_axis, separation=separation)


def rigid_section_inputs(rotor: AeroRotor, bem: BEMResult) -> SectionInputs:
    """Section inputs of the rigid (undeformed) rotor at the BEM's azimuths and operating point.

    With these inputs :func:`section_loads` reproduces the BEM's angle of attack, relative speed
    and loads exactly; the aeroelastic model perturbs them with the structural motion.
    """
    fr = rotor_frames(bem.azimuth, rotor.shaft_tilt, rotor.precone)
    r = rotor.radius
    rel = r[None, :, None] * fr.span[:, None, :]
    position = rel + np.array([0.0, 0.0, rotor.hub_height])
    wind = free_wind(position[..., 2], bem.wind_speed, bem.shear_exponent,
                     rotor.reference_height, np.deg2rad(bem.yaw_error_deg))
    omega = rpm_to_rad_s(bem.rpm)
    velocity = omega * (r * np.cos(rotor.precone))[None, :, None] * fr.tangential[:, None, :]
    theta = rotor.twist[None, :] + np.deg2rad(bem.pitch_deg)
    chord = _chord_axis(fr.tangential[:, None, :], fr.cone_normal[:, None, :],
                        np.broadcast_to(theta, (fr.azimuth.size, r.size)))
    span = np.broadcast_to(fr.span[:, None, :], chord.shape).copy()
    return SectionInputs(position=position, wind=wind, induced=frozen_induced_velocity(rotor, bem, fr),
                         velocity=velocity, chord_axis=chord, span_axis=span)


@dataclass(frozen=True)
class RotorLoads:
    """Aerodynamic rotor loads from section forces.

    Attributes
    ----------
    thrust : float
        Force along the shaft axis (downwind positive), N.
    torque : float
        Moment about the shaft axis in the direction of rotation, N m.
    force : ndarray (3,)
        Total aerodynamic force, inertial, N.
    """

    thrust: float
    torque: float
    force: np.ndarray


def integrate_rotor_loads(rotor: AeroRotor, force, position, apex, shaft) -> RotorLoads:
    r"""Sum of the section loads over all blades with the nodal quadrature weights (trapezoidal rule).

    .. math:: T = \sum \mathbf f_k \cdot \mathbf n\, \Delta r_k, \qquad
        Q = \sum ((\mathbf x_k - \mathbf x_{apex}) \times \mathbf f_k) \cdot \mathbf n\, \Delta r_k

    Parameters
    ----------
    force, position : array (..., n, 3)
        Section forces per unit length (N/m) and positions (m), inertial, for all blades (the
        leading axes are summed, e.g. (B, n, 3) for one azimuth of a B-bladed rotor).
    apex : array (3,)
        Rotor apex, m.
    shaft : array (3,)
        Unit vector of the rotor angular velocity (downwind shaft axis).
    """
    f = np.asarray(force, dtype=float)
    x = np.asarray(position, dtype=float) - np.asarray(apex, dtype=float)
    n = np.asarray(shaft, dtype=float)
    n = n / np.linalg.norm(n)
    require(f.shape == x.shape and f.shape[-2:] == (rotor.n_sections, 3),
            f"force and position must both have shape (..., {rotor.n_sections}, 3), got "
            f"{f.shape} and {x.shape}")
    w = rotor.width[:, None]
    total = np.sum(f * w, axis=tuple(range(f.ndim - 1)))
    torque = float(np.sum(np.cross(x, f) @ n * rotor.width))
    return RotorLoads(thrust=float(total @ n), torque=torque, force=total)
