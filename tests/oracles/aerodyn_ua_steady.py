"""Steady state of AeroDyn 15's Beddoes-Leishman unsteady-airfoil model (UAMod = 3, Minnema/Pierce,
FLookup = True) at a constant angle of attack, for comparisons with OpenFAST runs that have
AFAeroMod = 2. Numpy only; the airfoil table (alpha, C_l, C_d) and its unsteady coefficients
(alpha0, C_nalpha, Cd0) are inputs.

Sources (OpenFAST repository, ``modules/aerodyn/src/UnsteadyAero.f90``): at constant alpha and
relative speed the rates and the shed-wake deficiencies vanish (``ComputeKelvinChain``: K_alpha = q
= 0, X1 = X2 = 0, D_p = D_f = 0, the vortex lift C_V constant so C_n^v decays to 0), so with
``C_nalpha_circ = C_nalpha / sqrt(1 - M^2)`` (M = U / speed of sound, 335 m/s by default) and
``d = alpha - alpha0``:

- ``Get_f_from_Lookup``: the static C_n = C_l cos(alpha) + (C_d - Cd0) sin(alpha),
  r = max(C_n / (C_nalpha_circ d), 0), f = min((2 sqrt(r) - 1)^2, 1), and the fully separated
  ``cn_fs = (C_n - C_nalpha_circ d f) / (1 - f)`` (0 where f = 1);
- ``C_n = C_nalpha_circ d f + cn_fs (1 - f)``: the static C_n wherever f < 1, but the attached line
  C_nalpha_circ d where f = 1, i.e. wherever the table's C_n exceeds the line (r >= 1) or has the
  other sign (r < 0, between the table's zero lift and the file's alpha0);
- ``Get_f_c_from_Lookup``: the static C_c = C_l sin(alpha) - (C_d - Cd0) cos(alpha),
  ``f_c = min((C_c / (C_nalpha_circ d tan(alpha)) + 0.2)^2, 1.44)`` and, in ``UA_CalcOutput``,
  ``C_c = C_nalpha_circ d tan(alpha) (sqrt(f_c) - 0.2)`` (eta_e = 1 with FLookup);
- ``C_l = C_n cos(alpha) + C_c sin(alpha)``, ``C_d = C_n sin(alpha) - C_c cos(alpha) + Cd0``.

Where neither limit is reached this is the static polar exactly. It is not for the NREL 5-MW's
DU21 and DU25 airfoils, whose C_nalpha (6.20 and 6.45 1/rad) is below their tables' slope: there
the steady C_l is up to 0.1 lower than the table's at the angles of attack of operation, the
inconsistency reported at github.com/OpenFAST/r-test/issues/20 (the mean lift of DU25 changed by UA).
"""
from __future__ import annotations

import numpy as np

__all__ = ["SPEED_OF_SOUND", "ua_steady_coefficients"]

#: AeroDyn's default SpdSound, m/s
SPEED_OF_SOUND = 335.0

_GONZALEZ = 0.2


def ua_steady_coefficients(alpha_deg, relative_speed, table_alpha_deg, table_cl, table_cd, *,
                           alpha0_deg: float, c_nalpha: float, cd0: float,
                           speed_of_sound: float = SPEED_OF_SOUND):
    """Steady (C_l, C_d) of UAMod 3 with FLookup at ``alpha_deg`` (any shape) and relative speed
    (m/s, same shape), the table interpolated linearly (module docstring)."""
    ad = np.asarray(alpha_deg, dtype=float)
    a = np.radians(ad)
    cl = np.interp(ad, table_alpha_deg, table_cl)
    cd = np.interp(ad, table_alpha_deg, table_cd)
    mach = np.asarray(relative_speed, dtype=float) / speed_of_sound
    cna = c_nalpha / np.sqrt(1.0 - mach ** 2)
    d = a - np.radians(alpha0_deg)
    cn = cl * np.cos(a) + (cd - cd0) * np.sin(a)
    cc = cl * np.sin(a) - (cd - cd0) * np.cos(a)
    line = cna * d
    safe = np.where(line == 0.0, 1.0, line)
    r = np.where(line == 0.0, 0.0, np.maximum(cn / safe, 0.0))
    f = np.minimum((2.0 * np.sqrt(r) - 1.0) ** 2, 1.0)
    cn_ua = np.where(f < 1.0, cn, line)
    den = line * np.tan(a)
    safe_den = np.where(den == 0.0, 1.0, den)
    fc = np.where(den == 0.0, (1.0 + _GONZALEZ) ** 2,
                  np.minimum((cc / safe_den + _GONZALEZ) ** 2, (1.0 + _GONZALEZ) ** 2))
    cc_ua = den * (np.sqrt(fc) - _GONZALEZ)
    return (cn_ua * np.cos(a) + cc_ua * np.sin(a),
            cn_ua * np.sin(a) - cc_ua * np.cos(a) + cd0)
