"""Rigid rotor geometry for the steady aerodynamics (inertial unit vectors per blade azimuth).

Inertial frame (OpenFAST): x downwind (along the undisturbed wind at zero yaw), y lateral (to the
left looking downwind), z up; origin on the ground below the rotor apex. The rotor turns
clockwise seen from upwind, i.e. its angular velocity points along the downwind shaft axis n.

With the ElastoDyn shaft tilt tau (negative raises the apex) and precone p (negative cones the
blades upwind):

.. math::
    n = (\\cos\\tau, 0, \\sin\\tau), \\quad a_3 = (-\\sin\\tau, 0, \\cos\\tau), \\quad a_2 = (0, 1, 0)

    e_r(\\psi) = -\\cos\\psi\\, a_3 + \\sin\\psi\\, a_2 \\quad (\\psi = 0 \\text{ pointing down}),
    \\qquad t = n \\times e_r = \\cos\\psi\\, a_2 + \\sin\\psi\\, a_3

    e_s = \\cos p\\, e_r + \\sin p\\, n \\;\\text{(blade axis)}, \\qquad
    e_x = \\cos p\\, n - \\sin p\\, e_r \\;\\text{(normal to the cone, downwind)}

t is the direction of blade motion, e_x the out-of-plane (thrust) direction of a section.

Deflected sections (:func:`small_rotation`, :func:`aerodyn_section_axes`). ElastoDyn turns the
frame of a blade element by its bending slopes as one finite rotation (SetCoordSy in
OpenFAST modules/elastodyn/src/ElastoDyn.f90: ``SmllRotTrans`` of the rotation vector
(ThetaLxb, ThetaLyb, 0), a rotation about that vector by the arctangent of its length) and
passes it to AeroDyn as the BladeMotion orientation (ED_CalcOutput: rows n1, n2, n3). AeroDyn 15
(modules/aerodyn/src/AeroDyn.f90, SetInputsForBEMT) then writes the node orientation relative to
the blade's no-pitch frame (hub, azimuth and cone of the blade root) as the 1-2-3 Euler angles
(EulerExtract, nwtc-library NWTC_Num.f90: M = R_z(t3) R_y(t2) R_x(t1)), takes the section's
twist as theta = -t3 and measures the inflow (V_x, V_y) and applies the loads in the frame
R_y(t2) of the no-pitch frame: the out-of-plane "curve" t2 is kept, the in-plane "live sweep"
t1 is dropped ("without live sweep (due to in-plane deflection), blade-pitch and twist").
With both slopes present this differs from the exact section plane at second order (the
product t1 t2 of the two slopes, amplified by the tip-speed ratio in the inflow angle).
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

__all__ = ["RotorFrames", "rotor_frames", "chord_axis", "small_rotation", "euler_angles",
           "euler_matrix", "aerodyn_section_axes", "cross_matrix"]


@dataclass(frozen=True)
class RotorFrames:
    """Unit vectors of the rigid rotor at azimuths psi (shape (P,)); vectors have shape (P, 3).

    Attributes
    ----------
    azimuth : ndarray (P,)
        Blade azimuths, rad (0 = pointing down).
    shaft : ndarray (3,)
        Downwind shaft axis n (direction of the rotor angular velocity).
    radial, tangential, span, cone_normal : ndarray (P, 3)
        e_r, t, e_s, e_x of the module docstring.
    """

    azimuth: np.ndarray
    shaft: np.ndarray
    radial: np.ndarray
    tangential: np.ndarray
    span: np.ndarray
    cone_normal: np.ndarray


def rotor_frames(azimuth, shaft_tilt: float, precone: float) -> RotorFrames:
    """Rotor unit vectors at blade azimuths ``azimuth`` (rad)."""
    psi = np.atleast_1d(np.asarray(azimuth, dtype=float))
    n = np.array([np.cos(shaft_tilt), 0.0, np.sin(shaft_tilt)])
    a3 = np.array([-np.sin(shaft_tilt), 0.0, np.cos(shaft_tilt)])
    a2 = np.array([0.0, 1.0, 0.0])
    c, s = np.cos(psi)[:, None], np.sin(psi)[:, None]
    e_r = -c * a3 + s * a2
    t = c * a2 + s * a3
    e_s = np.cos(precone) * e_r + np.sin(precone) * n
    e_x = np.cos(precone) * n - np.sin(precone) * e_r
    return RotorFrames(azimuth=psi, shaft=n, radial=e_r, tangential=t, span=e_s, cone_normal=e_x)


def chord_axis(tangential, cone_normal, theta):
    """Chord direction (leading edge to trailing edge) of a section twisted/pitched by ``theta``.

    .. math:: e_c = -\\cos\\theta\\, t + \\sin\\theta\\, e_x

    theta (rad) = aerodynamic twist + pitch, positive towards feather (theta = 90 deg puts the
    chord along the wind). Broadcasts over leading dimensions; vectors in the last axis.
    """
    th = np.asarray(theta, dtype=float)[..., None]
    return -np.cos(th) * np.asarray(tangential) + np.sin(th) * np.asarray(cone_normal)


def cross_matrix(v):
    """Cross-product matrices [v x] of vectors v (..., 3) -> (..., 3, 3)."""
    v = np.asarray(v, dtype=float)
    k = np.zeros(v.shape + (3,))
    k[..., 0, 1], k[..., 0, 2], k[..., 1, 2] = -v[..., 2], v[..., 1], -v[..., 0]
    k[..., 1, 0], k[..., 2, 0], k[..., 2, 1] = v[..., 2], -v[..., 1], v[..., 0]
    return k


def small_rotation(w, angle: str = "arctan"):
    """Rotation matrices (..., 3, 3) (acting on column vectors) of rotation vectors w (..., 3).

    The rotation is about w/|w|; its angle is arctan|w| (``angle="arctan"``: ElastoDyn's
    ``SmllRotTrans`` of a small-angle vector, the frame whose axes are the normalised
    e + w x e of the axes on w's normal plane) or |w| (``angle="exact"``: the exponential map).
    """
    w = np.asarray(w, dtype=float)
    th = np.sqrt(np.einsum("...i,...i->...", w, w))
    ang = np.arctan(th) if angle == "arctan" else th
    axis = w / np.where(th > 0, th, 1.0)[..., None]
    s, c = np.sin(ang), np.cos(ang)
    # Rodrigues: R = I + s [n x] + (1 - c) [n x]^2 with [n x]^2 = n n^T - I for a unit axis n,
    # written out elementwise (a batched 3 x 3 product costs more than the whole formula)
    r = (1.0 - c)[..., None, None] * (axis[..., :, None] * axis[..., None, :])
    diag = np.arange(3)
    r[..., diag, diag] += c[..., None]
    sn = s[..., None] * axis
    r[..., 0, 1] -= sn[..., 2]
    r[..., 0, 2] += sn[..., 1]
    r[..., 1, 2] -= sn[..., 0]
    r[..., 1, 0] += sn[..., 2]
    r[..., 2, 0] -= sn[..., 1]
    r[..., 2, 1] += sn[..., 0]
    return r


def euler_angles(m):
    """1-2-3 Euler angles (t1, t2, t3) of change-of-basis matrices m (..., 3, 3) (rows: the local
    axes in the reference axes), m = R_z(t3) R_y(t2) R_x(t1) as in OpenFAST's EulerExtract."""
    m = np.asarray(m, dtype=float)
    t3 = np.arctan2(-m[..., 1, 0], m[..., 0, 0])
    cz, sz = np.cos(t3), np.sin(t3)
    cy = np.hypot(m[..., 0, 0], m[..., 1, 0])
    cy = np.where(np.abs(cz) > 0.5, np.sign(m[..., 0, 0] * cz), np.sign(-m[..., 1, 0] * sz)) * cy
    t2 = np.arctan2(m[..., 2, 0], cy)
    t1 = np.arctan2(sz * m[..., 0, 2] + cz * m[..., 1, 2], sz * m[..., 0, 1] + cz * m[..., 1, 1])
    return t1, t2, t3


def euler_matrix(t1, t2, t3):
    """m = R_z(t3) R_y(t2) R_x(t1) (change of basis, OpenFAST's EulerConstruct), (..., 3, 3)."""
    t1, t2, t3 = np.broadcast_arrays(*(np.asarray(t, dtype=float) for t in (t1, t2, t3)))
    cx, sx, cy, sy, cz, sz = np.cos(t1), np.sin(t1), np.cos(t2), np.sin(t2), np.cos(t3), np.sin(t3)
    m = np.empty(t1.shape + (3, 3))
    m[..., 0, 0], m[..., 0, 1], m[..., 0, 2] = cy * cz, cx * sz + sx * sy * cz, sx * sz - cx * sy * cz
    m[..., 1, 0], m[..., 1, 1], m[..., 1, 2] = -cy * sz, cx * cz - sx * sy * sz, sx * cz + cx * sy * sz
    m[..., 2, 0], m[..., 2, 1], m[..., 2, 2] = sy, -sx * cy, cx * cy
    return m


def aerodyn_section_axes(section, nopitch):
    r"""Span and chord axes (..., 3) in which AeroDyn 15's BEM sees a deflected section.

    ``section`` (..., 3, 3): rows e_n, e_c, e_s of the deflected section (chord normal, chord
    leading -> trailing edge, span); ``nopitch`` (..., 3, 3): rows e_x, -t, e_s of the blade's
    coned, unpitched root frame (:func:`rotor_frames`), turned with the rotor. With
    (t1, t2, t3) = :func:`euler_angles` of section . nopitch^T the axes are the z row of
    R_y(t2) nopitch and the chord at the twist theta = -t3 in that frame (module docstring):

    .. math:: e_s^{AD} = z_w, \qquad e_c^{AD} = \sin\theta\, x_w + \cos\theta\, y_w

    :func:`engine.models.turbine.aero.section_loads` with these axes gives AeroDyn's
    alpha = phi - theta, phi = atan2(V_x, V_y) in (x_w, y_w), and its loads along x_w, y_w.
    For an undeflected section they are the section's own span and chord axes.
    """
    section = np.asarray(section, dtype=float)
    nopitch = np.asarray(nopitch, dtype=float)
    t1, t2, t3 = euler_angles(section @ np.swapaxes(nopitch, -1, -2))
    w = euler_matrix(np.zeros_like(t2), t2, np.zeros_like(t2)) @ nopitch
    chord = -np.sin(t3)[..., None] * w[..., 0, :] + np.cos(t3)[..., None] * w[..., 1, :]
    return w[..., 2, :], chord
