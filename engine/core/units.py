"""Unit conversions used at the interfaces (the engine computes in SI: rad/s, rad, s).

One definition of each: the CLI, the dashboard and the models convert with these.
"""
from __future__ import annotations

import math

import numpy as np

__all__ = ["RAD_S_PER_RPM", "rpm_to_rad_s", "rad_s_to_rpm", "rpm_to_hz", "hz_to_rpm", "finite_or_none", "convert"]

#: rad/s per rpm: 1 rpm = 2 pi / 60 rad/s
RAD_S_PER_RPM = 2.0 * math.pi / 60.0


def rpm_to_rad_s(rpm):
    """Rotor speed in rad/s from rev/min (scalar or array)."""
    return np.asarray(rpm, dtype=float) * RAD_S_PER_RPM if np.ndim(rpm) else float(rpm) * RAD_S_PER_RPM


def rad_s_to_rpm(rad_s):
    """Rotor speed in rev/min from rad/s (scalar or array)."""
    return np.asarray(rad_s, dtype=float) / RAD_S_PER_RPM if np.ndim(rad_s) else float(rad_s) / RAD_S_PER_RPM


def rpm_to_hz(rpm):
    """Rotational frequency in Hz (revolutions per second) from rev/min (scalar or array)."""
    return np.asarray(rpm, dtype=float) / 60.0 if np.ndim(rpm) else float(rpm) / 60.0


def finite_or_none(x):
    """``float(x)`` when finite, else None (JSON has no NaN or infinity)."""
    x = float(x)
    return x if math.isfinite(x) else None


def hz_to_rpm(hz):
    """Rev/min from a rotational frequency in Hz (scalar or array)."""
    return np.asarray(hz, dtype=float) * 60.0 if np.ndim(hz) else float(hz) * 60.0


#: rotor-speed units -> rad/s per unit (what :func:`convert` converts between)
_SPEED_UNITS = {"rad/s": 1.0, "rpm": RAD_S_PER_RPM}


def convert(values, from_unit: str, to_unit: str):
    """``values`` (scalar or array) given in ``from_unit`` expressed in ``to_unit``: unchanged for
    the same unit, rpm <-> rad/s for a rotor speed; ValueError for any other pair."""
    if from_unit == to_unit:
        return values
    if from_unit in _SPEED_UNITS and to_unit in _SPEED_UNITS:
        factor = _SPEED_UNITS[from_unit] / _SPEED_UNITS[to_unit]
        return np.asarray(values, dtype=float) * factor if np.ndim(values) else float(values) * factor
    raise ValueError(f"cannot convert {from_unit!r} to {to_unit!r}")
