"""Coleman post-processing (CPP) of measured or simulated blade signals.

METHODS.md, "Partial Floquet analysis": the B blade signals ``u_j(t)`` of one blade coordinate are
transformed to multi-blade coordinates with the Coleman matrix of :mod:`engine.core.coleman`,

.. math:: u_j = a_0 + \\sum_{n=1}^{B_t} (a_n \\cos n\\psi_j + b_n \\sin n\\psi_j), \\qquad
          \\text{for } B = 3:\\; a_0 = \\tfrac13 \\sum_j u_j,\\;
          a_1 = \\tfrac23 \\sum_j \\cos\\psi_j\\, u_j,\\; b_1 = \\tfrac23 \\sum_j \\sin\\psi_j\\, u_j,

with ``psi_j = psi + 2 pi (j-1)/B`` from the recorded blade-1 azimuth. For an isotropic rotor the
transformed signals are the free response of a time-invariant system, so the partial Floquet
analysis may sample every step and needs far shorter records.
"""
from __future__ import annotations

import numpy as np

from engine.core.coleman import multiblade_component_names, multiblade_inverse
from engine.core.validation import require
from engine.sysid.signals import SignalRecord

__all__ = ["coleman_post_process"]


def coleman_post_process(record: SignalRecord) -> SignalRecord:
    """Replace the blade signals of ``record`` by their multi-blade components.

    The result's signals are ``a0, a1, b1, ...`` (:func:`engine.core.coleman.multiblade_component_names`)
    followed by the inertial signals in their original order; it has no blade signals any more
    (``blade_names`` None), so it is analysed as observed in the inertial frame.

    Raises
    ------
    InputError
        If the record has no blade signals.
    """
    require(record.blade_names is not None and len(record.blade_names) >= 1,
            "Coleman post-processing needs blade signals (one per blade); the record has none")
    n_blades = len(record.blade_names)
    blades = np.array([record.signal(n) for n in record.blade_names])           # (B, N)
    binv = multiblade_inverse(record.psi, n_blades)                             # (N, B, B): a = B^-1 u
    multiblade = np.einsum("nab,bn->an", binv, blades)                          # (B, N)
    inertial = record.inertial_names
    values = np.vstack([multiblade] + [record.signal(n)[None, :] for n in inertial])
    names = tuple(multiblade_component_names(n_blades)) + inertial
    return SignalRecord(record.time, record.psi, values, names, record.rotor_speed, None, record.blade_coordinate)
