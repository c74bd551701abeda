"""Structural equations of motion of the turbine by Lagrange's equations with assumed modes.

Derivation: docs/turbine_derivation.md. The turbine is a set of point masses (blade and tower Gauss
points of the finite-element beams, a ring of hub masses, the nacelle mass) whose positions are
written exactly through the chain of motions

.. math::
    p = t(q) + E(\\theta_t(q)) \\left[a + R_{tilt} R_x(\\psi_j + \\pi + \\theta_{az}(q))
        R_y(c) R_z(-\\beta_j) \\left(d_x(q), d_y(q), z_0 - s(q)\\right)^T\\right]

(tower-top translation ``t`` with its second-order drop, tower-top rotation
``E = I + [theta x] + [theta x]^2/2``, shaft tilt, azimuth plus drivetrain twist, cone, pitch, blade
deflection and the blade's second-order axial foreshortening ``s = 1/2 int |d'|^2``). For point
masses Lagrange's equations reduce to ``sum_p m_p J_p^T p_p'' + dV/dq = 0`` with ``J = dp/dq``;
linearised about q = 0 (p'' = J q'' + 2 J_t q' + J_tt q + p_tt):

.. math::
    M = \\sum m J^T J, \\quad C = 2 \\sum m J^T J_t, \\quad
    K_{kl} = \\sum m \\left(J_k \\cdot J_{tt,l} + p_{tt} \\cdot p_{,kl}\\right)
           + g \\sum m\\, e_z \\cdot p_{,kl} + K_{elastic},

and the steady load ``F = -sum m J^T (p_tt + g e_z)``. Centrifugal stiffening (``p_tt . p_kl`` with the
foreshortening Hessian), the in-plane softening (``J . J_tt``), Coriolis and gyroscopic terms
(``C``) and the periodic rotor-support coupling all come out of these sums; nothing is added by
hand. ``J``, ``J_t = Omega dJ/dpsi`` and ``p_kl`` are evaluated in closed form (the derivatives of
the rotation chain at q = 0), checked against a sympy derivation in the tests.

The matrices are trigonometric polynomials of degree <= 2 in the azimuth; they are evaluated at 8
azimuths once and interpolated exactly by their Fourier coefficients.

About a deflected state q0 (the aeroelastic steady state) the Jacobian of the shortened blade,
``J = P - e_s (S q0)^T``, adds a Coriolis coupling of flap and edge that is linear in q0
(:meth:`TurbineStructure.deflection_coriolis`, added by the aeroelastic linearisation); the other
terms of the linearisation about q0 are not included.
"""
from __future__ import annotations

import functools
import math
from dataclasses import dataclass

import numpy as np

from engine.core.fourier import real_fourier_coefficients
from engine.core.system import Coordinate, PeriodicSystem, second_order_system
from engine.core.validation import check_choice, check_finite, check_nonnegative, check_positive, check_range, require
from engine.modal.labels import Labelling
from engine.modal.openfast_labels import openfast_labeler
from engine.models.turbine.beam import BladeBeam, TowerBeam, rot_y, rot_z
from engine.models.turbine.definition import TurbineDefinition

__all__ = ["StructuralParameters", "StructuralBasis", "TurbineStructure", "structural_basis",
           "BLADE_MODE_NAMES", "GRAVITY", "ice_mass_distribution"]

GRAVITY = 9.80665
BLADE_MODE_NAMES = ("flap1", "edge1", "flap2")
N_HUB_POINTS = 6
#: local variables with non-zero second derivatives of the point positions (the tower-top rotations 2, 3,
#: the shaft rotation 5, the first two blade-frame displacements 6, 7): the Hessian rows point_kinematics fills
_HESSIAN_VARIABLES = np.array([2, 3, 5, 6, 7])
_EX, _EY, _EZ = np.eye(3)


def _cross_matrix(v):
    v = np.asarray(v, dtype=float)
    return np.array([[0, -v[2], v[1]], [v[2], 0, -v[0]], [-v[1], v[0], 0]])


_AX, _AY = _cross_matrix(_EX), _cross_matrix(_EY)


def rot_x(a):
    """Rotation about x by angle(s) a; shape (..., 3, 3)."""
    a = np.asarray(a, dtype=float)
    c, s = np.cos(a), np.sin(a)
    out = np.zeros(a.shape + (3, 3))
    out[..., 0, 0] = 1
    out[..., 1, 1] = c
    out[..., 1, 2] = -s
    out[..., 2, 1] = s
    out[..., 2, 2] = c
    return out


def ice_mass_distribution(radius: np.ndarray, tip_radius: float) -> np.ndarray:
    """IEC 61400-1 ice mass per length shape: linear from 0 at the rotor axis to its maximum at half
    the tip radius, constant outboard (unnormalised; ``radius`` from the rotor axis, m)."""
    return np.minimum(1.0, np.asarray(radius) / (0.5 * tip_radius))


