"""Coleman (multi-blade coordinate) transformation and Coleman eigenanalysis.

METHODS.md, "Coleman (multi-blade coordinate) transformation". For B blades the blade coordinates
``u_j`` (the same local coordinate on every blade) are written as

.. math:: u_j = a_0 + \\sum_{n=1}^{B_t} (a_n \\cos n\\psi_j + b_n \\sin n\\psi_j)
          \\; [+\\, a_{B/2} (-1)^j \\text{ for even } B],

``B_t = (B-1)/2`` (odd B) or ``(B-2)/2`` (even B), ``psi_j = psi + 2 pi (j-1)/B``. Every blade
state group (same local name and derivative order on all blades) is transformed with the same
B x B matrix, inertial states are left alone; with ``x = T(psi) z`` the first-order system becomes

.. math:: \\dot z = A_B z, \\qquad A_B = T^{-1} A T - \\Omega\\, T^{-1} \\frac{dT}{d\\psi}.

Transforming the velocity states with the same matrix as the positions is the z~ = z' + w z form of
METHODS.md, so ``A_B`` agrees with its second-order expression.
"""
from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property

import numpy as np

from engine.core.system import PeriodicSystem
from engine.core.validation import InputError, require

__all__ = ["multiblade_matrix", "multiblade_inverse", "multiblade_component_names", "ColemanTransform",
           "coleman_state_matrix", "time_invariance_error", "isotropy_check", "IsotropyCheck",
           "ISOTROPY_TOLERANCE"]

#: relative variation of A_B over azimuth below which a system counts as isotropic (round-off level)
ISOTROPY_TOLERANCE = 1e-9


def multiblade_component_names(n_blades: int) -> list:
    """Names of the multi-blade components: ``a0, a1, b1, ..., [aB/2]``."""
    bt = (n_blades - 1) // 2 if n_blades % 2 else (n_blades - 2) // 2
    names = ["a0"]
    for n in range(1, bt + 1):
        names += [f"a{n}", f"b{n}"]
    if n_blades % 2 == 0 and n_blades > 1:
        names.append(f"a{n_blades // 2}")
    return names


def multiblade_inverse(psi, n_blades: int) -> np.ndarray:
    """Inverse of :func:`multiblade_matrix`, in closed form: the columns of B(psi) are orthogonal
    with squared norms B (a0 and the alternating a_{B/2}) and B/2 (a_n, b_n), so
    B^-1 = diag(1/B, 2/B, ..., 2/B[, 1/B]) B^T (for B = 3: a0 = (1/3) sum u_j,
    a1 = (2/3) sum cos(psi_j) u_j, b1 = (2/3) sum sin(psi_j) u_j)."""
    bm = multiblade_matrix(psi, n_blades)
    names = multiblade_component_names(n_blades)
    d = np.array([1.0 / n_blades if (nm == "a0" or (n_blades % 2 == 0 and nm == f"a{n_blades // 2}"))
                  else 2.0 / n_blades for nm in names])
    return d[:, None] * np.swapaxes(bm, -1, -2)


def multiblade_matrix(psi, n_blades: int, derivative: int = 0) -> np.ndarray:
    """The B x B Coleman matrix ``u = B(psi) a`` (or its ``derivative``-th derivative d/dpsi).

    Rows are blades 1..B, columns the components of :func:`multiblade_component_names`.
    ``psi`` may be an array of shape (P,); the result then has shape (P, B, B).
    """
    psi = np.asarray(psi, dtype=float)
    psij = psi[..., None] + 2 * np.pi * np.arange(n_blades) / n_blades  # (..., B)
    cols = []
    names = multiblade_component_names(n_blades)
    for name in names:
        n = int(name[1:])
        if name == "a0":
            col = np.zeros_like(psij) if derivative else np.ones_like(psij)
        elif name[0] == "a" and n_blades % 2 == 0 and n == n_blades // 2:
            # (-1)^j with j = 1..B; constant in psi
            col = np.broadcast_to((-1.0) ** np.arange(1, n_blades + 1), psij.shape).copy()
            if derivative:
                col = np.zeros_like(psij)
        else:
            # d^k/dpsi^k cos(n psi) = n^k cos(n psi + k pi/2); sin likewise
            phase = derivative * np.pi / 2
            fn = np.cos if name[0] == "a" else np.sin
            col = n ** derivative * fn(n * psij + phase)
        cols.append(col)
    return np.stack(cols, axis=-1)


