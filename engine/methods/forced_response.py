"""Forced response of a periodic system to a harmonic input (harmonic transfer function).

METHODS.md, "Forced response of a periodic system". For ``x' = A(t) x + b(t) e^{i w t}`` the
steady response is ``x(t) = sum_j X_j e^{i (w + j Omega) t}``: one input frequency produces outputs
at ``w + j Omega`` for all j. The system is expanded in multi-blade coordinates ``x = T(psi) z``
(engine.core.coleman; exactly time-invariant for an isotropic rotor), ``z' = A_B z + b_B e^{iwt}``
with ``b_B = T^-1 b``. Inserting the series gives, with the Hill hypermatrix ``A_hat`` (blocks
``A_{B,r-c} - i r Omega I``, engine.methods.hill) and the Fourier coefficients ``beta_r`` of b_B,

.. math:: (i w I - \\hat A) \\hat Z = \\hat\\beta .

Only the harmonics r = 0 mod g couple, g the gcd of the orders of the non-zero Fourier blocks of
A_B (:func:`engine.methods.hill.harmonic_step`; g = 0 time-invariant, g = 3 a three-bladed rotor in
shear or gravity, g = 1 an anisotropic rotor), so the hypermatrix splits into classes r = rho mod g,
and the class rho is the class 0 shifted, ``A_hat_rho = A_hat_0 - i rho Omega I`` (same
eigenvectors). The class-0 hypermatrix is diagonalised once, ``A_hat_0 = V diag(lambda) V^-1``
(eigenvalues: the characteristic exponents shifted by multiples of i Omega; eigenvectors: the
Fourier series of the periodic mode shapes), and every input harmonic class rho becomes a sum of
poles ``p = lambda - i rho Omega`` with residues, so the response at any excitation frequency is the
pole-residue sum

.. math:: X_{o,j}(w) = \\sum_q \\frac{R_{q,o,j}}{i w - p_q},
          \\qquad R_{q,o,j} = \\sum_h \\sum_m [\\rho + r_m + h = j]\\; C_{o,h} V_{m,l}\\, (V^{-1}\\hat\\beta_\\rho)_l

(output o with Fourier coefficients ``C_{o,h}`` of its row of T(psi): an inertial or multi-blade
coordinate has h = 0 only, a blade coordinate h = +/-1, ...): a sweep over thousands of excitation
frequencies costs one matrix product, no per-frequency solve. Peaks appear at the modal frequencies
and, for an anisotropic rotor, at side bands ``omega_k +/- n Omega``: pole q resonates at
``w = Im p_q``; it is a copy of the mode with exponent ``mu_q`` (the copy whose eigenvector is centred
at r = 0, as Hill's method identifies modes) shifted by ``n_q Omega``, ``Im p_q = Im mu_q + n_q Omega``.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Callable, Mapping, Optional, Sequence

import numpy as np
import scipy.linalg

from engine.core.coleman import ColemanTransform, coleman_state_matrix
from engine.core.fourier import harmonic_coefficients
from engine.core.system import PeriodicSystem
from engine.core.validation import InputError, check_finite, require
from engine.methods.hill import harmonic_orders, harmonic_step, hill_matrix

__all__ = ["ForcedResponse", "forced_response", "force_input", "HillExpansion", "hill_expansion",
           "PoleResidues", "pole_residues", "OutputSpec", "output_specs", "MAX_HARMONICS", "check_harmonics",
           "MAX_HYPERMATRIX_SIZE", "DEFAULT_HYPERMATRIX_SIZE", "expansion_size"]

#: largest harmonic truncation n accepted
MAX_HARMONICS = 40
#: largest hypermatrix (class 0) that is diagonalised: dense complex eig costs ~ 25 S^3 flops and
#: 4 S^2 complex numbers (S = 1500: ~ 1e11 flops, 10-40 s on one core, 150 MB)
MAX_HYPERMATRIX_SIZE = 1500
#: the default truncation is the largest n <= 12 whose hypermatrix stays within this size
DEFAULT_HYPERMATRIX_SIZE = 600
#: relative size below which a Fourier coefficient counts as zero
_DROP = 1e-13


@dataclass(frozen=True)
class ForcedResponse:
    """Harmonic response amplitudes.

    Attributes
    ----------
    excitation_frequencies : ndarray (F,)
        Input frequencies w, rad/s.
    harmonics : ndarray (J,)
        Harmonic indices j; output j is at w + j Omega.
    amplitudes : ndarray (F, J, N) complex
        X_j of every state per unit input amplitude.
    state_names : list of str
    rotor_speed : float
        Omega, rad/s.
    """

    excitation_frequencies: np.ndarray
    harmonics: np.ndarray
    amplitudes: np.ndarray
    state_names: list
    rotor_speed: float

    def response_frequencies(self) -> np.ndarray:
        """w + j Omega for every (excitation, harmonic), rad/s, shape (F, J)."""
        return self.excitation_frequencies[:, None] + self.harmonics[None, :] * self.rotor_speed

    def rms(self) -> np.ndarray:
        """RMS of the real response to a unit cosine input per state, shape (F, N)
        (:func:`response_rms`)."""
        return response_rms(self.amplitudes, self.excitation_frequencies, self.rotor_speed, self.harmonics)

    def state(self, name: str) -> np.ndarray:
        """Amplitudes (F, J) of one state."""
        try:
            return self.amplitudes[:, :, self.state_names.index(name)]
        except ValueError:
            raise InputError(f"unknown state {name!r}; choose one of {', '.join(self.state_names)}") from None


def response_rms(coefficients: np.ndarray, excitation: np.ndarray, rotor_speed: float,
                 harmonics: np.ndarray) -> np.ndarray:
    """RMS over time of x(t) = Re sum_j Y_j e^{i nu_j t}, nu_j = w + j Omega (rad/s).

    Terms at distinct |nu| are orthogonal, so the mean square is sum_j |Y_j|^2 / 2. Where two
    response frequencies coincide (nu_j = -nu_k, i.e. 2w a multiple of Omega, and always for a
    parked rotor) their terms add first: Z = sum_{nu_j = nu} Y_j + sum_{nu_j = -nu} conj(Y_j)
    contributes |Z|^2 / 2, and a static term (nu_j = 0) contributes Re(sum Y_j)^2.

    ``coefficients`` has shape (F, J, ...) (excitations, harmonics, any outputs); returns (F, ...).
    """
    y = np.asarray(coefficients)
    w = np.asarray(excitation, dtype=float)
    j = np.asarray(harmonics, dtype=float)
    mean_square = 0.5 * np.sum(np.abs(y) ** 2, axis=1)
    if rotor_speed > 0:
        s = 2.0 * w / rotor_speed
        rows = np.flatnonzero(np.abs(s - np.round(s)) <= 1e-9 * np.maximum(1.0, np.abs(s)))
    else:
        rows = np.arange(len(w))
    for f in rows:  # only the excitations with coinciding response frequencies
        nu = w[f] + j * rotor_speed
        size = np.abs(nu)
        tol = 1e-9 * max(float(size.max(initial=0.0)), float(rotor_speed), np.finfo(float).tiny)
        order = np.argsort(size)
        total = 0.0
        for group in np.split(order, np.flatnonzero(np.diff(size[order]) > tol) + 1):
            if size[group[0]] <= tol:
                total = total + np.real(y[f, group].sum(axis=0)) ** 2
            else:
                z = sum(y[f, k] if nu[k] > 0 else np.conj(y[f, k]) for k in group)
                total = total + 0.5 * np.abs(z) ** 2
        mean_square[f] = total
    return np.sqrt(mean_square)


def force_input(system: PeriodicSystem, forces: Mapping[str, float]) -> Callable:
    """Input vector b(psi) of generalised forces on position coordinates of a system with a
    second-order structural part: ``b = [0; M(psi)^-1 f; 0]`` (velocity rows of the coordinates;
    extra first-order states 0), ``f`` the force per coordinate (N or N m per unit input)."""
    require(system.mck_function is not None or system.mass_function is not None,
            "a generalised-force input needs a system with a mass matrix (M, C, K or mass_function)")
    names = [c.name for c in system.coordinates]
    f = np.zeros(len(names))
    for name, value in forces.items():
        if name not in names:
            raise InputError(f"unknown coordinate {name!r} for a force; choose one of {', '.join(names)}")
        f[names.index(name)] += check_finite(f"force on {name}", value)
    index = {(s.coordinate.name, s.order): i for i, s in enumerate(system.states)}
    rows = np.array([index[(name, 1)] for name in names])
    n_states = system.n_states

    def b(psi):
        psi = np.atleast_1d(np.asarray(psi, dtype=float))
        m = system.mass_matrix(psi)
        out = np.zeros((psi.size, n_states))
        out[:, rows] = np.linalg.solve(m, np.broadcast_to(f, (psi.size, f.size))[..., None])[..., 0]
        return out

    return b


# --------------------------------------------------------------------------------------------------
def expansion_size(n_states: int, n_harmonics: int, step: int) -> int:
    """Size of the class-0 hypermatrix: (2 floor(n/g) + 1) N (N for g = 0)."""
    blocks = 1 if step == 0 else 2 * (n_harmonics // step) + 1
    return blocks * n_states


@dataclass(frozen=True)
class HillExpansion:
    """The diagonalised class-0 Hill hypermatrix of one operating point (module docstring).

    Attributes
    ----------
    rotor_speed : float
        Omega, rad/s.
    n_harmonics : int
        Truncation n: harmonic orders |r| <= n.
    step : int
        g: only orders r = 0 mod g couple (0: time-invariant, class 0 is r = 0 alone).
    orders : ndarray of int (M,)
        The class-0 orders r_m.
    eigenvalues : ndarray (K,) complex
        lambda_l, 1/s.
    eigenvectors, inverse : ndarray (M N, K), (K, M N)
        V and V^-1.
    centre_order : ndarray of int (K,)
        Order r_m of the block holding most of eigenvector l (position states): the copy of the
        mode centred at r = 0 has the exponent ``lambda_l + i r Omega``.
    coleman : bool
        True: z are multi-blade coordinates; False: the physical coordinates.
    transform : dict
        h -> Fourier coefficient T_h (N, N) of x = T(psi) z (identity at h = 0 without Coleman).
    state_names, multiblade_names : list of str
    condition : float
        Condition number of V (large: nearly defective hypermatrix, the modal sum loses accuracy).
    """

    rotor_speed: float
    n_harmonics: int
    step: int
    orders: np.ndarray
    eigenvalues: np.ndarray
    eigenvectors: np.ndarray
    inverse: np.ndarray
    centre_order: np.ndarray
    coleman: bool
    transform: dict
    state_names: list
    multiblade_names: list
    condition: float
    _samples: object = None  # (psi grid, T^-1 samples) for the input transformation

    @property
    def n_states(self) -> int:
        return len(self.state_names)

    @property
    def size(self) -> int:
        return int(self.eigenvectors.shape[0])

    def input_harmonics(self, input_vector: Callable) -> dict:
        """Fourier coefficients beta_c (N,) of b_B = T^-1 b for |c| <= n + 2 (non-zero ones only)."""
        psi, tinv = self._samples
        b = np.asarray(input_vector(psi), dtype=float)
        n = self.n_states
        require(b.shape == (psi.size, n), f"input_vector must return shape (P, {n}), got {b.shape}")
        bz = np.einsum("pij,pj->pi", tinv, b) if tinv is not None else b
        coef = harmonic_coefficients(bz, min(self.n_harmonics + 2, (psi.size - 1) // 2))
        scale = max(float(np.abs(c).max()) for c in coef.values()) or 1.0
        return {c: v for c, v in coef.items() if float(np.abs(v).max()) > _DROP * scale}


def _default_harmonics(n_states: int, step: int) -> int:
    for h in range(12, 0, -1):
        if expansion_size(n_states, h, step) <= DEFAULT_HYPERMATRIX_SIZE:
            return h
    return 1


def check_harmonics(n_harmonics: Optional[int]) -> Optional[int]:
    """The truncation ``n_harmonics`` (None: the default), checked: an integer in [0,
    :data:`MAX_HARMONICS`] (the bound of the CLI's ``--harmonics`` and of the dashboard's control)."""
    if n_harmonics is not None:
        require(isinstance(n_harmonics, (int, np.integer)) and not isinstance(n_harmonics, (bool, np.bool_))
                and 0 <= n_harmonics <= MAX_HARMONICS,
                f"harmonics must be an integer in [0, {MAX_HARMONICS}], got {n_harmonics!r}")
    return n_harmonics


def hill_expansion(system: PeriodicSystem, n_harmonics: Optional[int] = None,
                   coleman: bool = True) -> HillExpansion:
    """Diagonalise the class-0 hypermatrix of ``system`` (module docstring).

    Parameters
    ----------
    n_harmonics : int, optional
        Truncation n (0..:data:`MAX_HARMONICS`); default the largest n <= 12 whose hypermatrix has
        at most :data:`DEFAULT_HYPERMATRIX_SIZE` rows. A hypermatrix above
        :data:`MAX_HYPERMATRIX_SIZE` is refused before anything is allocated.
    coleman : bool
        Expand the multi-blade system (default; physical coordinates when the system's blade
        coordinates do not form complete multi-blade groups).
    """
    check_harmonics(n_harmonics)
    om = float(system.rotor_speed)
    n = system.n_states
    tr = ColemanTransform(system) if coleman else None
    if tr is not None:
        try:
            multiblade_names = tr.state_names
        except InputError:
            tr, multiblade_names = None, []
    else:
        multiblade_names = []
    h_probe = 12 if n_harmonics is None else int(n_harmonics)
    if om == 0:  # parked rotor: time-invariant at azimuth 0
        psi = np.zeros(1)
    else:
        psi = 2 * np.pi * np.arange(max(64, 8 * h_probe + 8)) / max(64, 8 * h_probe + 8)
    a = coleman_state_matrix(system, psi) if tr is not None else system.state_matrix(psi)
    coeffs = harmonic_coefficients(a, 2 * h_probe if om else 0)
    step = harmonic_step(coeffs) if om else 0
    if n_harmonics is None:
        n_harmonics = _default_harmonics(n, step)
        coeffs = {r: c for r, c in coeffs.items() if abs(r) <= 2 * n_harmonics}
    if om == 0:
        n_harmonics = 0
    size = expansion_size(n, n_harmonics, step)
    if size > MAX_HYPERMATRIX_SIZE:
        largest = max([h for h in range(0, MAX_HARMONICS + 1)
                       if expansion_size(n, h, step) <= MAX_HYPERMATRIX_SIZE], default=0)
        raise InputError(f"harmonics {n_harmonics} give a hypermatrix of size {size} "
                         f"({size // n} harmonic blocks x {n} states), above the limit "
                         f"{MAX_HYPERMATRIX_SIZE}; use at most {largest} harmonics for this system")
    if step == 0:
        orders = np.zeros(1, dtype=int)
        hm = coeffs[0].astype(complex)
    else:
        orders = harmonic_orders(n_harmonics, step)
        hm = hill_matrix(coeffs, n_harmonics, om, step)
    lam, vec = scipy.linalg.eig(hm)
    inv = np.linalg.inv(vec)
    weights = np.zeros(n)
    weights[system.position_indices] = 1.0
    if not weights.any():
        weights[:] = 1.0
    energy = (np.abs(vec.T.reshape(-1, orders.size, n)) ** 2 * weights).sum(axis=2)  # (K, M)
    centre = orders[np.argmax(energy, axis=1)]
    if tr is not None:
        t_samples = tr.matrix(psi)
        transform = {h: c for h, c in harmonic_coefficients(t_samples, min(system.n_blades, (psi.size - 1) // 2)
                                                            if om else 0).items()
                     if float(np.abs(c).max()) > _DROP}
        tinv = tr.inverse(psi)
    else:
        transform, tinv = {0: np.eye(n)}, None
    return HillExpansion(rotor_speed=om, n_harmonics=int(n_harmonics), step=int(step), orders=orders,
                         eigenvalues=lam, eigenvectors=vec, inverse=inv, centre_order=centre.astype(int),
                         coleman=tr is not None, transform=transform, state_names=list(system.state_names),
                         multiblade_names=list(multiblade_names), condition=float(np.linalg.cond(vec)),
                         _samples=(psi, tinv))


# --------------------------------------------------------------------------------------------------
@dataclass(frozen=True)
class OutputSpec:
    """One output: its name and the Fourier coefficients (h -> row (N,)) of its functional of z."""

    name: str
    rows: dict


def output_specs(expansion: HillExpansion, names: Sequence[str]) -> list:
    """OutputSpecs of state names (physical ``theta_1``, ``tilt``, velocities ``tilt_dot``) or
    multi-blade state names (``flap:a1``); unknown names raise InputError listing the valid ones."""
    phys = expansion.state_names
    mb = [m for m in expansion.multiblade_names if m not in phys] if expansion.coleman else []
    out = []
    n = expansion.n_states
    for name in names:
        if name in phys:
            i = phys.index(name)
            rows = {h: t[i] for h, t in expansion.transform.items() if np.abs(t[i]).max() > _DROP}
        elif name in mb:
            rows = {0: np.eye(n)[expansion.multiblade_names.index(name)]}
        else:
            raise InputError(f"unknown output coordinate {name!r}; choose one of {', '.join(phys + mb)}")
        out.append(OutputSpec(name=name, rows=rows))
    return out


@dataclass(frozen=True)
class PoleResidues:
    """The harmonic transfer function of one input to a set of outputs in pole-residue form.

    ``X[f, o, j] = sum_q residues[q, o, j] / (i w_f - poles[q])`` (module docstring).

    Attributes
    ----------
    poles : ndarray (Q,) complex
        p_q, 1/s; pole q resonates at the excitation frequency Im p_q (rad/s).
    residues : ndarray (Q, O, J) complex
    harmonics : ndarray of int (J,)
    exponents : ndarray (Q,) complex
        mu_q: the exponent of the copy centred at r = 0 of the mode the pole belongs to, 1/s.
    shifts : ndarray of int (Q,)
        n_q with Im p_q = Im mu_q + n_q Omega.
    output_names : list of str
    rotor_speed : float
    """

    poles: np.ndarray
    residues: np.ndarray
    harmonics: np.ndarray
    exponents: np.ndarray
    shifts: np.ndarray
    output_names: list
    rotor_speed: float

    def evaluate(self, w, chunk_elements: int = 4_000_000) -> np.ndarray:
        """X (F, O, J) at excitation frequencies w (rad/s), in chunks of at most ``chunk_elements``
        entries of the (F, Q) pole matrix."""
        w = np.atleast_1d(np.asarray(w, dtype=float))
        q, o, j = self.residues.shape
        flat = self.residues.reshape(q, o * j)
        out = np.empty((w.size, o * j), dtype=complex)
        step = max(1, chunk_elements // max(q, 1))
        for s in range(0, w.size, step):
            d = 1.0 / (1j * w[s:s + step, None] - self.poles[None, :])
            out[s:s + step] = d @ flat
        return out.reshape(w.size, o, j)

    def contributions(self, w: float, output: int) -> np.ndarray:
        """|term of pole q|^2 summed over the harmonics of output ``output`` at w (rad/s), (Q,)."""
        d = 1.0 / (1j * float(w) - self.poles)
        return (np.abs(self.residues[:, output, :] * d[:, None]) ** 2).sum(axis=1)


def pole_residues(expansion: HillExpansion, input_vector: Callable, outputs: Sequence[OutputSpec],
                  output_harmonics: Optional[int] = None) -> PoleResidues:
    """Pole-residue form of the response of ``outputs`` to ``b(psi) e^{i w t}`` (module docstring),
    harmonics |j| <= ``output_harmonics`` (default the expansion's n)."""
    ex = expansion
    jmax = ex.n_harmonics if output_harmonics is None else int(output_harmonics)
    require(0 <= jmax <= MAX_HARMONICS, f"output harmonics must be in [0, {MAX_HARMONICS}], got {jmax}")
    harmonics = np.arange(-jmax, jmax + 1)
    n = ex.n_states
    beta = ex.input_harmonics(input_vector)
    g = ex.step
    # input classes: rho -> stacked input over the class orders rho + r_m
    classes = {}
    for c, v in beta.items():
        if g == 0:
            rho = c
        else:
            rho = c % g
            if rho > g // 2:
                rho -= g
        m = np.flatnonzero(ex.orders == c - rho)
        if m.size == 0:
            continue  # beyond the truncation
        stacked = classes.setdefault(rho, np.zeros(ex.size, dtype=complex))
        stacked[m[0] * n:(m[0] + 1) * n] += v
    vec = ex.eigenvectors.reshape(ex.orders.size, n, -1)  # (M, N, K)
    poles, residues, exponents, shifts = [], [], [], []
    for rho, b_hat in sorted(classes.items()):
        modal = ex.inverse @ b_hat  # (K,)
        r = np.zeros((ex.eigenvalues.size, len(outputs), harmonics.size), dtype=complex)
        for oi, spec in enumerate(outputs):
            for h, row in spec.rows.items():
                for mi, order in enumerate(ex.orders):
                    j = rho + int(order) + h
                    if abs(j) <= jmax:
                        r[:, oi, j + jmax] += row @ vec[mi]
        residues.append(r * modal[:, None, None])
        poles.append(ex.eigenvalues - 1j * rho * ex.rotor_speed)
        exponents.append(ex.eigenvalues + 1j * ex.centre_order * ex.rotor_speed)
        shifts.append(-(ex.centre_order + rho))
    if not poles:  # zero input
        poles, residues = [np.zeros(0, complex)], [np.zeros((0, len(outputs), harmonics.size), complex)]
        exponents, shifts = [np.zeros(0, complex)], [np.zeros(0, int)]
    return PoleResidues(poles=np.concatenate(poles), residues=np.concatenate(residues), harmonics=harmonics,
                        exponents=np.concatenate(exponents), shifts=np.concatenate(shifts).astype(int),
                        output_names=[o.name for o in outputs], rotor_speed=ex.rotor_speed)


def forced_response(system: PeriodicSystem, input_vector: Callable, excitation_frequencies,
                    n_harmonics: int = 12, output_harmonics: Optional[int] = None) -> ForcedResponse:
    """Harmonic transfer function of ``system`` for the input ``b(psi) e^{i w t}``, every state.

    Parameters
    ----------
    input_vector : callable
        ``psi -> b`` of shape (P, N) (e.g. from :func:`force_input`).
    excitation_frequencies : array
        Input frequencies w in rad/s.
    n_harmonics : int
        Truncation of the Hill expansion (+/- n).
    output_harmonics : int, optional
        Largest |j| returned (default n_harmonics).
    """
    w = np.atleast_1d(np.asarray(excitation_frequencies, dtype=float))
    require(np.all(np.isfinite(w)), "excitation frequencies must be finite")
    ex = hill_expansion(system, n_harmonics)
    jmax = ex.n_harmonics if output_harmonics is None else min(int(output_harmonics), ex.n_harmonics)
    pr = pole_residues(ex, input_vector, output_specs(ex, system.state_names), jmax)
    x = pr.evaluate(w)  # (F, N, J)
    return ForcedResponse(excitation_frequencies=w, harmonics=pr.harmonics, amplitudes=np.swapaxes(x, 1, 2),
                          state_names=system.state_names, rotor_speed=ex.rotor_speed)