# ==================================================================================================
@dataclass(frozen=True)
class StructuralParameters:
    """Operating and anisotropy parameters of the structural model (SI units).

    Attributes
    ----------
    rotor_speed : float
        Mean rotor speed Omega, rad/s (>= 0).
    pitch : float
        Collective pitch, rad, in [-10, 90] deg (positive towards feather).
    pitch_offsets : tuple of 3 float
        Additional pitch of each blade, rad (pitch misalignment), |offset| <= 10 deg.
    blade_stiffness_factors : tuple of 3 float
        Factor on the bending stiffness of each blade (> 0).
    ice_mass : float
        Ice mass on blade 1, kg (>= 0), distributed per :func:`ice_mass_distribution`.
    gravity : bool
        Include gravity (periodic stiffness and loads).
    generator : {"locked", "free"}
        "locked": generator held at constant speed (one coordinate, drivetrain twist);
        "free": generator inertia free on the shaft spring (adds coordinate "generator").
    n_tower_modes : int
        1 or 2 bending modes per tower direction.
    structural_damping : bool
        Modal structural damping of blades and tower, the drivetrain damper.
    """

    rotor_speed: float = 0.0
    pitch: float = 0.0
    pitch_offsets: tuple = (0.0, 0.0, 0.0)
    blade_stiffness_factors: tuple = (1.0, 1.0, 1.0)
    ice_mass: float = 0.0
    gravity: bool = False
    generator: str = "locked"
    n_tower_modes: int = 2
    structural_damping: bool = True

    def __post_init__(self):
        check_nonnegative("rotor_speed", self.rotor_speed, "rad/s")
        check_range("pitch", math.degrees(check_finite("pitch", self.pitch)), -10, 90, "deg")
        off = tuple(float(check_finite("pitch_offsets", x)) for x in self.pitch_offsets)
        require(len(off) == 3, f"pitch_offsets needs 3 values (one per blade), got {len(off)}")
        for j, o in enumerate(off, start=1):
            check_range(f"pitch_offsets[{j}]", math.degrees(o), -10, 10, "deg")
        f = tuple(self.blade_stiffness_factors)
        require(len(f) == 3, f"blade_stiffness_factors needs 3 values (one per blade), got {len(f)}")
        for j, fj in enumerate(f, start=1):
            check_positive(f"blade_stiffness_factors[{j}]", fj)
        check_nonnegative("ice_mass", self.ice_mass, "kg")
        check_choice("generator", self.generator, ("locked", "free"))
        require(self.n_tower_modes in (1, 2), f"n_tower_modes must be 1 or 2, got {self.n_tower_modes!r}")
        object.__setattr__(self, "pitch_offsets", off)
        object.__setattr__(self, "blade_stiffness_factors", tuple(float(x) for x in f))
        object.__setattr__(self, "rotor_speed", float(self.rotor_speed))
        object.__setattr__(self, "pitch", float(self.pitch))
        object.__setattr__(self, "ice_mass", float(self.ice_mass))
        object.__setattr__(self, "gravity", bool(self.gravity))

    @property
    def blade_pitch(self) -> tuple:
        return tuple(self.pitch + o for o in self.pitch_offsets)

    @property
    def is_isotropic(self) -> bool:
        return (self.ice_mass == 0 and len(set(self.pitch_offsets)) == 1
                and len(set(self.blade_stiffness_factors)) == 1)


