"""Steady operating schedule of a turbine: wind speed -> rotor speed and blade pitch.

Read from a CSV with columns ``wind_speed_m_s, rotor_speed_rpm, pitch_deg`` (the NREL 5-MW file
``engine/data/nrel5mw/operating_points.csv``); values between the tabulated wind speeds are
interpolated linearly.
"""
from __future__ import annotations

import csv
import math
from dataclasses import dataclass

import numpy as np

from engine.core.units import rpm_to_rad_s
from engine.core.validation import InputError, check_finite
from engine.io.archive_path import as_input_path
from engine.io.openfast_deck import read_text_capped
from engine.models.turbine.definition import DATA_DIR

__all__ = ["OperatingPoint", "OperatingSchedule", "load_operating_schedule", "DEFAULT_SCHEDULE"]

DEFAULT_SCHEDULE = DATA_DIR / "operating_points.csv"
_COLUMNS = ("wind_speed_m_s", "rotor_speed_rpm", "pitch_deg")
#: largest schedule file read, bytes (a schedule has tens of rows)
MAX_SCHEDULE_BYTES = 2 ** 20


@dataclass(frozen=True)
class OperatingPoint:
    """One steady operating point.

    Attributes
    ----------
    wind_speed : float
        Hub-height wind speed, m/s.
    rpm : float
        Rotor speed, rev/min.
    pitch_deg : float
        Collective blade pitch, deg (positive towards feather).
    """

    wind_speed: float
    rpm: float
    pitch_deg: float

    @property
    def rotor_speed(self) -> float:
        """Rotor speed in rad/s."""
        return rpm_to_rad_s(self.rpm)

    @property
    def pitch(self) -> float:
        """Pitch in rad."""
        return math.radians(self.pitch_deg)


@dataclass(frozen=True, eq=False)
class OperatingSchedule:
    """Tabulated schedule; ``at(ws)`` interpolates linearly (rpm and pitch) between wind speeds."""

    wind_speed: np.ndarray
    rpm: np.ndarray
    pitch_deg: np.ndarray
    source: str = ""

    def at(self, wind_speed: float) -> OperatingPoint:
        """Operating point at hub-height wind speed ``wind_speed`` (m/s).

        Raises
        ------
        InputError
            If the wind speed is outside the tabulated range (an unknown operating point).
        """
        ws = check_finite("operating point wind speed", wind_speed)
        lo, hi = float(self.wind_speed[0]), float(self.wind_speed[-1])
        if not (lo <= ws <= hi):
            raise InputError(f"unknown operating point: wind speed {wind_speed!r} m/s is outside the "
                             f"schedule {self.source or ''} range [{lo:g}, {hi:g}] m/s")
        return OperatingPoint(ws, float(np.interp(ws, self.wind_speed, self.rpm)),
                              float(np.interp(ws, self.wind_speed, self.pitch_deg)))


def load_operating_schedule(path=None) -> OperatingSchedule:
    """Read the schedule CSV (default: the NREL 5-MW schedule shipped with the engine).

    Malformed files raise :class:`InputError` naming file, line and column.
    """
    p = as_input_path(path) if path is not None else DEFAULT_SCHEDULE
    text = read_text_capped(p, MAX_SCHEDULE_BYTES, what="operating schedule")
    rows = list(csv.reader(text.splitlines()))
    if not rows or tuple(c.strip() for c in rows[0]) != _COLUMNS:
        got = repr(",".join(rows[0])[:80]) if rows else "(empty file)"  # repr: no raw control characters
        raise InputError(f"{p.name}, line 1: header must be {','.join(_COLUMNS)}, got {got}")
    data = []
    for lineno, row in enumerate(rows[1:], start=2):
        if not row or not "".join(row).strip():
            continue
        if len(row) != 3:
            raise InputError(f"{p.name}, line {lineno}: expected 3 values, got {len(row)}")
        vals = []
        for col, tok in zip(_COLUMNS, row):
            try:
                v = float(tok)
            except ValueError:
                v = math.nan
            if not math.isfinite(v):
                raise InputError(f"{p.name}, line {lineno}: field {col}: expected a finite number, got {tok!r}")
            vals.append(v)
        data.append(vals)
    if len(data) < 2:
        raise InputError(f"{p.name}: needs at least 2 operating points, got {len(data)}")
    a = np.array(data)
    if np.any(np.diff(a[:, 0]) <= 0):
        raise InputError(f"{p.name}: field {_COLUMNS[0]}: wind speeds must increase strictly")
    if np.any(a[:, 0] < 0) or np.any(a[:, 1] < 0):
        raise InputError(f"{p.name}: wind speeds and rotor speeds must be >= 0")
    return OperatingSchedule(a[:, 0], a[:, 1], a[:, 2], source=p.name)
