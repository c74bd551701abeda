"""Uniformly sampled signal records: the common input of every identification routine.

A record holds N_h signals sampled at N equally spaced times, the blade-1 azimuth at each sample
and the names of the blade signals (one per blade, in blade order), so the Coleman
post-processing (:mod:`engine.sysid.cpp`) and the periodic partial Floquet analysis
(:mod:`engine.sysid.pfa`) know which signals live in the rotating frame. Every other signal is taken
as observed in the inertial frame (tower, nacelle).
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Optional

import numpy as np

from engine.core.validation import check_positive, require

__all__ = ["SignalRecord"]

#: Relative tolerance on the sample spacing for a record to count as uniformly sampled.
UNIFORM_SAMPLING_RTOL = 1e-6
#: fewest samples per rotor revolution of a record (below, not even the 1P harmonic is resolved)
MIN_SAMPLES_PER_REVOLUTION = 2


@dataclass(frozen=True)
class SignalRecord:
    """Signals ``h_s(t_n)`` sampled at uniform times.

    Attributes
    ----------
    time : ndarray, shape (N,)
        Sample times in s, uniformly spaced.
    psi : ndarray, shape (N,)
        Blade-1 azimuth at each sample in rad (zero pointing down; blade j at
        ``psi + 2 pi (j-1)/B``).
    values : ndarray, shape (N_h, N)
        Signal values (units of each channel).
    names : tuple of str
        Signal names, length N_h.
    rotor_speed : float
        Mean rotor speed Omega in rad/s (> 0).
    blade_names : tuple of str or None
        Names of the blade signals of blade 1..B (a subset of ``names``), or None if the record has
        no blade signals of one coordinate.
    blade_coordinate : str
        Blade-local name of the blade signals (``edge``, ``flap``), used in whirl-amplitude keys.
    """

    time: np.ndarray
    psi: np.ndarray
    values: np.ndarray
    names: tuple
    rotor_speed: float
    blade_names: Optional[tuple] = None
    blade_coordinate: str = "blade"

    def __post_init__(self):
        t = np.asarray(self.time, dtype=float)
        v = np.atleast_2d(np.asarray(self.values, dtype=float))
        p = np.asarray(self.psi, dtype=float)
        object.__setattr__(self, "time", t)
        object.__setattr__(self, "values", v)
        object.__setattr__(self, "psi", p)
        object.__setattr__(self, "names", tuple(self.names))
        check_positive("rotor_speed", self.rotor_speed, "rad/s")
        require(t.ndim == 1 and t.size >= 2, f"time must be 1-D with at least 2 samples, got shape {t.shape}")
        require(p.shape == t.shape, f"psi must have the shape of time {t.shape}, got {p.shape}")
        require(v.shape == (len(self.names), t.size),
                f"values must have shape (n_signals={len(self.names)}, n_samples={t.size}), got {v.shape}")
        require(len(set(self.names)) == len(self.names), f"signal names must be unique, got {self.names}")
        require(np.all(np.isfinite(v)), "signal values must be finite (found NaN or inf)")
        dt = np.diff(t)
        require(np.all(dt > 0), "time must be strictly increasing")
        require(np.ptp(dt) <= UNIFORM_SAMPLING_RTOL * 10 * np.mean(dt) + 1e-12 * abs(t[-1]),
                f"time must be uniformly sampled (spacing varies from {dt.min():.6g} to {dt.max():.6g} s)")
        spr = 2 * np.pi / self.rotor_speed / float((t[-1] - t[0]) / (t.size - 1))
        require(spr >= MIN_SAMPLES_PER_REVOLUTION,
                f"rotor_speed {self.rotor_speed:.6g} rad/s gives {spr:.3g} samples per revolution (at least "
                f"{MIN_SAMPLES_PER_REVOLUTION} needed to resolve the rotor's harmonics): "
                "is it the rotor speed in rad/s?")
        if self.blade_names is not None:
            b = tuple(self.blade_names)
            object.__setattr__(self, "blade_names", b)
            missing = [n for n in b if n not in self.names]
            require(not missing, f"blade signals {missing} are not among the signals {list(self.names)}")
            require(len(b) >= 1 and len(set(b)) == len(b), f"blade_names must be distinct, got {b}")

    # ----------------------------------------------------------------------------------------------
    @property
    def n_signals(self) -> int:
        return len(self.names)

    @property
    def n_samples(self) -> int:
        return self.time.size

    @property
    def dt(self) -> float:
        """Sample interval in s."""
        return float((self.time[-1] - self.time[0]) / (self.time.size - 1))

    @property
    def period(self) -> float:
        """Rotor period T = 2 pi / Omega in s."""
        return 2 * np.pi / self.rotor_speed

    @property
    def samples_per_revolution(self) -> float:
        return self.period / self.dt

    @property
    def duration_revolutions(self) -> float:
        return (self.time[-1] - self.time[0] + self.dt) / self.period

    @property
    def inertial_names(self) -> tuple:
        blades = set(self.blade_names or ())
        return tuple(n for n in self.names if n not in blades)

    def signal(self, name: str) -> np.ndarray:
        require(name in self.names, f"unknown signal {name!r}; choose one of {', '.join(self.names)}")
        return self.values[self.names.index(name)]

    def slice(self, start: int, stop: int) -> "SignalRecord":
        """Samples ``start:stop`` as a new record."""
        return SignalRecord(self.time[start:stop], self.psi[start:stop], self.values[:, start:stop],
                            self.names, self.rotor_speed, self.blade_names, self.blade_coordinate)

    def with_values(self, values: np.ndarray) -> "SignalRecord":
        """Same times and names, new values (e.g. with measurement noise added)."""
        return SignalRecord(self.time, self.psi, values, self.names, self.rotor_speed, self.blade_names,
                            self.blade_coordinate)
