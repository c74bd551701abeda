"""Fixed-step Magnus propagators (orders 4 and 6) for x' = A(t) x over one rotor period.

Fourth order, two Gauss nodes (Iserles & Norsett 1999; Blanes, Casas, Oteo, Ros, Phys. Rep. 470
(2009), eq. (4.41)): with ``t_{1,2} = t_n + h (1/2 -/+ sqrt(3)/6)`` and ``A_i = A(t_i)``

.. math:: \\Omega_n = \\frac{h}{2}(A_1 + A_2) - \\frac{\\sqrt{3} h^2}{12} [A_1, A_2].

Sixth order, three Gauss nodes ``t_n + h (1/2 - sqrt(15)/10, 1/2, 1/2 + sqrt(15)/10)``
(Blanes, Casas, Ros, BIT 40 (2000); Phys. Rep. 470, eq. (4.49)):

.. math:: \\alpha_1 = h A_2,\\; \\alpha_2 = \\tfrac{\\sqrt{15} h}{3}(A_3 - A_1),\\;
          \\alpha_3 = \\tfrac{10 h}{3}(A_3 - 2 A_2 + A_1),\\;
          C_1 = [\\alpha_1, \\alpha_2],\\; C_2 = -\\tfrac{1}{60}[\\alpha_1, 2\\alpha_3 + C_1],

.. math:: \\Omega_n = \\alpha_1 + \\tfrac{1}{12}\\alpha_3
          + \\tfrac{1}{240}[-20\\alpha_1 - \\alpha_3 + C_1, \\alpha_2 + C_2].

Then ``x_{n+1} = exp(Omega_n) x_n``; both are exact for constant A, with global errors O(h^4)
and O(h^6) (tests/methods/test_methods_agree.py measures the orders). The period is divided into
``2^n`` equal steps so that the stored shapes give an exact FFT of the periodic mode shapes. The
step matrices are exponentiated in one vectorised call (:func:`batched_expm`); for large
systems :meth:`Propagator.apply` applies them to vectors with ``expm_multiply`` instead.
"""
from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property

import numpy as np
import scipy.linalg
from scipy.sparse.linalg import expm_multiply

from engine.core.limits import check_memory
from engine.core.linalg import stacked_inv
from engine.core.system import PeriodicSystem
from engine.core.validation import InputError, require

__all__ = ["batched_expm", "magnus_exponents", "DEFAULT_ORDER", "step_count", "shape_sample_count", "spectral_radius",
           "Propagator", "MAX_STEPS"]

_GAUSS = np.sqrt(3.0) / 6.0
_GAUSS3 = np.sqrt(15.0) / 10.0
#: default propagator order (6: about four times fewer steps than 4 for the same accuracy)
DEFAULT_ORDER = 6
#: step-rule constant per order: (h rho)^order (Omega/rho)^2 <= accuracy (see step_count)
_ACCURACY = {4: 1e-7, 6: 1e-6}
#: hard limit on the number of steps per period (memory of the batched propagators)
MAX_STEPS = 2 ** 17
#: steps per block of the batched Magnus exponents and step exponentials (memory locality)
BLOCK_STEPS = 64


# Pade coefficients b_k and 1-norm bounds theta_m of Higham (2005), "The scaling and squaring
# method for the matrix exponential revisited", SIAM J. Matrix Anal. Appl. 26, Table 2.3
_PADE = {
    3: (1.495585217958292e-2, (120.0, 60.0, 12.0, 1.0)),
    5: (2.539398330063230e-1, (30240.0, 15120.0, 3360.0, 420.0, 30.0, 1.0)),
    7: (9.504178996162932e-1, (17297280.0, 8648640.0, 1995840.0, 277200.0, 25200.0, 1512.0, 56.0, 1.0)),
}


