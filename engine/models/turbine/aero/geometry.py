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
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

__all__ = ["RotorFrames", "rotor_frames", "chord_axis"]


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