# ==================================================================================================
class StructuralBasis:
    """Assumed modes and point-mass discretisation of one turbine (independent of the operating point).

    Blade modes: the first two flap and the first edge mode of the non-rotating blade at zero pitch
    (coupled by the structural twist), from :class:`BladeBeam`, scaled to unit tip displacement in
    their dominant direction (so q is a tip deflection in m). Tower modes: the first two fore-aft and
    side-side modes of :class:`TowerBeam` with the rigid rotor-nacelle assembly on top (its mass
    matrix from the same point masses), scaled to unit tower-top displacement.

    ``blade_shapes`` (optional, (n_free, 3) DOF vectors of the blade beam's mesh, columns flap1,
    edge1, flap2) replaces the beam's modes by other assumed shapes, e.g. ElastoDyn's polynomial
    shapes turned by the structural twist for a like-for-like comparison with OpenFAST; their
    stiffness and mass come from the same beam (``S^T K S``, ``S^T M S``, coupled where the shapes
    are not its modes), ``blade_frequencies_hz`` are then the Rayleigh quotients of the diagonal.
    """

    def __init__(self, turbine: TurbineDefinition, n_blade_elements: int = 40, n_tower_elements: int = 30,
                 blade_shapes: np.ndarray | None = None):
        self.turbine = t = turbine
        require(len(set(map(id, t.blades))) == 1 or all(
            np.array_equal(b.mass_per_length, t.blades[0].mass_per_length) for b in t.blades),
            "blades with different structural data are not supported; use blade_stiffness_factors/ice_mass")
        self.blade_beam = bb = BladeBeam(t.blades[0], t.blade_length, t.hub_radius, t.precone, n_blade_elements)
        if blade_shapes is None:
            modes = bb.modes(0.0, 0.0, 6)
            idx = [modes.names.index(n) for n in BLADE_MODE_NAMES]
            self.blade_shapes = modes.shapes[idx].T                     # (n_free, 3)
            self.blade_frequencies_hz = modes.frequencies_hz[idx]
        else:
            shapes = np.asarray(blade_shapes, dtype=float)
            require(shapes.shape == (bb.mesh.n_free, len(BLADE_MODE_NAMES)),
                    f"blade_shapes must have shape ({bb.mesh.n_free}, {len(BLADE_MODE_NAMES)}), got {shapes.shape}")
            self.blade_shapes = shapes
            self.blade_frequencies_hz = np.sqrt(np.einsum("fk,fg,gk->k", shapes, bb.stiffness, shapes)
                                                / np.einsum("fk,fg,gk->k", shapes, bb.mass, shapes)) / (2 * np.pi)
        phi = np.einsum("pif,fk->pik", bb.displacement_basis, self.blade_shapes)  # (ng, 3, 3) pitched frame
        self.blade_phi = phi
        self.blade_point_mass = bb.point_mass
        self.blade_z0 = bb.axis_distance
        self.blade_slope_integrals = bb.mesh.modal_slope_integrals(self.blade_shapes)  # (ng, 3, 3)
        self.blade_modal_stiffness = self.blade_shapes.T @ bb.stiffness @ self.blade_shapes
        self.blade_modal_mass = self.blade_shapes.T @ bb.mass @ self.blade_shapes
        self.blade_damping_ratios = np.array([t.blades[0].flap_damping_ratio[0], t.blades[0].edge_damping_ratio,
                                              t.blades[0].flap_damping_ratio[1]])
        # geometry of the nacelle/shaft (tower-top frame)
        tau = t.shaft_tilt
        self.shaft_axis = np.array([np.cos(tau), 0.0, np.sin(tau)])
        self.r_tilt = rot_y(-tau)
        self.apex = np.array([0.0, 0.0, t.twr2shft]) + t.overhang * self.shaft_axis
        self.hub_centre = self.apex + t.hub_cm * self.shaft_axis
        self.hub_ring_radius = math.sqrt(t.hub_inertia / t.hub_mass) if t.hub_mass > 0 else 0.0
        # tower
        rna = self.rigid_rna_points()
        self.rna_mass = float(rna[0].sum())
        self.tower_beams = {}
        self.tower_modes = {}
        for d in ("fa", "ss"):
            mtop = self.rna_top_mass_matrix(d, *rna)
            tb = TowerBeam(t.tower, t.tower_length, d, mtop, n_tower_elements)
            self.tower_beams[d] = tb
            self.tower_modes[d] = tb.modes(2)
        tm = self.tower_beams["fa"].mesh
        self.tower_z = tm.r
        self.tower_point_mass = self.tower_beams["fa"].point_mass
        self.tower_phi = {d: self.tower_beams[d].mesh.N[0] @ self.tower_modes[d].shapes.T for d in ("fa", "ss")}
        self.tower_slope_integrals = {d: tm.modal_slope_integrals(self.tower_modes[d].shapes.T) for d in ("fa", "ss")}
        nf = tm.n_free
        self.tower_top_value = {d: self.tower_modes[d].shapes[:, nf - 2] for d in ("fa", "ss")}
        self.tower_top_slope = {d: self.tower_modes[d].shapes[:, nf - 1] for d in ("fa", "ss")}
        self.tower_top_slope_integral = {
            d: self.tower_modes[d].shapes @ self.tower_beams[d]._top_gram() @ self.tower_modes[d].shapes.T
            for d in ("fa", "ss")}
        self.tower_modal_stiffness = {
            d: self.tower_modes[d].shapes @ self.tower_beams[d].stiffness @ self.tower_modes[d].shapes.T
            for d in ("fa", "ss")}
        self.tower_damping_ratios = {"fa": np.array(t.tower.fa_damping_ratio), "ss": np.array(t.tower.ss_damping_ratio)}

    def rigid_rna_points(self):
        """Masses (P,) and positions relative to the tower top (P, 3) of the rigid rotor-nacelle
        assembly at azimuth 0, standstill, zero pitch."""
        t = self.turbine
        masses, pos = [t.top_mass], [np.asarray(t.top_mass_cm, dtype=float)]
        for j in range(t.n_blades):
            q = self.r_tilt @ rot_x(2 * np.pi * j / t.n_blades + np.pi) @ rot_y(t.precone)
            y0 = (q @ np.stack([np.zeros_like(self.blade_z0), np.zeros_like(self.blade_z0), self.blade_z0])).T
            masses.append(self.blade_point_mass)
            pos.append(self.apex + y0)
        for h in range(N_HUB_POINTS):
            q = self.r_tilt @ rot_x(2 * np.pi * h / N_HUB_POINTS)
            masses.append(np.array([t.hub_mass / N_HUB_POINTS]))
            pos.append((self.hub_centre + q @ np.array([0, 0, self.hub_ring_radius]))[None, :])
        m = np.concatenate([np.atleast_1d(x) for x in masses])
        p = np.concatenate([np.atleast_2d(x) for x in pos])
        return m, p

    @staticmethod
    def rna_top_mass_matrix(direction: str, masses, positions) -> np.ndarray:
        """2x2 mass matrix of the rigid top body in (top displacement, top slope) of one direction.

        FA: displacement e_x, slope = rotation about y (column e_y x rho);
        SS: displacement e_y, slope = minus the rotation about x (column -e_x x rho).
        """
        if direction == "fa":
            cols = [np.broadcast_to(_EX, positions.shape), np.cross(_EY, positions)]
        else:
            cols = [np.broadcast_to(_EY, positions.shape), -np.cross(_EX, positions)]
        j = np.stack(cols, axis=2)                     # (P, 3, 2)
        return np.einsum("p,pia,pib->ab", masses, j, j)


