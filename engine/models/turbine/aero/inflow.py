"""Free wind at points of the rotor: power-law shear and yaw error.

.. math:: \\mathbf V(z) = V_H \\left(\\frac{z}{z_H}\\right)^a (\\cos\\gamma, -\\sin\\gamma, 0)

in the inertial frame of :mod:`engine.models.turbine.aero.geometry` (x along the shaft's horizontal
projection). V_H is the wind speed at the reference (hub) height z_H, a the shear exponent
(0 uniform, 0.2 normal, 0.55 extreme), and gamma the yaw error: the angle by which the rotor is
yawed counter-clockwise (seen from above, OpenFAST's positive nacelle yaw) away from the wind, so
the wind arrives at -gamma in the rotor's frame.
"""
from __future__ import annotations

import numpy as np

from engine.core.validation import check_finite, check_positive, check_range, require

__all__ = ["free_wind", "wind_direction"]


def wind_direction(yaw_error: float) -> np.ndarray:
    """Unit vector of the free wind for yaw error ``yaw_error`` (rad)."""
    return np.array([np.cos(yaw_error), -np.sin(yaw_error), 0.0])


def free_wind(height, wind_speed: float, shear_exponent: float, reference_height: float,
              yaw_error: float = 0.0) -> np.ndarray:
    """Free-wind vectors (m/s) at heights ``height`` above ground (m), shape ``height.shape + (3,)``.

    Raises
    ------
    InputError
        For a negative wind speed, a shear exponent outside [0, 1], a yaw error outside
        [-pi/2, pi/2] rad, or a point at or below the ground with shear.
    """
    v_h = check_range("wind_speed", wind_speed, 0.0, 100.0, "m/s")
    a = check_range("shear_exponent", shear_exponent, 0.0, 1.0)
    z_h = check_positive("reference_height", reference_height, "m")
    gamma = check_range("yaw_error", yaw_error, -np.pi / 2, np.pi / 2, "rad")
    z = np.asarray(height, dtype=float)
    check_finite("height", float(np.sum(z)))
    if a != 0.0:
        require(np.all(z > 0), f"height must be > 0 m for a sheared wind, got min {np.min(z):g} m")
        speed = v_h * (z / z_h) ** a
    else:
        speed = np.full(z.shape, v_h)
    return speed[..., None] * wind_direction(gamma)