@dataclass(frozen=True)
class ColemanTransform:
    """State-level multi-blade transformation ``x = T(psi) z`` for a :class:`PeriodicSystem`.

    Groups the blade states by (local name, derivative order); each group needs exactly one state
    per blade. Multi-blade states are named ``<local>:<component>`` (``flap:a0``, ``flap:b1``),
    with ``_dot`` appended for velocity states; inertial states keep their names.
    """

    system: PeriodicSystem

    @cached_property
    def _layout(self):
        b = self.system.n_blades
        groups = {}
        for i, s in enumerate(self.system.states):
            if s.coordinate.is_blade:
                groups.setdefault((s.coordinate.local, s.order), {})
                g = groups[(s.coordinate.local, s.order)]
                require(s.coordinate.blade not in g,
                        f"blade {s.coordinate.blade} has two states {s.coordinate.local!r} of order {s.order}")
                g[s.coordinate.blade] = i
        for (local, order), g in groups.items():
            if sorted(g) != list(range(1, b + 1)):
                raise InputError(f"blade coordinate {local!r} (order {order}) must exist on every blade "
                                 f"1..{b}; found blades {sorted(g)}")
        # multi-blade state j takes the place of blade state with the same group and blade index j
        comp = multiblade_component_names(b)
        names = list(self.system.state_names)
        group_index = []  # (indices of blade 1..B states in x) per group
        for (local, order), g in groups.items():
            idx = [g[j] for j in range(1, b + 1)]
            group_index.append(np.array(idx))
            suffix = "_dot" if order == 1 else ""
            for j, i in enumerate(idx):
                names[i] = f"{local}:{comp[j]}{suffix}"
        return group_index, names

    @property
    def state_names(self) -> list:
        """Names of the multi-blade (Coleman) states, in state order."""
        return self._layout[1]

    @property
    def blade_groups(self) -> list:
        """Index arrays (blade 1..B order) of each blade state group."""
        return self._layout[0]

    @cached_property
    def blade_blocks(self) -> tuple:
        """The blade groups as contiguous blade-major blocks ``(start, k)``: states
        ``start + (j - 1) k + i`` (i < k) are group i of blade j, so T acts on a block as
        ``B(psi)`` on its (B, k) reshape; None when the blade states are laid out otherwise."""
        return _blade_blocks(self.blade_groups, self.system.n_blades)

    @cached_property
    def _inertial_states(self) -> np.ndarray:
        """Indices of the states in no blade group (T is the identity on them)."""
        grouped = np.zeros(self.system.n_states, dtype=bool)
        for idx in self.blade_groups:
            grouped[idx] = True
        return np.flatnonzero(~grouped)

    def matrix(self, psi, derivative: int = 0) -> np.ndarray:
        """T(psi) (or d^k T / dpsi^k) of shape (P, N, N) for azimuths ``psi`` of shape (P,)."""
        psi = np.atleast_1d(np.asarray(psi, dtype=float))
        n = self.system.n_states
        t = np.zeros((psi.size, n, n))
        if derivative == 0:
            t[:, np.arange(n), np.arange(n)] = 1.0
        bm = multiblade_matrix(psi, self.system.n_blades, derivative)
        for idx in self.blade_groups:
            t[:, idx[:, None], idx[None, :]] = bm
        return t

    def inverse(self, psi) -> np.ndarray:
        """T(psi)^-1 of shape (P, N, N), assembled from the closed-form B^-1 (no dense inverse:
        large systems would pay O(P N^3))."""
        psi = np.atleast_1d(np.asarray(psi, dtype=float))
        n = self.system.n_states
        t = np.zeros((psi.size, n, n))
        t[:, np.arange(n), np.arange(n)] = 1.0
        binv = multiblade_inverse(psi, self.system.n_blades)
        for idx in self.blade_groups:
            t[:, idx[:, None], idx[None, :]] = binv
        return t

    def to_multiblade(self, x, psi) -> np.ndarray:
        """z = T(psi)^-1 x for state samples ``x`` of shape (..., P, N) at azimuths ``psi`` (P,)."""
        psi = np.atleast_1d(np.asarray(psi, dtype=float))
        return self._on_blade_groups(x, multiblade_inverse(psi, self.system.n_blades))

    def to_blades(self, z, psi) -> np.ndarray:
        """x = T(psi) z for multi-blade samples ``z`` of shape (..., P, N) at azimuths ``psi`` (P,)."""
        psi = np.atleast_1d(np.asarray(psi, dtype=float))
        return self._on_blade_groups(z, multiblade_matrix(psi, self.system.n_blades))

    def _on_blade_groups(self, x, mats: np.ndarray) -> np.ndarray:
        """``mats`` (P, B, B) applied to every blade group of ``x`` (..., P, N), the other states
        copied: O(P N B) work per sample set instead of the dense (P, N, N) product with T."""
        x = np.asarray(x)
        out = np.empty(x.shape, dtype=np.result_type(x, mats))
        out[..., self._inertial_states] = x[..., self._inertial_states]
        b = self.system.n_blades
        if self.blade_blocks is None:
            for idx in self.blade_groups:
                out[..., idx] = np.einsum("pij,...pj->...pi", mats, x[..., idx])
            return out
        for start, k in self.blade_blocks:
            block = slice(start, start + b * k)
            xb = x[..., block].reshape(x.shape[:-1] + (b, k))                # (..., P, B, k)
            yb = mats[:, :, 0, None] * xb[..., 0, None, :]
            for col in range(1, b):
                yb += mats[:, :, col, None] * xb[..., col, None, :]
            out[..., block] = yb.reshape(x.shape[:-1] + (b * k,))
        return out