def batched_expm(x: np.ndarray) -> np.ndarray:
    """Matrix exponential of a stack of matrices (..., N, N): Pade approximant with scaling and
    squaring (Higham 2005, degrees 3, 5, 7), after one diagonal balancing of the whole stack.

    scipy.linalg.expm accepts stacks but loops over them in Python (about 85 us per 10 x 10
    matrix here), which dominated the Floquet analysis; this is the same algorithm vectorised over
    the stack with one degree and scaling for the whole stack, chosen from the largest 1-norm.
    Balancing: with a diagonal D of powers of two (``scipy.linalg.matrix_balance`` of the
    elementwise largest |x| over the stack), ``exp(x) = D exp(D^-1 x D) D^-1`` exactly; states of
    very different units (the turbine's metres, radians and separation states: 1-norms of its
    Magnus exponents about 700, balanced about 6) then need a few squarings instead of ten, and
    the result is as accurate. The denominator is inverted per matrix by LAPACK
    (:func:`engine.core.linalg.stacked_inv`). Checked against scipy.linalg.expm in
    tests/core/test_propagator.py.
    """
    x = np.asarray(x)
    if not x.size:
        return x.copy()
    scale = _balancing(x)
    if scale is not None:
        x = x * (1.0 / scale)[:, None] * scale[None, :]
    norm = float(np.max(np.sum(np.abs(x), axis=-2)))
    s = 0
    for m in (3, 5, 7):
        if norm <= _PADE[m][0]:
            break
    else:
        m = 7
        s = int(np.ceil(np.log2(norm / _PADE[7][0])))
        x = x / (2.0 ** s)
    b = _PADE[m][1]
    eye = np.broadcast_to(np.eye(x.shape[-1]), x.shape)
    x2 = x @ x
    powers = [eye, x2]
    for _ in range((m - 1) // 2 - 1):
        powers.append(powers[-1] @ x2)
    u = x @ sum(b[2 * k + 1] * powers[k] for k in range(len(powers)))
    v = sum(b[2 * k] * powers[k] for k in range(len(powers)))
    e = stacked_inv(v - u) @ (v + u)   # the Pade denominator is well conditioned at these norms
    for _ in range(s):
        e = e @ e
    if scale is not None:
        e = e * scale[:, None] * (1.0 / scale)[None, :]
    return e


def _balancing(x: np.ndarray):
    """Diagonal of the balancing similarity of a stack (powers of two, (N,)), or None when it
    would not reduce the largest 1-norm by at least a factor 2."""
    if x.shape[-1] < 2:
        return None
    mag = np.abs(x).reshape(-1, *x.shape[-2:]).max(axis=0)
    if not np.all(np.isfinite(mag)):
        return None
    _, (scale, _) = scipy.linalg.matrix_balance(mag, permute=False, separate=True)
    balanced = mag * (1.0 / scale)[:, None] * scale[None, :]
    if 2.0 * np.max(balanced.sum(axis=0)) > np.max(mag.sum(axis=0)):
        return None
    return scale


def _commutator(a, b):
    return a @ b - b @ a


def magnus_exponents(system: PeriodicSystem, n_steps: int, order: int = DEFAULT_ORDER) -> np.ndarray:
    """Magnus exponents Omega_n (dimensionless) of the ``n_steps`` steps of one period, (n, N, N).

    Computed in blocks of :data:`BLOCK_STEPS` steps (the same numbers as all at once): the
    temporaries of a block of the turbine's 70 x 70 matrices stay within a few MB, where one
    stack of 768 state matrices (256 steps) would be 30 MB and every temporary a fresh mapping
    of memory (1.2 to 1.6 times slower at 256 to 1024 steps)."""
    require(order in (4, 6), f"Magnus order must be 4 or 6, got {order!r}")
    om = system.rotor_speed
    require(om > 0, f"rotor_speed must be > 0 rad/s for a periodic (Floquet) analysis, got {om!r}")
    period = 2 * np.pi / om
    h = period / n_steps
    n = system.n_states
    out = None
    for start in range(0, n_steps, BLOCK_STEPS):
        t0 = h * np.arange(start, min(n_steps, start + BLOCK_STEPS))
        block = _magnus_block(system, t0, h, order)
        if start == 0 and t0.size == n_steps:
            return block
        if out is None:
            out = np.empty((n_steps, n, n), dtype=block.dtype)
        out[start:start + t0.size] = block
    return out


def _magnus_block(system: PeriodicSystem, t0: np.ndarray, h: float, order: int) -> np.ndarray:
    """Magnus exponents of the steps starting at times ``t0`` (s), step ``h`` (module docstring)."""
    if order == 4:
        a1 = system.state_matrix_at_time(t0 + h * (0.5 - _GAUSS))
        a2 = system.state_matrix_at_time(t0 + h * (0.5 + _GAUSS))
        return 0.5 * h * (a1 + a2) - (np.sqrt(3.0) / 12.0) * h * h * _commutator(a1, a2)
    nodes = np.concatenate([t0 + h * (0.5 - _GAUSS3), t0 + 0.5 * h, t0 + h * (0.5 + _GAUSS3)])
    a1, a2, a3 = np.split(system.state_matrix_at_time(nodes), 3)
    al1 = h * a2
    al2 = (np.sqrt(15.0) * h / 3.0) * (a3 - a1)
    al3 = (10.0 * h / 3.0) * (a3 - 2.0 * a2 + a1)
    c1 = _commutator(al1, al2)
    c2 = -_commutator(al1, 2.0 * al3 + c1) / 60.0
    return al1 + al3 / 12.0 + _commutator(-20.0 * al1 - al3 + c1, al2 + c2) / 240.0


def spectral_radius(system: PeriodicSystem, n_azimuths: int = 16) -> float:
    """max over azimuth of the largest |eigenvalue| of A(psi), 1/s: the fastest dynamics."""
    def compute():
        psi = 2 * np.pi * np.arange(n_azimuths) / n_azimuths
        return float(np.max(np.abs(np.linalg.eigvals(system.state_matrix(psi)))))

    return system.cached(f"spectral_radius/{n_azimuths}", compute)


def step_count(system: PeriodicSystem, accuracy: float | None = None, minimum: int = 64,
               order: int = DEFAULT_ORDER) -> int:
    """Number of steps per period, a power of two, chosen from the system's fastest dynamics.

    The Magnus error of the exponents scales with ``(h rho)^order`` times the squared relative
    rate of change of A, ``(Omega/rho)^2`` (it vanishes for constant A), rho being the spectral
    radius of A. We require ``(h rho)^order (Omega/rho)^2 <= accuracy``. The default accuracy per
    order was calibrated on the flapwise model (isotropic and with stiffness factors 1.2/0.9/0.9,
    0.05..6 rad/s) and the edgewise model so that frequencies and damping ratios are within about
    1e-9 (relative) of the converged values.
    """
    om = system.rotor_speed
    require(om > 0, f"rotor_speed must be > 0 rad/s for a periodic (Floquet) analysis, got {om!r}")
    accuracy = _ACCURACY[order] if accuracy is None else accuracy
    rho = max(spectral_radius(system), om)
    period = 2 * np.pi / om
    h_max = min((accuracy * (rho / om) ** 2) ** (1.0 / order), 0.5) / rho
    n = max(minimum, int(2 ** np.ceil(np.log2(period / h_max))))
    if n > MAX_STEPS:
        raise InputError(f"rotor speed {om:g} rad/s is too low for a Floquet analysis of this system: "
                         f"it would need {n} steps per period (limit {MAX_STEPS})")
    return n


def shape_sample_count(system: PeriodicSystem, n_steps: int, minimum: int = 256) -> int:
    """Azimuth samples for the periodic mode shapes: enough to resolve harmonics up to twice the
    fastest dynamics, ``|j| <= 2 rho / Omega`` (no aliasing of the identified harmonic), at most
    ``n_steps``."""
    rho = max(spectral_radius(system), system.rotor_speed)
    need = int(2 ** np.ceil(np.log2(max(4 * rho / system.rotor_speed, minimum))))
    return min(n_steps, need)


@dataclass(frozen=True)
class Propagator:
    """The discrete one-period propagator of a system with ``n_steps`` Magnus steps of ``order``."""

    system: PeriodicSystem
    n_steps: int
    order: int = DEFAULT_ORDER

    def __post_init__(self):
        require(isinstance(self.n_steps, (int, np.integer)) and self.n_steps >= 2
                and (self.n_steps & (self.n_steps - 1)) == 0,
                f"n_steps must be a power of two >= 2, got {self.n_steps!r}")
        require(self.n_steps <= MAX_STEPS, f"n_steps must be <= {MAX_STEPS} (steps per period), got {self.n_steps}")
        require(self.order in (4, 6), f"Magnus order must be 4 or 6, got {self.order!r}")
        n = self.system.n_states
        # the batched Magnus exponents and step matrices: about a dozen (n_steps, N, N) arrays
        check_memory(f"{self.n_steps} Magnus steps of a {n}-state system", 12.0 * self.n_steps * n * n * 8,
                     "use fewer steps (n_steps)")

    @property
    def step_size(self) -> float:
        return 2 * np.pi / self.system.rotor_speed / self.n_steps

    @cached_property
    def _exponents(self) -> np.ndarray:
        return magnus_exponents(self.system, self.n_steps, self.order)

    def exponents(self) -> np.ndarray:
        """The Magnus exponents of all steps (computed once per propagator)."""
        return self._exponents

    def step_matrices(self, fraction: float = 1.0) -> np.ndarray:
        """exp(fraction Omega_n) for every step, (n, N, N): vectorised exponentials of blocks of
        :data:`BLOCK_STEPS` steps (each block with its own scaling); ``fraction`` 1 (default):
        the step matrices."""
        x = self.exponents()
        if fraction != 1.0:
            x = fraction * x
        if x.shape[0] <= BLOCK_STEPS:
            return batched_expm(x)
        return np.concatenate([batched_expm(x[i:i + BLOCK_STEPS]) for i in range(0, x.shape[0], BLOCK_STEPS)])

    def fundamental_solution(self, n_samples: int | None = None):
        """Fundamental matrix phi(t_m) (phi(0) = I) at ``n_samples`` equally spaced times of the
        period and the monodromy phi(T).

        ``n_samples`` (default: all steps) divides n_steps, or is n_steps times a power of two k:
        then the samples inside step n are ``exp((j/k) Omega_n) phi(t_n)``, j < k (exact at the
        steps' ends, the monodromy is the same product of the step matrices; in between, of first
        order in the variation of A over the step: for mode shapes of fast dynamics at a slow
        rotor, whose harmonics need more samples than the integration needs steps).

        Returns ``(phi_samples (S, N, N), monodromy (N, N))``.
        """
        n_samples = n_samples or self.n_steps
        if n_samples > self.n_steps:
            sub = n_samples // self.n_steps
            require(sub * self.n_steps == n_samples and (sub & (sub - 1)) == 0,
                    f"n_samples must divide n_steps ({self.n_steps}) or be a power-of-two multiple of it, "
                    f"got {n_samples}")
            e = np.repeat(self.step_matrices(1.0 / sub), sub, axis=0)
            stride = 1
        else:
            require(self.n_steps % n_samples == 0, "n_samples must divide n_steps")
            e = self.step_matrices()
            stride = self.n_steps // n_samples
        n = e.shape[-1]
        # products of the `stride` steps between samples by pairwise (tree) reduction, vectorised
        # over the blocks: log2(stride) batched products instead of n_steps sequential ones
        blocks = e.reshape(n_samples, stride, n, n)
        while blocks.shape[1] > 1:
            blocks = blocks[:, 1::2] @ blocks[:, 0::2]  # later step on the left
        blocks = blocks[:, 0]
        phi = np.eye(n)
        out = np.empty((n_samples, n, n))
        for m in range(n_samples):
            out[m] = phi
            phi = blocks[m] @ phi
        return out, phi

    def apply(self, x0: np.ndarray, n_samples: int = 0, step_matrices=None):
        """Propagate vector(s) ``x0`` (N,) or (N, k) over one period.

        Uses the precomputed step matrices if given, otherwise ``expm_multiply`` of each Magnus
        exponent (no N x N exponential is formed: the large-system path). Returns ``(x(T),
        samples)`` where samples (S, N[, k]) are the states at ``n_samples`` equally spaced times.
        """
        exps = None if step_matrices is not None else self.exponents()
        x = np.array(x0, dtype=complex if np.iscomplexobj(x0) else float)
        samples = []
        stride = self.n_steps // n_samples if n_samples else 0
        for m in range(self.n_steps):
            if stride and m % stride == 0:
                samples.append(x.copy())
            x = step_matrices[m] @ x if step_matrices is not None else expm_multiply(exps[m], x)
        return x, (np.array(samples) if samples else None)
