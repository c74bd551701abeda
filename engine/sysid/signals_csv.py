"""Reading measured signals from CSV files into a :class:`SignalRecord`.

The file has one header line of column names (lines starting with ``#`` before it are comments),
then one row per sample: a time column (s) and named channels. A :class:`ColumnMapping` says
which columns are the blade channels (blade 1..B, the same coordinate on every blade), which are
inertial (tower) channels, and where the rotor azimuth comes from: an azimuth column (blade 1,
zero pointing down, rad or deg), a rotor-speed column (rad/s, integrated from an initial azimuth) or
a constant rotor speed. Missing columns, non-numeric or empty cells, NaN and non-uniform sampling
raise :class:`engine.core.validation.InputError` naming the column and row.
"""
from __future__ import annotations

import csv
from dataclasses import dataclass
from pathlib import Path
from typing import Optional

import numpy as np

from engine.core.validation import InputError, check_choice, check_finite, check_positive, require
from engine.io.text_file import read_text
from engine.sysid.signals import SignalRecord

__all__ = ["ColumnMapping", "read_signals_csv", "write_signals_csv", "SAMPLING_RTOL"]

#: Largest deviation of a sample interval from the median interval, relative, for uniform sampling
#: (allows the rounding of times printed with a few digits).
SAMPLING_RTOL = 1e-3


@dataclass(frozen=True)
class ColumnMapping:
    """Which CSV columns hold what.

    Attributes
    ----------
    blades : tuple of str
        Columns of blade 1..B (same local coordinate on every blade); may be empty.
    tower : tuple of str
        Inertial-frame channels (tower, nacelle); may be empty.
    time : str
        Time column, s.
    azimuth : str, optional
        Blade-1 azimuth column (zero pointing down).
    azimuth_unit : {"rad", "deg"}
    rotor_speed_column : str, optional
        Rotor speed column in rad/s (the azimuth is its time integral from ``initial_azimuth``).
    rotor_speed : float, optional
        Constant rotor speed in rad/s (``psi = initial_azimuth + Omega (t - t_0)``).
    initial_azimuth : float
        Blade-1 azimuth at the first sample in rad (with ``rotor_speed`` or ``rotor_speed_column``).
    blade_coordinate : str
        Name of the blade coordinate (``edge``, ``flap``...) for whirl-amplitude keys and labels.
    """

    blades: tuple = ()
    tower: tuple = ()
    time: str = "time"
    azimuth: Optional[str] = None
    azimuth_unit: str = "rad"
    rotor_speed_column: Optional[str] = None
    rotor_speed: Optional[float] = None
    initial_azimuth: float = 0.0
    blade_coordinate: str = "blade"

    def __post_init__(self):
        object.__setattr__(self, "blades", tuple(self.blades))
        object.__setattr__(self, "tower", tuple(self.tower))
        check_choice("azimuth_unit", self.azimuth_unit, ("rad", "deg"))
        sources = [x is not None for x in (self.azimuth, self.rotor_speed_column, self.rotor_speed)]
        require(sum(sources) == 1, "give exactly one of azimuth column, rotor speed column or rotor speed "
                                   f"(got {sum(sources)})")
        if self.rotor_speed is not None:
            check_positive("rotor_speed", self.rotor_speed, "rad/s")
        check_finite("initial_azimuth", self.initial_azimuth)
        require(len(self.blades) + len(self.tower) >= 1, "map at least one blade or tower channel")
        require(len(self.blades) == 0 or len(self.blades) >= 3,
                f"give one column per blade (3 for a three-bladed rotor), got {len(self.blades)}")
        used = list(self.blades) + list(self.tower)
        require(len(set(used)) == len(used), f"a column is mapped twice: {used}")


def _parse_table(path: Path):
    text = read_text(path, "CSV file")
    lines = [ln for ln in text.splitlines() if ln.strip() and not ln.lstrip().startswith("#")]
    require(len(lines) >= 3, f"CSV file {str(path)!r} needs a header line and at least 2 rows of samples")
    delimiter = next((d for d in (",", ";", "\t") if d in lines[0]), None)
    if delimiter is None:
        rows = [ln.split() for ln in lines]
    else:
        rows = list(csv.reader(lines, delimiter=delimiter))
    header = [h.strip() for h in rows[0]]
    return header, rows[1:]