def _blade_blocks(groups, n_blades: int):
    """``((start, k), ...)`` of :attr:`ColemanTransform.blade_blocks`, or None."""
    first = sorted(int(g[0]) for g in groups)
    by_first = {int(g[0]): np.asarray(g) for g in groups}
    blocks, i = [], 0
    while i < len(first):
        start = first[i]
        k = 1
        while i + k < len(first) and first[i + k] == start + k:
            k += 1
        # the run of groups starting at consecutive states: blade j of group i at start + (j-1) k + i?
        run = np.array([by_first[start + m] for m in range(k)])                 # (k, B)
        expected = start + np.arange(n_blades)[None, :] * k + np.arange(k)[:, None]
        if k * n_blades > 0 and not np.array_equal(run, expected):
            return None
        blocks.append((start, k))
        i += k
    return tuple(blocks)


def coleman_state_matrix(system: PeriodicSystem, psi) -> np.ndarray:
    """Multi-blade system matrix ``A_B(psi) = T^-1 A T - Omega T^-1 dT/dpsi`` (1/s), shape (P, N, N).

    T is the identity but for the B x B Coleman matrix B(psi) on each blade state group, so only
    the rows (B^-1) and columns (B) of the groups change, and the derivative term
    ``B^-1 dB/dpsi`` sits on the groups' diagonal blocks: O(P N^2 B) work instead of two dense
    N x N products per azimuth (the dense formula's matrix to round-off, tests/core/test_coleman.py).
    """
    tr = ColemanTransform(system)
    psi = np.atleast_1d(np.asarray(psi, dtype=float))
    a = system.state_matrix(psi)
    if not tr.blade_groups:
        return np.array(a, dtype=float)
    b = system.n_blades
    bm = multiblade_matrix(psi, b)                                              # (P, B, B)
    binv = multiblade_inverse(psi, b)
    drift = system.rotor_speed * (binv @ multiblade_matrix(psi, b, derivative=1))
    p_n, n = a.shape[:2]
    if tr.blade_blocks is None:  # any layout: the rows and columns of every group by index
        a = np.array(a, dtype=float)
        groups = np.array(tr.blade_groups)                                      # (G, B)
        a[:, groups, :] = binv[:, None] @ a[:, groups, :]
        a[:, :, groups] = np.moveaxis(np.moveaxis(a[:, :, groups], 1, 2) @ bm[:, None], 2, 1)
        a[:, groups[:, :, None], groups[:, None, :]] -= drift[:, None]
        return a

    def left(x, mat):  # x -> diag(mat on the blade blocks) x, on contiguous blade-major rows
        for start, k in tr.blade_blocks:
            stop = start + b * k
            x[:, start:stop, :] = (mat @ x[:, start:stop, :].reshape(p_n, b, k * n)).reshape(p_n, b * k, n)
        return x

    # A T = (T^T A^T)^T: the columns as the rows of the transpose (contiguous copies; A itself,
    # the system's, is not written)
    a = np.swapaxes(left(np.ascontiguousarray(np.swapaxes(a, 1, 2), dtype=float), np.swapaxes(bm, 1, 2)), 1, 2).copy()
    a = left(a, binv)
    for start, k in tr.blade_blocks:
        stop = start + b * k
        diag = a[:, start:stop, start:stop].reshape(p_n, b, k, b, k)           # a view of a
        g = np.arange(k)
        diag[:, :, g, :, g] -= drift[None]
    return a


def time_invariance_error(a_b: np.ndarray) -> float:
    """Largest relative deviation ``max_psi |A_B(psi) - mean A_B| / |mean A_B|`` (Frobenius norms)."""
    mean = a_b.mean(axis=0)
    scale = max(np.linalg.norm(mean), np.finfo(float).tiny)
    return float(np.max(np.linalg.norm(a_b - mean, axis=(1, 2))) / scale)


@dataclass(frozen=True)
class IsotropyCheck:
    """Samples of A_B on a uniform azimuth grid and its relative variation over azimuth."""

    coleman_matrices: np.ndarray
    variation: float
    tolerance: float

    @property
    def isotropic(self) -> bool:
        return self.variation <= self.tolerance

    @property
    def mean(self) -> np.ndarray:
        """Azimuth average of A_B (its zeroth Fourier coefficient, exact below the grid size)."""
        return self.coleman_matrices.mean(axis=0)


def isotropy_check(system: PeriodicSystem, n_azimuths: int = 64,
                   tolerance: float = ISOTROPY_TOLERANCE) -> IsotropyCheck:
    """Evaluate A_B on ``n_azimuths`` uniformly spaced azimuths and measure its time-variation.

    The grid is offset by an irrational fraction of a step so it never lines up with a symmetry of
    the model. A system counts as isotropic if A_B is constant to ``tolerance`` (relative)."""
    def compute():
        psi = 2 * np.pi * (np.arange(n_azimuths) + 0.3819660112501051) / n_azimuths
        a_b = coleman_state_matrix(system, psi)
        return IsotropyCheck(a_b, time_invariance_error(a_b), tolerance)

    return system.cached(f"isotropy/{n_azimuths}/{tolerance!r}", compute)
