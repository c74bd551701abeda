"""Coleman (multi-blade coordinate) eigenanalysis.

METHODS.md: ``A_B = T^-1 A T - Omega T^-1 dT/dpsi`` is time-invariant only for an isotropic rotor.
It is evaluated at many azimuths; if it varies by more than round-off the result is computed from
the azimuth average of ``A_B`` and flagged ``exact=False`` (an approximation), never reported
silently as exact.
"""
from __future__ import annotations

import numpy as np
import scipy.linalg

from engine.core.coleman import ColemanTransform, isotropy_check
from engine.modal.diagnostics import ColemanDiagnostics
from engine.modal.results import ModalResult, first_order_mask, make_result, participation_factors
from engine.core.system import PeriodicSystem

__all__ = ["coleman_analysis"]


def coleman_analysis(system: PeriodicSystem, n_shape_samples: int = 64) -> ModalResult:
    """Eigenanalysis of the Coleman-transformed system.

    Eigenvalues of ``A_B`` (its azimuth average for an anisotropic system) are the modal exponents;
    the eigenvector is the constant multi-blade mode shape z, and the physical periodic shape is
    u(psi) = T(psi) z.
    """
    iso = isotropy_check(system)
    has_first_order = first_order_mask(system).any()
    if has_first_order:
        lam, left, vec = scipy.linalg.eig(iso.mean, left=True)
        part = participation_factors(vec, left)
    else:
        lam, vec = scipy.linalg.eig(iso.mean)
        part = None
    psi = 2 * np.pi * np.arange(n_shape_samples) / n_shape_samples
    t = ColemanTransform(system).matrix(psi)  # (P, N, N)
    u = np.einsum("pij,jk->kpi", t, vec)  # (K, P, N)
    z = np.broadcast_to(vec.T[:, None, :], u.shape)
    msg = "" if iso.isotropic else (
        f"anisotropic system: A_B varies by {iso.variation:.3g} (relative) over azimuth; the Coleman "
        "result is the azimuth-averaged approximation")
    return make_result(system, "coleman", lam, u, multiblade_samples=z, exact=iso.isotropic,
                       message=msg, isotropy=iso, participation=part, diagnostics=ColemanDiagnostics())
