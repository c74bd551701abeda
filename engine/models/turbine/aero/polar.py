"""Airfoil polars: smooth interpolation and the Oye dynamic-stall decomposition.

The static coefficients C_L, C_D, C_M are interpolated over the angle of attack alpha (rad) with a
piecewise cubic Hermite interpolant (``scipy.interpolate.PchipInterpolator``): C1-continuous, no
overshoot between table points, so numerical derivatives of the loads are well defined.

Oye dynamic stall (Hansen, Gaunaa, Madsen, "A Beddoes-Leishman type dynamic stall model in
state-space and indicial formulations", Risoe-R-1354, 2004, section 2.3; MODELS.md section 3):

.. math::
    C_L = C_{L,fa}(\\alpha) f + C_{L,fs}(\\alpha) (1 - f), \\qquad
    \\dot f = \\frac{2 W}{\\tau_f c} (f_{st}(\\alpha) - f)

with the fully attached lift :math:`C_{L,fa} = C_{L\\alpha} (\\alpha - \\alpha_0)`, the static
separation function from Kirchhoff's flat-plate relation

.. math:: C_{L,st} = C_{L\\alpha} (\\alpha - \\alpha_0) \\left(\\frac{1 + \\sqrt{f_{st}}}{2}\\right)^2
    \\;\\Rightarrow\\; f_{st} = \\left(2 \\sqrt{\\frac{C_{L,st}}{C_{L\\alpha}(\\alpha-\\alpha_0)}} - 1\\right)^2

(clipped to [0, 1]; f_st = 0 where the ratio is below 1/4 or negative), and the fully separated
lift from :math:`C_{L,st} = C_{L,fa} f_{st} + C_{L,fs} (1 - f_{st})`. With Kirchhoff's relation this
has the closed form :math:`C_{L,fs} = C_{L,fa} (1 + 3\\sqrt{f_{st}}) / (4 (1 + \\sqrt{f_{st}}))`,
free of the 0/0 at f_st = 1 (where C_L,fs = C_L,st / 2, as in Hansen et al.); where f_st = 0,
C_L,fs = C_L,st.

The zero-lift angle alpha_0 is the root of the interpolated C_L nearest the file's ``alpha0``;
the slope :math:`C_{L\\alpha}` is the file's ``C_nalpha`` (AeroDyn's attached-flow slope), or a
least-squares fit over alpha_0 - 2 deg .. alpha_0 + 6 deg when the file has no unsteady data.
Where C_L,st exceeds C_L,fa (ratio > 1), f_st = 1 and C_L,fs = C_L,fa / 2 (the closed form at
f_st = 1, continuous with the Kirchhoff region).
The lift returned for a separation state f is written as

.. math:: C_L = C_{L,st}(\\alpha) + (C_{L,fa}(\\alpha) - C_{L,fs}(\\alpha)) (f - f_{st}(\\alpha)),

which equals the Oye expression wherever the decomposition holds and reproduces the static
polar exactly at f = f_st (so the dynamic model's steady state is the quasi-steady one).
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.interpolate import PchipInterpolator
from scipy.optimize import brentq

from engine.core.validation import InputError, check_positive

from engine.models.turbine.aero.inputs import AirfoilTable

__all__ = ["AirfoilPolar", "PolarCoefficients", "DEFAULT_TAU_F"]

#: Non-dimensional time constant of the separation point (semi-chord time), Hansen et al. 2004.
DEFAULT_TAU_F = 6.0

# Resolution of the tabulated separation function (rad); 0.1 deg resolves the 1-deg polar tables.
_FINE_STEP = np.deg2rad(0.1)
_NO_LIFT = 1e-3  # |C_L| below this everywhere: a cylinder (the IEA 15-MW files give 1e-4)


@dataclass(frozen=True)
class PolarCoefficients:
    """Polar values at given angles of attack (arrays of one shape).

    Attributes
    ----------
    cl, cd, cm : ndarray
        Static lift, drag, quarter-chord moment coefficients.
    cl_attached, cl_separated : ndarray
        C_L,fa and C_L,fs of the Oye decomposition.
    f_static : ndarray
        Static separation function f_st in [0, 1].
    """

    cl: np.ndarray
    cd: np.ndarray
    cm: np.ndarray
    cl_attached: np.ndarray
    cl_separated: np.ndarray
    f_static: np.ndarray


@dataclass(frozen=True)
class AirfoilPolar:
    """Interpolated static polar of one airfoil with its Oye decomposition.

    Build with :meth:`from_table`. All angles in rad.

    Attributes
    ----------
    name : str
    alpha0 : float
        Zero-lift angle of attack, rad (root of the interpolated C_L nearest the file's alpha0).
    lift_slope : float
        C_L,alpha, 1/rad (0 for an airfoil without lift, e.g. a cylinder).
    has_lift : bool
        False when C_L is identically zero; then f has no effect on the loads.
    """

    name: str
    alpha0: float
    lift_slope: float
    has_lift: bool
    _static: PchipInterpolator       # alpha -> (cl, cd, cm)
    _separation: PchipInterpolator   # alpha -> (f_st, cl_fs)

    # ------------------------------------------------------------------------------------------
    @classmethod
    def from_table(cls, table: AirfoilTable) -> "AirfoilPolar":
        alpha = np.deg2rad(table.alpha_deg)
        static = PchipInterpolator(alpha, np.column_stack([table.cl, table.cd, table.cm]),
                                   extrapolate=True)
        fine = np.arange(-np.pi, np.pi + 0.5 * _FINE_STEP, _FINE_STEP)
        fine[-1] = np.pi
        cl_fine = static(fine)[:, 0]
        if np.max(np.abs(table.cl)) < _NO_LIFT:
            sep = PchipInterpolator(fine, np.column_stack([np.zeros_like(fine), cl_fine]))
            return cls(name=table.name, alpha0=0.0, lift_slope=0.0, has_lift=False,
                       _static=static, _separation=sep)
        alpha0 = _zero_lift_angle(static, table)
        d = fine - alpha0
        away = np.abs(d) > np.deg2rad(0.5)
        local = float(static(alpha0, 1)[0])
        slope = _attached_slope(static, table, alpha0)
        if slope <= 0:
            raise InputError(f"airfoil {table.name}: lift curve has no positive slope near "
                             f"alpha0 = {np.rad2deg(alpha0):.3g} deg")
        ratio = np.where(away, cl_fine / (slope * np.where(away, d, 1.0)), local / slope)
        ratio = np.clip(ratio, 0.0, 1.0)
        root = np.clip(2.0 * np.sqrt(ratio) - 1.0, 0.0, 1.0)   # sqrt(f_st)
        f_st = root ** 2
        cl_fa = slope * d
        cl_fs = np.where(root > 0.0, cl_fa * (1.0 + 3.0 * root) / (4.0 * (1.0 + root)), cl_fine)
        sep = PchipInterpolator(fine, np.column_stack([f_st, cl_fs]))
        return cls(name=table.name, alpha0=alpha0, lift_slope=slope, has_lift=True,
                   _static=static, _separation=sep)

    # ------------------------------------------------------------------------------------------
    @staticmethod
    def wrap(alpha):
        """Angle wrapped to [-pi, pi) rad."""
        return (np.asarray(alpha, dtype=float) + np.pi) % (2.0 * np.pi) - np.pi

    def static(self, alpha) -> tuple:
        """``(cl, cd, cm)`` of the static polar at ``alpha`` (rad, any shape)."""
        v = self._static(self.wrap(alpha))
        return v[..., 0], v[..., 1], v[..., 2]

    def separation(self, alpha) -> tuple:
        """``(f_st, cl_fa, cl_fs)`` of the Oye decomposition at ``alpha`` (rad)."""
        a = self.wrap(alpha)
        v = self._separation(a)
        f_st = np.clip(v[..., 0], 0.0, 1.0)
        cl_fa = self.lift_slope * (a - self.alpha0)
        return f_st, cl_fa, v[..., 1]

    def coefficients(self, alpha) -> PolarCoefficients:
        cl, cd, cm = self.static(alpha)
        f_st, cl_fa, cl_fs = self.separation(alpha)
        return PolarCoefficients(cl=cl, cd=cd, cm=cm, cl_attached=cl_fa, cl_separated=cl_fs,
                                 f_static=f_st)

    def lift(self, alpha, f=None) -> np.ndarray:
        """C_L at ``alpha`` (rad) for separation state ``f`` (None: quasi-steady, f = f_st)."""
        cl, _, _ = self.static(alpha)
        if f is None or not self.has_lift:
            return cl
        f_st, cl_fa, cl_fs = self.separation(alpha)
        return cl + (cl_fa - cl_fs) * (np.asarray(f, dtype=float) - f_st)

    @staticmethod
    def separation_rate(f, f_static, relative_speed, chord, tau_f: float = DEFAULT_TAU_F):
        """df/dt = 2 W / (tau_f c) (f_st - f), 1/s (MODELS.md section 3)."""
        check_positive("tau_f", tau_f)
        return 2.0 * np.asarray(relative_speed) / (tau_f * np.asarray(chord)) * (
            np.asarray(f_static) - np.asarray(f))


def _attached_slope(static: PchipInterpolator, table: AirfoilTable, alpha0: float) -> float:
    """C_L,alpha (1/rad): the file's ``C_nalpha`` when given, else the least-squares slope of the
    static C_L over alpha0 - 2 deg .. alpha0 + 6 deg (the attached-flow range)."""
    if table.unsteady is not None and table.unsteady.c_nalpha > 0:
        return float(table.unsteady.c_nalpha)
    a = alpha0 + np.deg2rad(np.linspace(-2.0, 6.0, 33))
    cl = static(a)[:, 0]
    return float(np.sum(cl * (a - alpha0)) / np.sum((a - alpha0) ** 2))


def _zero_lift_angle(static: PchipInterpolator, table: AirfoilTable) -> float:
    """Root of C_L with positive slope nearest the file's alpha0 (or 0) within +-20 deg."""
    guess = np.deg2rad(table.unsteady.alpha0_deg) if table.unsteady is not None else 0.0
    grid = np.deg2rad(np.arange(-20.0, 20.0 + 1e-9, 0.25))
    cl = static(grid)[:, 0]
    cands = [k for k in range(grid.size - 1) if cl[k] <= 0.0 < cl[k + 1]]
    if not cands:
        raise InputError(f"airfoil {table.name}: no zero-lift angle with positive lift slope "
                         "in [-20, 20] deg")
    k = min(cands, key=lambda j: abs(grid[j] - guess))
    if cl[k] == 0.0:
        return float(grid[k])
    return float(brentq(lambda a: static(a)[0], grid[k], grid[k + 1], xtol=1e-12))
