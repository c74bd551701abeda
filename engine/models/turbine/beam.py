"""Finite-element Euler-Bernoulli beams for the blade (coupled flap/edge, rotating) and the tower.

Why by hand: no maintained Python library provides a rotating, twisted, coupled flap/edge beam with
the foreshortening (centrifugal-stiffening) matrices needed here; the elements are the textbook
cubic Hermite elements, assembled and solved with numpy/scipy.linalg.

Blade (docs/turbine_derivation.md, section "Blade beam"): displacements ``u_x`` (out of the rotor
plane, downwind) and ``u_y`` (in plane, towards the trailing edge) of the blade axis, in the pitched
blade frame. With structural twist ``theta(r)`` (positive towards feather) the principal flap
direction is ``f = (cos theta, -sin theta)`` and the edge direction ``e = (sin theta, cos theta)``:

.. math::
    U = \\tfrac12 \\int_0^L \\kappa^T (EI_f f f^T + EI_e e e^T) \\kappa \\, dr,\\quad
    \\kappa = (u_x'', u_y'')

Rotating about the shaft at Omega with cone angle c and pitch beta (hub fixed), Lagrange's
equations give (section "Rotating blade")

.. math::
    M \\ddot q + G \\dot q + (K_E + \\Omega^2 K_N - \\Omega^2 M_\\perp) q = 0

with the foreshortening (centrifugal) stiffness ``K_N = sum_p m_p z_p cos^2 c  G_p``,
``G_p = int_0^{r_p} N'^T N' dr`` (second-order axial shortening), the in-plane softening
``M_perp`` (mass of the displacement components in the rotor plane), and the Coriolis matrix
``G = 2 Omega sum m P^T [e_x x] P``. The same point masses ``m_p`` (Gauss points times mass per
length) are used by the assumed-modes equations in :mod:`engine.models.turbine.structure`, so that the
modal projection of these matrices is exactly what the full derivation gives for a clamped hub.

Tower: one bending direction at a time, cantilever at the base, a rigid top body given by its 2x2
mass matrix in (top displacement, top slope), optional gravity (self weight and top weight).
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.linalg

from engine.core.validation import check_nonnegative, check_range, require

__all__ = ["HermiteBeamMesh", "BladeBeam", "BladeModes", "TowerBeam", "TowerModes", "rot_y", "rot_z"]

_GAUSS_X, _GAUSS_W = np.polynomial.legendre.leggauss(4)
_GAUSS_X = 0.5 * (_GAUSS_X + 1.0)      # on [0, 1]
_GAUSS_W = 0.5 * _GAUSS_W


def rot_y(a):
    c, s = np.cos(a), np.sin(a)
    return np.array([[c, 0, s], [0, 1, 0], [-s, 0, c]])


def rot_z(a):
    c, s = np.cos(a), np.sin(a)
    return np.array([[c, -s, 0], [s, c, 0], [0, 0, 1]])


def _hermite(xi, h):
    """Cubic Hermite shape functions on an element of length h: values, d/dr, d2/dr2 (each (..., 4))."""
    xi = np.asarray(xi, dtype=float)
    n = np.stack([1 - 3 * xi ** 2 + 2 * xi ** 3, h * (xi - 2 * xi ** 2 + xi ** 3),
                  3 * xi ** 2 - 2 * xi ** 3, h * (-xi ** 2 + xi ** 3)], axis=-1)
    d1 = np.stack([(-6 * xi + 6 * xi ** 2) / h, 1 - 4 * xi + 3 * xi ** 2,
                   (6 * xi - 6 * xi ** 2) / h, -2 * xi + 3 * xi ** 2], axis=-1)
    d2 = np.stack([(-6 + 12 * xi) / h ** 2, (-4 + 6 * xi) / h,
                   (6 - 12 * xi) / h ** 2, (-2 + 6 * xi) / h], axis=-1)
    return n, d1, d2


class HermiteBeamMesh:
    """Uniform mesh of cubic Hermite elements on [0, L] with ``n_dir`` bending directions.

    Node DOFs: ``(u_1, u_1', ..., u_ndir, u_ndir')``; node 0 is clamped (its DOFs removed). Provides
    at the 4 Gauss points per element the basis rows ``N[d]``, ``D1[d]``, ``D2[d]`` (shape
    (n_points, n_free)) of displacement, slope and curvature in direction d, the Gauss positions
    ``r`` and weights ``w`` (m), and the foreshortening Gram matrices.
    """

    def __init__(self, length: float, n_elements: int, n_dir: int):
        require(n_elements >= 1, f"n_elements must be >= 1, got {n_elements}")
        self.length = float(length)
        self.n_elements = int(n_elements)
        self.n_dir = int(n_dir)
        self.nodes = np.linspace(0.0, self.length, self.n_elements + 1)
        h = self.length / self.n_elements
        self.h = h
        dpn = 2 * n_dir
        n_all = dpn * (self.n_elements + 1)
        self.n_free = n_all - dpn
        ng = 4 * self.n_elements
        self.r = (self.nodes[:-1, None] + h * _GAUSS_X[None, :]).ravel()
        self.w = np.tile(h * _GAUSS_W, self.n_elements)
        self.element_of_point = np.repeat(np.arange(self.n_elements), 4)
        vals, d1, d2 = _hermite(_GAUSS_X, h)
        self.N = np.zeros((n_dir, ng, self.n_free))
        self.D1 = np.zeros_like(self.N)
        self.D2 = np.zeros_like(self.N)
        # partial slopes for the foreshortening integral from the element start to each Gauss point
        sub_xi = _GAUSS_X[:, None] * _GAUSS_X[None, :]            # (point xi, sub)
        _, sub_d1, _ = _hermite(sub_xi, h)                        # (4, 4, 4)
        self.sub_w = (h * _GAUSS_X[:, None] * _GAUSS_W[None, :])  # (4 points, 4 sub)
        self.D1_sub = np.zeros((n_dir, ng, 4, self.n_free))
        for e in range(self.n_elements):
            rows = slice(4 * e, 4 * e + 4)
            for d in range(n_dir):
                dofs = np.array([dpn * e + 2 * d, dpn * e + 2 * d + 1,
                                 dpn * (e + 1) + 2 * d, dpn * (e + 1) + 2 * d + 1]) - dpn
                keep = dofs >= 0
                tmp = self.N[d, rows]
                tmp[:, dofs[keep]] = vals[:, keep]
                self.N[d, rows] = tmp
                tmp = self.D1[d, rows]
                tmp[:, dofs[keep]] = d1[:, keep]
                self.D1[d, rows] = tmp
                tmp = self.D2[d, rows]
                tmp[:, dofs[keep]] = d2[:, keep]
                self.D2[d, rows] = tmp
                tmp = self.D1_sub[d, rows]
                tmp[:, :, dofs[keep]] = sub_d1[:, :, keep]
                self.D1_sub[d, rows] = tmp

    def basis_at(self, r) -> np.ndarray:
        """Displacement basis rows at arbitrary positions ``r`` (m), shape (n_dir, len(r), n_free)."""
        r = np.atleast_1d(np.asarray(r, dtype=float))
        e = np.clip((r // self.h).astype(int), 0, self.n_elements - 1)
        xi = (r - self.nodes[e]) / self.h
        vals, _, _ = _hermite(xi, self.h)
        dpn = 2 * self.n_dir
        out = np.zeros((self.n_dir, r.size, self.n_free))
        for d in range(self.n_dir):
            for i, (ei, v) in enumerate(zip(e, vals)):
                dofs = np.array([dpn * ei + 2 * d, dpn * ei + 2 * d + 1,
                                 dpn * (ei + 1) + 2 * d, dpn * (ei + 1) + 2 * d + 1]) - dpn
                keep = dofs >= 0
                out[d, i, dofs[keep]] = v[keep]
        return out

    def slope_gram_sum(self, c: np.ndarray) -> np.ndarray:
        """``sum_p c_p G_p`` with ``G_p = int_0^{r_p} sum_d N_d'^T N_d' dr`` (n_free x n_free).

        ``c`` has one value per Gauss point. Exact for the cubic elements (4-point Gauss on every
        full element and on the partial interval up to ``r_p``).
        """
        c = np.asarray(c, dtype=float)
        ne = self.n_elements
        per_elem = c.reshape(ne, 4).sum(axis=1)
        tail = np.concatenate([np.cumsum(per_elem[::-1])[::-1][1:], [0.0]])  # sum of c beyond element e
        weights = np.repeat(tail, 4) * self.w
        out = np.zeros((self.n_free, self.n_free))
        for d in range(self.n_dir):
            out += (self.D1[d] * weights[:, None]).T @ self.D1[d]
            # partial integrals: sum_p c_p sum_s w_ps D1_sub[p, s]^T D1_sub[p, s]
            sub = self.D1_sub[d].reshape(-1, self.n_free)
            ws = (c.reshape(ne, 4)[:, :, None] * self.sub_w[None, :, :]).reshape(-1)
            out += (sub * ws[:, None]).T @ sub
        return out

    def modal_slope_integrals(self, shapes: np.ndarray) -> np.ndarray:
        """``S_kl(r_p) = int_0^{r_p} sum_d phi_k,d' phi_l,d' dr`` at every Gauss point.

        ``shapes``: (n_free, K) DOF vectors. Returns (n_points, K, K).
        """
        ne = self.n_elements
        k = shapes.shape[1]
        full = np.zeros((self.r.size, k, k))
        part = np.zeros_like(full)
        for d in range(self.n_dir):
            s = self.D1[d] @ shapes                                   # (ng, K)
            full += (self.w[:, None, None] * s[:, :, None] * s[:, None, :])
            ss = np.einsum("psf,fk->psk", self.D1_sub[d], shapes)     # (ng, 4, K)
            wsub = np.tile(self.sub_w, (ne, 1))                       # (ng, 4)
            part += np.einsum("ps,psk,psl->pkl", wsub, ss, ss)
        per_elem = full.reshape(ne, 4, k, k).sum(axis=1)
        before = np.concatenate([np.zeros((1, k, k)), np.cumsum(per_elem, axis=0)[:-1]], axis=0)
        return np.repeat(before, 4, axis=0) + part


# ==================================================================================================
@dataclass(frozen=True, eq=False)
class BladeModes:
    """Modes of one (rotating) blade on a clamped hub.

    Attributes
    ----------
    frequencies_hz : ndarray
        Natural frequencies, Hz, ascending.
    damping_ratios : ndarray
        Zero here (undamped beam); kept for symmetry with other results.
    kinds : tuple of str
        ``"flap"`` or ``"edge"`` by the larger tip displacement component (out of plane or in plane
        of the rotor) of the mode.
    names : tuple of str
        ``"flap1"``, ``"edge1"``, ``"flap2"``, ... (order of frequency within each kind).
    shapes : ndarray
        (n_modes, n_free) real DOF vectors (non-rotating case) or the real part of the complex
        eigenvectors, scaled to unit maximum tip displacement.
    rotor_speed : float
        rad/s.
    pitch : float
        rad.
    """

    frequencies_hz: np.ndarray
    damping_ratios: np.ndarray
    kinds: tuple
    names: tuple
    shapes: np.ndarray
    rotor_speed: float
    pitch: float

    def frequency(self, name: str) -> float:
        return float(self.frequencies_hz[self.names.index(name)])


class BladeBeam:
    """Finite-element model of one blade (coupled flap/edge bending with structural twist).

    Parameters
    ----------
    blade : BladeStructure
    length : float
        Blade length root to tip, m.
    hub_radius : float
        Apex to root along the blade axis, m (enters the centrifugal force).
    precone : float
        Cone angle, rad.
    n_elements : int
        Number of elements (uniform).
    stiffness_factor : float
        Multiplies EI_flap and EI_edge (blade stiffness anisotropy).
    """

    def __init__(self, blade, length: float, hub_radius: float = 0.0, precone: float = 0.0,
                 n_elements: int = 40, stiffness_factor: float = 1.0):
        self.blade = blade
        self.length = float(length)
        self.hub_radius = float(hub_radius)
        self.precone = float(precone)
        self.mesh = HermiteBeamMesh(length, n_elements, 2)
        m = self.mesh
        x = np.asarray(blade.span_fraction) * self.length
        self.mass_per_length = np.interp(m.r, x, blade.mass_per_length)
        self.point_mass = self.mass_per_length * m.w
        twist = np.interp(m.r, x, blade.structural_twist)
        self.twist = twist
        ei_f = stiffness_factor * np.interp(m.r, x, blade.flap_stiffness)
        ei_e = stiffness_factor * np.interp(m.r, x, blade.edge_stiffness)
        f = np.stack([np.cos(twist), -np.sin(twist)], axis=1)
        e = np.stack([np.sin(twist), np.cos(twist)], axis=1)
        dmat = ei_f[:, None, None] * f[:, :, None] * f[:, None, :] + ei_e[:, None, None] * e[:, :, None] * e[:, None, :]
        curv = np.stack([m.D2[0], m.D2[1]], axis=1)                  # (ng, 2, nf)
        wd = m.w[:, None, None] * dmat
        self.stiffness = sum((curv[:, i, :] * wd[:, i, j, None]).T @ curv[:, j, :]
                             for i in range(2) for j in range(2))
        disp = np.stack([m.N[0], m.N[1], np.zeros_like(m.N[0])], axis=1)  # (ng, 3, nf) in pitched frame
        self.displacement_basis = disp
        self.mass = sum((disp[:, i, :] * self.point_mass[:, None]).T @ disp[:, i, :] for i in range(2))
        # distance of each point from the apex along the blade axis
        self.axis_distance = self.hub_radius + m.r
        self.centrifugal_stiffness_unit = m.slope_gram_sum(
            self.point_mass * self.axis_distance * np.cos(self.precone) ** 2)

    def rotating_matrices(self, rotor_speed: float, pitch: float = 0.0):
        """M, G, K of the rotating blade on a fixed hub (module docstring), SI units."""
        om = float(rotor_speed)
        rcp = rot_y(self.precone) @ rot_z(-pitch)                  # pitched frame -> rotor frame
        p_rot = np.einsum("ij,pjf->pif", rcp, self.displacement_basis)  # (ng, 3, nf) rotor frame
        perp = p_rot[:, 1:, :]                                       # components in the rotor plane
        mp = self.point_mass[:, None]
        m_perp = sum((perp[:, i, :] * mp).T @ perp[:, i, :] for i in range(2))
        # Coriolis: 2 Omega sum m P^T [e_x x] P, [e_x x] P = (0, -P_z, P_y)
        g = 2 * om * ((p_rot[:, 1, :] * mp).T @ (-p_rot[:, 2, :]) + (p_rot[:, 2, :] * mp).T @ p_rot[:, 1, :])
        k = self.stiffness + om ** 2 * (self.centrifugal_stiffness_unit - m_perp)
        return self.mass, g, k

    def modes(self, rotor_speed: float = 0.0, pitch: float = 0.0, n_modes: int = 4) -> BladeModes:
        """Lowest ``n_modes`` modes of the blade rotating at ``rotor_speed`` (rad/s), pitch in rad."""
        om = check_nonnegative("rotor_speed", rotor_speed, "rad/s")
        check_range("pitch", pitch, -np.pi, np.pi, "rad")
        mm, gg, kk = self.rotating_matrices(om, pitch)
        if om == 0.0:
            lam, vec = scipy.linalg.eigh(kk, mm, subset_by_index=[0, n_modes - 1])
            freqs = np.sqrt(np.maximum(lam, 0.0)) / (2 * np.pi)
            shapes = vec.T
        else:
            n = mm.shape[0]
            a = np.zeros((2 * n, 2 * n))
            a[:n, n:] = np.eye(n)
            a[n:, :n] = -np.linalg.solve(mm, kk)
            a[n:, n:] = -np.linalg.solve(mm, gg)
            lam, vec = scipy.linalg.eig(a)
            pos = np.where(lam.imag > 0)[0]
            order = pos[np.argsort(lam.imag[pos])][:n_modes]
            freqs = lam.imag[order] / (2 * np.pi)
            v = vec[:n, order]
            # rotate each complex vector so its largest component is real, then keep the real part
            idx = np.argmax(np.abs(v), axis=0)
            v = v * np.exp(-1j * np.angle(v[idx, np.arange(v.shape[1])]))[None, :]
            shapes = v.real.T
        rcp = rot_y(self.precone) @ rot_z(-pitch)
        tip = self.tip_displacement(shapes) @ rcp.T                    # rotor-frame tip displacement
        kinds, names, counts = [], [], {"flap": 0, "edge": 0}
        scaled = []
        for s, t in zip(shapes, tip):
            kind = "flap" if abs(t[0]) >= abs(t[1]) else "edge"
            counts[kind] += 1
            kinds.append(kind)
            names.append(f"{kind}{counts[kind]}")
            big = t[0] if kind == "flap" else t[1]
            scaled.append(s / big)
        return BladeModes(np.asarray(freqs), np.zeros(len(freqs)), tuple(kinds), tuple(names),
                          np.asarray(scaled), om, float(pitch))

    def tip_displacement(self, shapes: np.ndarray) -> np.ndarray:
        """Tip displacement (u_x, u_y, 0) in the pitched frame of DOF vectors (K, n_free) -> (K, 3)."""
        dpn = 4
        tip = np.zeros((shapes.shape[0], 3))
        tip[:, 0] = shapes[:, self.mesh.n_free - dpn]
        tip[:, 1] = shapes[:, self.mesh.n_free - dpn + 2]
        return tip


# ==================================================================================================
@dataclass(frozen=True, eq=False)
class TowerModes:
    """Bending modes of the tower in one direction.

    Attributes
    ----------
    frequencies_hz : ndarray
    shapes : ndarray
        (n_modes, n_free) DOF vectors scaled to unit maximum displacement along the tower (for the
        first mode: the tower top).
    direction : str
        ``"fa"`` or ``"ss"``.
    """

    frequencies_hz: np.ndarray
    shapes: np.ndarray
    direction: str


class TowerBeam:
    """Finite-element cantilever tower in one bending direction with a rigid top body.

    Parameters
    ----------
    tower : TowerStructure
    length : float
        Flexible length, m.
    direction : {"fa", "ss"}
    top_mass_matrix : (2, 2) array
        Mass matrix of the rigid top body in (top displacement, top slope), kg and kg m, kg m^2.
    n_elements : int
    top_weight : float
        Weight of the top body, N (gravity on: geometric softening through the top drop).
    top_weight_moment : float
        ``g * sum m rho_z`` of the top body about the tower top (N m); the second-order drop of
        its centre of mass when the top rotates.
    gravity : float
        Gravitational acceleration for the tower's self weight, m/s^2 (0 = off).
    """

    def __init__(self, tower, length: float, direction: str, top_mass_matrix=None, n_elements: int = 30,
                 top_weight: float = 0.0, top_weight_moment: float = 0.0, gravity: float = 0.0):
        require(direction in ("fa", "ss"), f"direction must be 'fa' or 'ss', got {direction!r}")
        self.direction = direction
        self.length = float(length)
        self.mesh = m = HermiteBeamMesh(length, n_elements, 1)
        x = np.asarray(tower.height_fraction) * self.length
        self.mass_per_length = np.interp(m.r, x, tower.mass_per_length)
        ei = np.interp(m.r, x, tower.fa_stiffness if direction == "fa" else tower.ss_stiffness)
        self.point_mass = self.mass_per_length * m.w
        self.stiffness = np.einsum("p,pf,pg->fg", m.w * ei, m.D2[0], m.D2[0])
        self.mass = np.einsum("p,pf,pg->fg", self.point_mass, m.N[0], m.N[0])
        top = [m.n_free - 2, m.n_free - 1]
        if top_mass_matrix is not None:
            self.mass[np.ix_(top, top)] += np.asarray(top_mass_matrix, dtype=float)
        if gravity or top_weight or top_weight_moment:
            # potential of the weights with the second-order drop s(z) = 1/2 int_0^z u'^2:
            # V = -g sum m_p s(z_p) - W s(H) - 1/2 (g sum m rho_z) u'(H)^2
            c = -gravity * self.point_mass
            self.stiffness = self.stiffness + m.slope_gram_sum(c)
            self.stiffness = self.stiffness - top_weight * self._top_gram()
            self.stiffness[top[1], top[1]] -= top_weight_moment

    def _top_gram(self) -> np.ndarray:
        """int_0^H N'^T N' dz (n_free x n_free)."""
        m = self.mesh
        return (m.D1[0] * m.w[:, None]).T @ m.D1[0]

    def modes(self, n_modes: int = 2) -> TowerModes:
        lam, vec = scipy.linalg.eigh(self.stiffness, self.mass, subset_by_index=[0, n_modes - 1])
        disp = vec[0::2]                                    # displacement DOFs
        big = disp[np.argmax(np.abs(disp), axis=0), np.arange(disp.shape[1])]
        shapes = vec.T / big[:, None]
        return TowerModes(np.sqrt(np.maximum(lam, 0)) / (2 * np.pi), shapes, self.direction)