@functools.lru_cache(maxsize=4)
def structural_basis(turbine: TurbineDefinition) -> StructuralBasis:
    """Cached :class:`StructuralBasis` of a turbine (the beam models take a fraction of a second)."""
    return StructuralBasis(turbine)


# ==================================================================================================
@dataclass(frozen=True, eq=False)
class _PointHessians:
    """Second derivatives ``p_kl[p, x] = d^2 p_x / dq_k dq_l`` of the point positions, kept
    factored: ``L^T H[..., x] L`` of the local-variable Hessians ``local`` H (P, V, V, 3) and
    their mapping L (P, V, n), minus ``e_z s_top`` (tower-top shortening, n x n) and, for points
    with a blade shortening Hessian ``shortening`` S_p (P, n, n), ``axial[p, x] S_p`` (the
    blade-axis direction ``axial`` (P, 3))."""

    local: np.ndarray
    mapping: np.ndarray
    s_top: np.ndarray
    shortening: np.ndarray
    axial: np.ndarray

    def matrices(self) -> np.ndarray:
        """p_kl, (P, 3, n, n)."""
        ls = self.mapping
        pkl = np.swapaxes(ls, 1, 2)[:, None] @ np.moveaxis(self.local, 3, 1) @ ls[:, None]
        pkl[:, 2] -= self.s_top                                  # _EZ s_top: the z component only
        p_n, n = ls.shape[0], ls.shape[-1]
        bent = np.flatnonzero(np.any(self.shortening, axis=(1, 2)))   # points with a shortening Hessian
        if bent.size:  # only the (few) non-zero entries of the shortening Hessians
            sb = self.shortening.reshape(p_n, n * n)[bent]
            cols = np.flatnonzero(np.any(sb, axis=0))
            flat = pkl.reshape(p_n, 3, n * n)
            sel = (bent[:, None, None], np.arange(3)[None, :, None], cols[None, None, :])
            flat[sel] -= self.axial[bent][:, :, None] * sb[:, None, cols]
        return pkl

    def contracted(self, weights: np.ndarray) -> np.ndarray:
        """``sum_p sum_x weights[p, x] p_kl[p, x]`` (n, n) without forming p_kl: the local
        Hessians are contracted first, ``sum_p L_p^T (sum_x w_px H_px) L_p`` as one product."""
        ls = self.mapping
        n = ls.shape[-1]
        g = np.einsum("pabx,px->pab", self.local, weights) @ ls       # (P, V, n)
        k = ls.reshape(-1, n).T @ g.reshape(-1, n)
        k -= weights[:, 2].sum() * self.s_top
        bent = np.flatnonzero(np.any(self.shortening, axis=(1, 2)))
        if bent.size:
            k -= np.tensordot(np.einsum("px,px->p", weights[bent], self.axial[bent]), self.shortening[bent], 1)
        return k