def _column(header, rows, name: str, path: Path) -> np.ndarray:
    require(name in header, f"column {name!r} not found in {str(path)!r}; columns are {', '.join(header)}")
    i = header.index(name)
    out = np.empty(len(rows))
    for r, row in enumerate(rows):
        line = r + 2  # header is line 1 of the data lines
        require(i < len(row) and row[i].strip() != "",
                f"column {name!r} is empty in data row {line - 1} of {str(path)!r}")
        try:
            out[r] = float(row[i])
        except ValueError:
            raise InputError(f"column {name!r}, data row {line - 1}: {row[i]!r} is not a number") from None
        require(np.isfinite(out[r]), f"column {name!r}, data row {line - 1}: value {row[i].strip()!r} "
                                     "is not finite (NaN or inf)")
    return out


def read_signals_csv(path, mapping: ColumnMapping) -> SignalRecord:
    """Read a CSV file of measured signals.

    Parameters
    ----------
    path : str or Path
    mapping : ColumnMapping

    Returns
    -------
    SignalRecord
        Signals named by their columns (blades first, then tower channels); times regularised to
        ``t_0 + n dt`` with the mean interval; rotor speed from the mapping (or the mean slope of the
        unwrapped azimuth column).
    """
    path = Path(path)
    header, rows = _parse_table(path)
    t = _column(header, rows, mapping.time, path)
    dt = np.diff(t)
    require(np.all(dt > 0), f"time column {mapping.time!r} must increase strictly "
                            f"(data row {int(np.argmax(dt <= 0)) + 2} does not)")
    med = float(np.median(dt))
    dev = np.abs(dt - med) / med
    if np.any(dev > SAMPLING_RTOL):
        k = int(np.flatnonzero(dev > SAMPLING_RTOL)[0])  # first offending interval
        raise InputError(f"time column {mapping.time!r} is not uniformly sampled: interval {dt[k]:.6g} s "
                         f"before data row {k + 2} differs from the median {med:.6g} s by {100 * dev[k]:.3g}% "
                         f"(allowed {100 * SAMPLING_RTOL:g}%); resample the signals first")
    n = t.size
    dt_mean = (t[-1] - t[0]) / (n - 1)
    time = t[0] + dt_mean * np.arange(n)
    if mapping.azimuth is not None:
        az = _column(header, rows, mapping.azimuth, path)
        if mapping.azimuth_unit == "deg":
            az = np.deg2rad(az)
        psi = np.unwrap(az)
        omega = float(np.polyfit(time - time[0], psi, 1)[0])
        require(omega > 0, f"azimuth column {mapping.azimuth!r} must increase on average (rotor turning), "
                           f"mean rotor speed {omega:.4g} rad/s")
    elif mapping.rotor_speed_column is not None:
        w = _column(header, rows, mapping.rotor_speed_column, path)
        omega = float(np.mean(w))
        require(omega > 0, f"rotor speed column {mapping.rotor_speed_column!r} must have a positive mean, "
                           f"got {omega:.4g} rad/s")
        # trapezoidal integral of the sampled speed (exact for a piecewise linear speed)
        psi = mapping.initial_azimuth + np.concatenate([[0.0], np.cumsum(0.5 * (w[1:] + w[:-1]) * dt_mean)])
    else:
        omega = float(mapping.rotor_speed)
        psi = mapping.initial_azimuth + omega * (time - time[0])
    names = tuple(mapping.blades) + tuple(mapping.tower)
    values = np.array([_column(header, rows, c, path) for c in names])
    return SignalRecord(time, psi, values, names, omega, tuple(mapping.blades) or None, mapping.blade_coordinate)


def write_signals_csv(path, record: SignalRecord, azimuth_column: str = "azimuth",
                      time_column: str = "time") -> None:
    """Write ``record`` as CSV (time, azimuth in rad, then every signal), full precision."""
    header = [time_column, azimuth_column] + list(record.names)
    data = np.column_stack([record.time, record.psi, record.values.T])
    with open(path, "w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(header)
        for row in data:
            w.writerow([repr(float(x)) for x in row])