# ==================================================================================================
class TurbineStructure:
    """Linear periodic structural model of the turbine at one operating point (module docstring).

    Generalised coordinates, all in m so that mode amplitudes compare: per blade j = 1..3
    ``flap1_j``, ``edge1_j``, ``flap2_j`` (local names ``flap1``, ``edge1``, ``flap2``; blade tip
    deflection of the mode); inertial ``tower_fa1``, ``tower_fa2``, ``tower_ss1``, ``tower_ss2``
    (largest tower deflection of the mode), ``drivetrain`` (shaft twist, rotor minus generator, as
    arc length at the blade tip: twist in rad = drivetrain / tip_radius) and, with a free
    generator, ``generator`` (generator azimuth perturbation on the low-speed side, same units).
    """

    n_samples = 8  # azimuth samples for the exact Fourier representation (harmonics <= 2)

    def __init__(self, turbine: TurbineDefinition, params: StructuralParameters = StructuralParameters(),
                 basis: StructuralBasis | None = None):
        self.turbine = turbine
        self.params = params
        self.basis = basis if basis is not None else structural_basis(turbine)
        nb = turbine.n_blades
        ntm = params.n_tower_modes
        coords = []
        for j in range(1, nb + 1):
            coords += [Coordinate(f"{n}_{j}", n, j) for n in BLADE_MODE_NAMES]
        self.i_fa = list(range(3 * nb, 3 * nb + ntm))
        self.i_ss = list(range(3 * nb + ntm, 3 * nb + 2 * ntm))
        coords += [Coordinate(f"tower_fa{k + 1}", f"tower_fa{k + 1}") for k in range(ntm)]
        coords += [Coordinate(f"tower_ss{k + 1}", f"tower_ss{k + 1}") for k in range(ntm)]
        self.i_dt = 3 * nb + 2 * ntm
        coords.append(Coordinate("drivetrain", "drivetrain"))
        self.i_gen = None
        if params.generator == "free":
            self.i_gen = self.i_dt + 1
            coords.append(Coordinate("generator", "generator"))
        self.coordinates = tuple(coords)
        self.n = len(coords)
        self._build_points()
        self._build_constant_matrices()
        psi = 2 * np.pi * np.arange(self.n_samples) / self.n_samples
        m, c, k, f = self.direct_matrices(psi)
        self._coef = {name: real_fourier_coefficients(x) for name, x in
                      (("m", m), ("c", c), ("k", k), ("f", f))}

    # ---------------------------------------------------------------------------------------------
    def _build_points(self):
        """Rotor point masses with their mode mappings L (P, 9, n) and second-order Hessians."""
        b, t, p = self.basis, self.turbine, self.params
        n = self.n
        masses, a_list, off, pitch, cone, v0, lmap, sb = [], [], [], [], [], [], [], []
        ng = b.blade_z0.size
        ice = np.zeros(ng)
        if p.ice_mass > 0:
            shape = ice_mass_distribution(b.blade_z0 * np.cos(t.precone), t.tip_radius) * b.blade_beam.mesh.w
            ice = p.ice_mass * shape / shape.sum()
        # local variables: 0 ux, 1 uy, 2 thx, 3 thy, 4 s_t, 5 th_az, 6 dx, 7 dy, 8 s_b
        l_tower = np.zeros((9, n))
        l_tower[0, self.i_fa] = b.tower_top_value["fa"][: len(self.i_fa)]
        l_tower[3, self.i_fa] = b.tower_top_slope["fa"][: len(self.i_fa)]
        l_tower[1, self.i_ss] = b.tower_top_value["ss"][: len(self.i_ss)]
        l_tower[2, self.i_ss] = -b.tower_top_slope["ss"][: len(self.i_ss)]
        l_tower[5, self.i_dt] = 1.0 / t.tip_radius
        if self.i_gen is not None:
            l_tower[5, self.i_gen] = 1.0 / t.tip_radius
        s_top = np.zeros((n, n))
        s_top[np.ix_(self.i_fa, self.i_fa)] = b.tower_top_slope_integral["fa"][: len(self.i_fa), : len(self.i_fa)]
        s_top[np.ix_(self.i_ss, self.i_ss)] = b.tower_top_slope_integral["ss"][: len(self.i_ss), : len(self.i_ss)]
        self.s_top = s_top
        for j in range(t.n_blades):
            mj = b.blade_point_mass + (ice if j == 0 else 0.0)
            lj = np.repeat(l_tower[None], ng, axis=0)
            cols = list(range(3 * j, 3 * j + 3))
            lj[:, 6, cols] = b.blade_phi[:, 0, :]
            lj[:, 7, cols] = b.blade_phi[:, 1, :]
            sbj = np.zeros((ng, n, n))
            sbj[:, 3 * j:3 * j + 3, 3 * j:3 * j + 3] = b.blade_slope_integrals
            masses.append(mj)
            a_list.append(np.repeat(b.apex[None], ng, axis=0))
            off.append(np.full(ng, 2 * np.pi * j / t.n_blades + np.pi))
            pitch.append(np.full(ng, p.blade_pitch[j]))
            cone.append(np.full(ng, t.precone))
            v0.append(np.stack([np.zeros(ng), np.zeros(ng), b.blade_z0], axis=1))
            lmap.append(lj)
            sb.append(sbj)
        nh = N_HUB_POINTS
        masses.append(np.full(nh, t.hub_mass / nh))
        a_list.append(np.repeat(b.hub_centre[None], nh, axis=0))
        off.append(2 * np.pi * np.arange(nh) / nh)
        pitch.append(np.zeros(nh))
        cone.append(np.zeros(nh))
        v0.append(np.tile([0.0, 0.0, b.hub_ring_radius], (nh, 1)))
        lmap.append(np.repeat(l_tower[None], nh, axis=0))
        sb.append(np.zeros((nh, n, n)))
        # nacelle: a rotor-free point (Q = 0)
        masses.append(np.array([t.top_mass]))
        a_list.append(np.asarray(t.top_mass_cm, dtype=float)[None])
        off.append(np.zeros(1))
        pitch.append(np.zeros(1))
        cone.append(np.zeros(1))
        v0.append(np.zeros((1, 3)))
        lmap.append(l_tower[None].copy())
        sb.append(np.zeros((1, n, n)))
        self.pt_mass = np.concatenate(masses)
        self.pt_a = np.concatenate(a_list)
        self.pt_offset = np.concatenate(off)
        self.pt_v0 = np.concatenate(v0)
        self.pt_l = np.concatenate(lmap)
        self.pt_sb = np.concatenate(sb)
        self.pt_rotating = np.ones(self.pt_mass.size, dtype=bool)
        self.pt_rotating[-1] = False
        # constant part of the chain after the azimuth: R_y(cone) R_z(-pitch) v0 and its unit vectors
        rcp = np.einsum("pij,pjk->pik", np.stack([rot_y(c) for c in np.concatenate(cone)]),
                        np.stack([rot_z(-x) for x in np.concatenate(pitch)]))
        self.pt_rcp = rcp
        self.tower_height = t.tower_length

    def _build_constant_matrices(self):
        """Tower self mass and weight, elastic stiffness, structural damping (azimuth independent)."""
        b, p = self.basis, self.params
        n = self.n
        m = np.zeros((n, n))
        k = np.zeros((n, n))
        c = np.zeros((n, n))
        # tower point masses: p = (u_fa(z), u_ss(z), z - s(z))
        for d, idx in (("fa", self.i_fa), ("ss", self.i_ss)):
            nt = len(idx)
            phi = b.tower_phi[d][:, :nt]
            m[np.ix_(idx, idx)] += np.einsum("p,pk,pl->kl", b.tower_point_mass, phi, phi)
            k[np.ix_(idx, idx)] += b.tower_modal_stiffness[d][:nt, :nt]
            if p.gravity:
                s = b.tower_slope_integrals[d][:, :nt, :nt]
                k[np.ix_(idx, idx)] -= GRAVITY * np.einsum("p,pkl->kl", b.tower_point_mass, s)
        for j in range(self.turbine.n_blades):
            sl = slice(3 * j, 3 * j + 3)
            k[sl, sl] += p.blade_stiffness_factors[j] * b.blade_modal_stiffness
        r2 = self.turbine.tip_radius ** 2       # drivetrain coordinates are arc lengths at the tip
        k[self.i_dt, self.i_dt] += self.turbine.drivetrain_stiffness / r2
        if self.i_gen is not None:
            m[self.i_gen, self.i_gen] += self.turbine.generator_inertia_lss / r2
        if p.structural_damping:
            for j in range(self.turbine.n_blades):
                sl = slice(3 * j, 3 * j + 3)
                kk = p.blade_stiffness_factors[j] * np.diag(b.blade_modal_stiffness)
                mm = np.diag(b.blade_modal_mass)
                c[sl, sl] += np.diag(2 * b.blade_damping_ratios * np.sqrt(kk * mm))
            for d, idx in (("fa", self.i_fa), ("ss", self.i_ss)):
                nt = len(idx)
                w = 2 * np.pi * b.tower_modes[d].frequencies_hz[:nt]
                kk = np.diag(b.tower_modal_stiffness[d])[:nt]
                c[idx, idx] += 2 * b.tower_damping_ratios[d][:nt] * kk / w
            c[self.i_dt, self.i_dt] += self.turbine.drivetrain_damping / r2
        self._m_const, self._k_const, self._c_const = m, k, c

    # ---------------------------------------------------------------------------------------------
    def blade_points(self, radius: np.ndarray) -> dict:
        """Massless points on every blade at distances ``radius`` (m) from the apex along the blade
        axis (e.g. aerodynamic sections): the arrays :meth:`point_kinematics` takes, blade-major."""
        b, t, p = self.basis, self.turbine, self.params
        r = np.asarray(radius, dtype=float) - t.hub_radius
        require(np.all((r >= -1e-9) & (r <= t.blade_length + 1e-9)),
                "blade points must lie between the hub and tip radius")
        vals = b.blade_beam.mesh.basis_at(np.clip(r, 0, t.blade_length))    # (2, n_r, n_free)
        phi = np.einsum("drf,fk->rdk", vals, b.blade_shapes)                # (n_r, 2, 3)
        nr, n = r.size, self.n
        out = {k: [] for k in ("a", "offset", "v0", "l", "rcp")}
        base_l = self.pt_l[-1]                                              # tower/drivetrain part
        for j in range(t.n_blades):
            lj = np.repeat(base_l[None], nr, axis=0).copy()
            lj[:, 6, 3 * j:3 * j + 3] = phi[:, 0, :]
            lj[:, 7, 3 * j:3 * j + 3] = phi[:, 1, :]
            out["l"].append(lj)
            out["a"].append(np.repeat(b.apex[None], nr, axis=0))
            out["offset"].append(np.full(nr, 2 * np.pi * j / t.n_blades + np.pi))
            out["v0"].append(np.stack([np.zeros(nr), np.zeros(nr), t.hub_radius + r], axis=1))
            rcp = rot_y(t.precone) @ rot_z(-p.blade_pitch[j])
            out["rcp"].append(np.repeat(rcp[None], nr, axis=0))
        pts = {k: np.concatenate(v) for k, v in out.items()}
        pts["rotating"] = np.ones(nr * t.n_blades, dtype=bool)
        pts["sb"] = np.zeros((nr * t.n_blades, n, n))
        return pts

    def point_kinematics(self, psi: float, points: dict | None = None, hessian: bool = True):
        """Closed-form derivatives of point positions at q = 0, blade-1 azimuth ``psi``.

        ``points``: arrays of :meth:`blade_points` (default: the model's own mass points).
        Returns ``J``, ``J_psi``, ``J_psipsi`` (P, 3, n), ``p_kl`` (P, 3, n, n; None with
        ``hessian=False``), ``y0`` (P, 3) (position relative to the apex), ``y0_psipsi`` (P, 3).
        """
        J, J1, J2, hess, y0, y2 = self._kinematics(psi, points, hessian)
        return J, J1, J2, (None if hess is None else hess.matrices()), y0, y2

    def _kinematics(self, psi: float, points: dict | None = None, hessian: bool = True):
        """:meth:`point_kinematics` with the second derivatives as a :class:`_PointHessians`."""
        b = self.basis
        if points is None:
            points = {"a": self.pt_a, "offset": self.pt_offset, "v0": self.pt_v0, "l": self.pt_l,
                      "rcp": self.pt_rcp, "rotating": self.pt_rotating, "sb": self.pt_sb}
        pt_a, pt_v0, pt_l, pt_sb = points["a"], points["v0"], points["l"], points["sb"]
        rx = rot_x(psi + points["offset"])                         # (P, 3, 3)
        q = b.r_tilt @ rx @ points["rcp"]
        q[~points["rotating"]] = 0.0
        sx = _cross_matrix(b.shaft_axis)
        q1 = sx @ q
        q2 = sx @ q1
        es = b.shaft_axis
        P = q.shape[0]

        def jac_w(qm, a_part):
            y = (qm @ pt_v0[:, :, None])[:, :, 0]
            bb = y + a_part
            jw = np.zeros((P, 3, 9))
            jw[:, :, 2] = np.cross(_EX, bb)
            jw[:, :, 3] = np.cross(_EY, bb)
            jw[:, :, 5] = np.cross(es, y)
            jw[:, :, 6] = qm[:, :, 0]
            jw[:, :, 7] = qm[:, :, 1]
            jw[:, :, 8] = -qm[:, :, 2]
            return jw, y, bb

        jw0, y0, b0 = jac_w(q, pt_a)
        jw0[:, :, 0] = _EX
        jw0[:, :, 1] = _EY
        jw0[:, :, 4] = -_EZ
        jw1, y1, _ = jac_w(q1, 0.0)
        jw2, y2, _ = jac_w(q2, 0.0)
        J = jw0 @ pt_l
        J1 = jw1 @ pt_l
        J2 = jw2 @ pt_l
        if not hessian:
            return J, J1, J2, None, y0, y2
        # Hessian of p in the local variables (only the non-zero blocks)
        hw = np.zeros((P, 9, 9, 3))
        hw[:, 2, 2] = b0 @ (_AX @ _AX).T
        hw[:, 3, 3] = b0 @ (_AY @ _AY).T
        hw[:, 2, 3] = hw[:, 3, 2] = b0 @ (0.5 * (_AX @ _AY + _AY @ _AX)).T
        ey0 = np.cross(es, y0)
        for a_idx, amat in ((2, _AX), (3, _AY)):
            hw[:, a_idx, 5] = hw[:, 5, a_idx] = ey0 @ amat.T
            for c_idx, col in ((6, 0), (7, 1)):
                hw[:, a_idx, c_idx] = hw[:, c_idx, a_idx] = q[:, :, col] @ amat.T
        hw[:, 5, 5] = y0 @ (sx @ sx).T
        for c_idx, col in ((6, 0), (7, 1)):
            hw[:, 5, c_idx] = hw[:, c_idx, 5] = q[:, :, col] @ sx.T
        # over the local variables that have second derivatives (the other rows and columns of
        # hw are zero)
        sub = _HESSIAN_VARIABLES
        hess = _PointHessians(local=hw[:, sub][:, :, sub], mapping=pt_l[:, sub, :], s_top=self.s_top,
                              shortening=pt_sb, axial=q[:, :, 2])
        return J, J1, J2, hess, y0, y2

    def point_matrices(self, psi: float, points=None):
        """Contribution of the point masses ``points`` (indices, default all) to M, C, K, F at one
        azimuth: ``M = sum m J^T J``, ``C = 2 Omega sum m J^T J_psi``,
        ``K = sum m (Omega^2 J^T J_psipsi + p_kl . (p_tt + g e_z))``, ``F = -sum m J^T (p_tt + g e_z)``."""
        om = self.params.rotor_speed
        g = GRAVITY if self.params.gravity else 0.0
        J, J1, J2, hess, y0, y2 = self._kinematics(psi)
        w = self.pt_mass.copy()
        if points is not None:
            keep = np.zeros(w.size, dtype=bool)
            keep[np.asarray(points)] = True
            w[~keep] = 0.0
        acc = om ** 2 * y2 + g * _EZ
        n = J.shape[-1]
        jw = (J * w[:, None, None]).reshape(-1, n).T                # sum over points and x: products
        wacc = (acc * w[:, None]).reshape(-1)
        m = jw @ J.reshape(-1, n)
        c = 2 * om * (jw @ J1.reshape(-1, n))
        k = om ** 2 * (jw @ J2.reshape(-1, n)) + hess.contracted(acc * w[:, None])
        f = -(wacc @ J.reshape(-1, n))
        return m, c, k, f

    def direct_matrices(self, psi):
        """M, C, K (each (P, n, n)) and the steady load F (P, n) evaluated point by point.

        The tower's own weight gives no first-order load (tower points move horizontally)."""
        psi = np.atleast_1d(np.asarray(psi, dtype=float))
        out = [np.zeros((psi.size, self.n, self.n)) for _ in range(3)] + [np.zeros((psi.size, self.n))]
        const = (self._m_const, self._c_const, self._k_const, 0.0)
        for i, ps in enumerate(psi):
            for o, x, c0 in zip(out, self.point_matrices(ps), const):
                o[i] = x + c0
        return tuple(out)

    def _evaluate(self, name: str, psi):
        coef = self._coef[name]
        psi = np.atleast_1d(np.asarray(psi, dtype=float))
        nh = coef.shape[0]
        harm = np.arange(nh)
        e = np.exp(1j * np.outer(psi, harm))                      # (P, nh)
        wts = np.full(nh, 2.0)
        wts[0] = 1.0
        if self.n_samples % 2 == 0:
            wts[-1] = 1.0
        return np.real(np.tensordot(e * wts, coef, axes=(1, 0)))

    def mck(self, psi):
        """(M, C, K) at blade-1 azimuths psi (rad, shape (P,)), each (P, n, n), SI units."""
        return self._evaluate("m", psi), self._evaluate("c", psi), self._evaluate("k", psi)

    def deflection_coriolis(self, q) -> np.ndarray:
        r"""Coriolis coupling of the blade coordinates about deflected blades ``q`` (P, n), (P, n, n),
        N s/m: the gyroscopic damping matrix to add to C when linearising about a deflected state.

        A blade point p shortens radially by ``s_p = q_j^T S_p q_j / 2`` (S_p the slope integrals
        of the foreshortening, :meth:`HermiteBeamMesh.modal_slope_integrals`); about a deflection
        q0 its radial velocity is ``-(b_p . q') e_s``, ``b_p = S_p q0``, and the Coriolis force
        ``2 m_p Omega (b_p . q') t`` (t = n x e_s, the direction of rotation) does work on the
        blade's modes through their displacement along t, ``a_p = t . P_p``; the reciprocal force
        of the tangential velocity acts through the shortening. Both together:

        .. math:: C_d = C_1 - C_1^T, \qquad C_1 = -2\Omega \sum_p m_p\, a_p b_p^T

        per blade (rotor frame of the beam, precone and pitch included), zero about the undeformed
        blade; the linear Coriolis matrix of :meth:`BladeBeam.rotating_matrices` is the part
        independent of q0. The flap deflection of the NREL 5-MW at 8 m/s (about 3.2 m at the tip)
        makes it a flap-edge coupling of the order of the aerodynamic one. Not included: its work
        on the drivetrain and tower coordinates (the tangential motion of the whole rotor), the
        stiffness terms linear in q0 (higher order in the slopes), and in a periodic steady state
        the Coriolis force of the steady motion itself (``-C_d(q0) q0'``, quadratic in it) and its
        derivative in q (the reference coupling of the tests includes both: the dampings agree)."""
        q = np.atleast_2d(np.asarray(q, dtype=float))
        b = self.basis
        bb = b.blade_beam
        t = self.turbine
        om = self.params.rotor_speed
        k = b.blade_shapes.shape[1]
        out = np.zeros((q.shape[0], self.n, self.n))
        for j in range(t.n_blades):
            rcp = rot_y(t.precone) @ rot_z(-self.params.blade_pitch[j])     # pitched -> rotor frame
            tang = np.cross([1.0, 0.0, 0.0], rcp @ np.array([0.0, 0.0, 1.0]))
            a = np.einsum("i,ij,pjk->pk", tang, rcp, b.blade_phi)                   # (ng, K)
            sl = slice(k * j, k * (j + 1))
            bq = np.einsum("pkl,ql->qpk", b.blade_slope_integrals, q[:, sl])          # (P, ng, K)
            c1 = -2 * om * np.einsum("p,pk,qpl->qkl", bb.point_mass, a, bq)
            out[:, sl, sl] = c1 - np.swapaxes(c1, 1, 2)
        return out

    def steady_load(self, psi) -> np.ndarray:
        """Generalised steady structural load F(psi) (gravity and centrifugal), (P, n)."""
        return self._evaluate("f", psi)

    def system(self, name: str = "turbine") -> PeriodicSystem:
        """The engine's periodic system of the structural model."""
        p = self.params
        sys_ = second_order_system(
            name, self.coordinates, p.rotor_speed, self.turbine.n_blades, self.mck,
            parameters={"rotor_speed": p.rotor_speed, "pitch_deg": math.degrees(p.pitch),
                        "gravity": p.gravity, "ice_mass": p.ice_mass, "generator": p.generator,
                        "pitch_offsets_deg": [math.degrees(x) for x in p.pitch_offsets],
                        "blade_stiffness_factors": list(p.blade_stiffness_factors),
                        "aero": False, "isotropic": p.is_isotropic})
        return sys_

    def labelling(self) -> Labelling:
        """Mode labels of the structure: the OpenFAST vocabulary (``1st flap BW``, ``tower FA``)."""
        return Labelling(labeler=openfast_labeler)
