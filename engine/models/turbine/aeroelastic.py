"""Aeroelastic coupling (structure + aerodynamics); the structural model is :mod:`.structure` alone.

Couples :class:`engine.models.turbine.structure.TurbineStructure` (assumed-modes equations, linear in the
generalised coordinates q about the undeformed rotor) with the strip-theory loads of
:mod:`engine.models.turbine.aero` (frozen steady BEM induction, Oye separation states).

Kinematics of the aerodynamic sections (blade j, section k at distance r_k from the apex along the
coned blade axis), first order in q like the structural model:

.. math::
    \\mathbf x_{jk} = \\mathbf x^0_{jk}(\\psi) + J_{jk}(\\psi) q, \\qquad
    \\mathbf v_{jk} = \\Omega\\, \\mathbf n \\times \\mathbf x^0_{jk} + J_{jk} \\dot q
                     + \\Omega\\, J_{jk,\\psi} q, \\qquad
    E_{jk} = R(G^r q)\\, S(G^e_{jk} q)\\, E^0_{jk}

``J`` and ``J_psi = dJ/dpsi`` are the structure's point Jacobians of the blade mass points
(:meth:`TurbineStructure.point_kinematics`) interpolated linearly in radius to the sections,
continued linearly to the root and tip nodes beyond the first and last mass points (exact for
the rigid-body columns, which are linear in r). ``G`` is the Jacobian of the small rotation of
the section frame: tower-top rotations about the inertial x and y axes, the drivetrain twist
about the shaft axis n, and the blade bending slopes, ``omega_b = -u_y' x_p + u_x' y_p`` in the
pitched blade frame (x_p out of plane, y_p towards the trailing edge); consistency
``dJ/dr = G x e_s`` is checked in the tests. The rigid frames are those of
:mod:`engine.models.turbine.aero.geometry` (the same rotation chain as the structure).

The section frame ``E`` (axes chord normal, chord, span) is turned as ElastoDyn turns it
(:mod:`engine.models.turbine.aero.geometry`, "Deflected sections"): the rigid rotation of the
rotor ``G^r q`` (tower top, drivetrain twist; exact rotation R) after the bending rotation
``G^e q = (G - G^r) q`` as one finite rotation S (about that vector by the arctangent of its
length, ElastoDyn's SmllRotTrans), the blade's no-pitch frame by the rigid rotation alone. The
aerodynamic axes are those of the deflected section (default) or AeroDyn 15's
(``AeroConditions.section_axes = "aerodyn"``: out-of-plane curve kept, in-plane live sweep
dropped, twist from the 1-2-3 Euler angles,
:func:`engine.models.turbine.aero.geometry.aerodyn_section_axes`). (Turning each axis by the
linearised rotation ``e + (G q) x e`` and re-orthogonalising the chord would be off a rigid
rotation at second order in the slopes, and the NREL 5-MW's thrust above rated 0.1-0.35 % higher.
With AeroDyn's axes the flexible rotor carries less thrust than the rigid one, as in OpenFAST:
tests/models/turbine/test_openfast_steady_loads.py.)

Section loads (force f and pitching moment m e_s per unit length, separation rate) come from
:func:`engine.models.turbine.aero.section_loads` with the free wind at the section height and the frozen
induced velocity of the steady BEM at the blade's azimuth. Generalised aerodynamic force (virtual
work with the same Jacobians):

.. math:: Q_a = \\sum_{j,k} \\Delta r_k \\left(J_{jk}^T \\mathbf f_{jk} + G_{jk}^T m_{jk} \\mathbf e_{s,jk}\\right)

Equations of motion (first-order state ``y = (q, q', f)``, f the Oye states of the sections with
lift on every blade; none for the quasi-steady option):

.. math::
    M(\\psi) \\ddot q + C(\\psi) \\dot q + K(\\psi) q = F_s(\\psi) + Q_a(\\psi, q, \\dot q, f), \\qquad
    \\dot f = g(\\psi, q, \\dot q, f)

with M, C, K, F_s the structure's matrices and steady (gravity/centrifugal) load. Not modelled:
aerodynamic geometric stiffness from the second-order kinematics (loads acting through the
Hessian of the positions), torsion, aerodynamic centre offsets, unsteady induction.

Linearisation (MODELS.md section 3): the loads of each section depend on q, q', f only through its
local inputs (position, velocity, frame rotation, f). Their derivatives are taken by central
differences of those local inputs, vectorised over all sections, blades and azimuths
(perturbations 1e-5 m, 1e-4 m/s, 1e-6 rad, 1e-4 by default, times ``perturbation_scale``), and
chained with the Jacobians:

.. math::
    \\frac{\\partial Q_a}{\\partial q} = \\sum \\Delta r\\, Y^T D X_q,\\quad
    X_q = \\begin{bmatrix} J \\\\ \\Omega J_\\psi \\\\ G \\end{bmatrix},\\quad
    Y = \\begin{bmatrix} J \\\\ G \\end{bmatrix}

(D the 6 x 9 matrix of force/moment-vector derivatives per section), likewise for q' (input
Jacobian ``(0, J, 0)``) and f. The rotation input is the bending rotation (``G^e``); the rigid
rotation ``G^r q`` turns the section and its no-pitch frame together, and its derivative follows
from the rotation equivariance of the loads (:meth:`AeroelasticModel._derivatives`).
"""
from __future__ import annotations

import functools
import math
from dataclasses import dataclass

import numpy as np

from engine.core.units import rad_s_to_rpm
from engine.core.fourier import real_fourier_coefficients, real_fourier_evaluate
from engine.core.system import Coordinate, State
from engine.core.validation import check_choice, check_range, require
from engine.models.turbine.aero import AeroRotor, free_wind, rotor_frames, section_loads, steady_bem
from engine.models.turbine.aero.geometry import aerodyn_section_axes, cross_matrix, small_rotation
from engine.models.turbine.aero.geometry import chord_axis as _chord_axis
from engine.models.turbine.structure import TurbineStructure

__all__ = ["AeroConditions", "SectionKinematics", "KinematicsSample", "AeroelasticModel",
           "AeroTerms", "PERTURBATIONS"]

#: default central-difference perturbations of the section inputs (MODELS.md section 3)
PERTURBATIONS = {"position": 1e-5, "velocity": 1e-4, "rotation": 1e-6, "separation": 1e-4}


# ==================================================================================================
@dataclass(frozen=True)
class AeroConditions:
    """Inflow of the aeroelastic model.

    Attributes
    ----------
    wind_speed : float
        Hub-height wind speed V_H, m/s, in [0, 100].
    shear_exponent : float
        Power-law exponent a in [0, 1] (V = V_H (z/z_H)^a).
    yaw_error : float
        Yaw error, rad, in [-pi/2, pi/2].
    dynamic_stall : bool
        Oye separation states (True) or quasi-steady lift (False).
    perturbation_scale : float
        Factor on :data:`PERTURBATIONS` (for the step-size insensitivity checks).
    section_axes : str
        Aerodynamic axes of a deflected section: "exact" (the plane normal to the deflected span
        axis and the deflected chord, strip theory) or "aerodyn" (AeroDyn 15's: out-of-plane
        curve kept, in-plane live sweep dropped, twist from the 1-2-3 Euler angles;
        :func:`engine.models.turbine.aero.geometry.aerodyn_section_axes`). Identical for the
        undeflected rotor; they differ at second order in the bending slopes (module docstring).
    inflow_follows_tower_top : bool
        Fold the steady tower-top rotation into the inflow direction: the aerodynamic inputs of
        the steady state do not see the static tilt/roll of the tower top (equivalently, the wind
        is aligned with the statically deflected shaft); perturbations of the tower rotation act
        in full. With zero shaft tilt, no shear, no yaw and no gravity this makes the steady state
        constant in the blade frames and the linear system exactly isotropic.
    """

    wind_speed: float
    shear_exponent: float = 0.0
    yaw_error: float = 0.0
    dynamic_stall: bool = True
    perturbation_scale: float = 1.0
    inflow_follows_tower_top: bool = False
    section_axes: str = "exact"

    def __post_init__(self):
        check_range("wind_speed", self.wind_speed, 0.0, 100.0, "m/s")
        check_range("shear_exponent", self.shear_exponent, 0.0, 1.0)
        check_range("yaw_error", self.yaw_error, -math.pi / 2, math.pi / 2, "rad")
        check_range("perturbation_scale", self.perturbation_scale, 1e-3, 1e3)
        check_choice("section_axes", self.section_axes, ("exact", "aerodyn"))


# ==================================================================================================
@dataclass(frozen=True)
class KinematicsSample:
    """Section kinematics at P azimuths; shapes (P, B, S, ...), S aerodynamic sections.

    Attributes
    ----------
    position : (P, B, S, 3)
        Undeformed section positions relative to the rotor apex, m (inertial axes).
    velocity : (P, B, S, 3)
        Rigid-rotation velocity Omega n x position, m/s.
    jacobian, jacobian_psi, rotation_jacobian : (P, B, S, 3, n)
        J (m per unit q), dJ/dpsi, G (rad per unit q).
    span_axis, chord_axis, cone_normal, tangential : (P, B, S, 3)
        Undeformed unit vectors (pitch and twist in the chord axis).
    blade_azimuth : (P, B)
        psi_j = psi + 2 pi (j - 1) / B, rad.
    section_frame, nopitch_frame : (P, B, S, 3, 3)
        Undeformed row frames (e_c x e_s, e_c, e_s) of the section and (e_x, -t, e_s) of the
        blade's coned, unpitched frame.
    """

    position: np.ndarray
    velocity: np.ndarray
    jacobian: np.ndarray
    jacobian_psi: np.ndarray
    rotation_jacobian: np.ndarray
    span_axis: np.ndarray
    chord_axis: np.ndarray
    cone_normal: np.ndarray
    tangential: np.ndarray
    blade_azimuth: np.ndarray
    section_frame: np.ndarray
    nopitch_frame: np.ndarray


class SectionKinematics:
    """Jacobians of the aerodynamic sections from the structural model (module docstring).

    J and J_psi of the structure's blade points are trigonometric polynomials of degree 1 in the
    azimuth (one rotation by psi in the chain, Jacobians at q = 0); they are sampled at
    ``n_samples`` >= 3 azimuths and interpolated exactly by their Fourier series (checked off the
    grid in the tests).
    """

    def __init__(self, structure: TurbineStructure, rotor: AeroRotor, n_samples: int = 4):
        self.structure = structure
        self.rotor = rotor
        b = structure.basis
        t = structure.turbine
        nb = t.n_blades
        self.n_blades = nb
        self.n = structure.n
        require(abs(rotor.shaft_tilt - t.shaft_tilt) < 1e-12 and abs(rotor.precone - t.precone) < 1e-12,
                "aerodynamic rotor and structure must have the same shaft tilt and precone")
        z0 = np.asarray(b.blade_z0, dtype=float)             # blade points: distance from the apex
        ng = z0.size
        require(structure.pt_mass.size >= nb * ng, "unexpected point layout of the structural model")
        r = np.asarray(rotor.radius, dtype=float)
        # linear interpolation matrix from the blade points to the sections (rows sum to 1),
        # extrapolated linearly to the root and tip nodes outside the first and last points
        self.interp = _linear_interpolation_matrix(z0, r)                             # (S, ng)
        self.radius = r
        # bending slopes of the blade modes at the sections (pitched frame x, y), per unit q
        mesh = b.blade_beam.mesh
        slope_pts = np.stack([mesh.D1[0] @ b.blade_shapes, mesh.D1[1] @ b.blade_shapes], axis=1)  # (ng, 2, 3)
        self.slopes = np.einsum("sp,pdk->sdk", self.interp, slope_pts)                # (S, 2, 3 modes)
        self.n_blade_modes = b.blade_shapes.shape[1]
        # rigid-body rotations of the rotor (same for every point): rows thx, thy, theta_az of the
        # structure's local-variable map
        lmap = structure.pt_l[0]
        self.rigid_rotation = np.zeros((3, self.n))
        shaft = np.array([math.cos(t.shaft_tilt), 0.0, math.sin(t.shaft_tilt)])
        self.shaft = shaft
        self.rigid_rotation += np.outer([1.0, 0.0, 0.0], lmap[2])
        self.rigid_rotation += np.outer([0.0, 1.0, 0.0], lmap[3])
        self.rigid_rotation += np.outer(shaft, lmap[5])
        # rotation of the tower top alone (no drivetrain twist): rotates the whole rotor
        self.tower_rotation = np.outer([1.0, 0.0, 0.0], lmap[2]) + np.outer([0.0, 1.0, 0.0], lmap[3])
        self.blade_pitch = np.asarray(structure.params.blade_pitch, dtype=float)
        # samples of the structure's point Jacobians
        self.n_samples = int(n_samples)
        psi_s = 2 * np.pi * np.arange(self.n_samples) / self.n_samples
        js, j1s = [], []
        for ps in psi_s:
            jac, jac_psi = structure.point_kinematics(float(ps), hessian=False)[:2]
            js.append(np.stack([np.einsum("sp,pxk->sxk", self.interp, jac[j * ng:(j + 1) * ng])
                                for j in range(nb)]))
            j1s.append(np.stack([np.einsum("sp,pxk->sxk", self.interp, jac_psi[j * ng:(j + 1) * ng])
                                 for j in range(nb)]))
        self._coef_j = real_fourier_coefficients(np.array(js))      # (H, B, S, 3, n)
        self._coef_j1 = real_fourier_coefficients(np.array(j1s))

    def tower_rotation_parts(self, kin: KinematicsSample):
        """Contributions of the tower-top rotation to J, J_psi and G (P, B, S, 3, n): the rotor
        turned about the apex by theta = G_t q, ``theta x y0``, ``theta x (n x y0)``, ``theta``."""
        g_t = self.tower_rotation                                                     # (3, n)
        y0 = kin.position
        dy0 = np.cross(self.shaft, y0)
        jr = np.cross(g_t.T[None, None, None, :, :], y0[..., None, :], axis=-1)     # (P, B, S, n, 3)
        jr1 = np.cross(g_t.T[None, None, None, :, :], dy0[..., None, :], axis=-1)
        gr = np.broadcast_to(g_t, y0.shape[:3] + g_t.shape)
        return np.swapaxes(jr, -1, -2), np.swapaxes(jr1, -1, -2), gr

    def at(self, psi) -> KinematicsSample:
        """Kinematics at blade-1 azimuths ``psi`` (rad, shape (P,))."""
        psi = np.atleast_1d(np.asarray(psi, dtype=float))
        rot = self.rotor
        nb, s_n, n = self.n_blades, self.radius.size, self.n
        psij = psi[:, None] + 2 * np.pi * np.arange(nb)[None, :] / nb               # (P, B)
        fr = rotor_frames(psij.ravel(), rot.shaft_tilt, rot.precone)
        shp = psij.shape + (1, 3)
        e_s = np.broadcast_to(fr.span.reshape(shp), psij.shape + (s_n, 3))
        e_x = np.broadcast_to(fr.cone_normal.reshape(shp), e_s.shape)
        tang = np.broadcast_to(fr.tangential.reshape(shp), e_s.shape)
        beta = self.blade_pitch[None, :, None]                                       # (1, B, 1)
        theta = rot.twist[None, None, :] + beta
        e_c = _chord_axis(tang, e_x, np.broadcast_to(theta, e_s.shape[:-1]))
        position = self.radius[None, None, :, None] * e_s
        velocity = self.structure.params.rotor_speed * np.cross(self.shaft, position)
        jac = real_fourier_evaluate(self._coef_j, self.n_samples, psi)
        jac_psi = real_fourier_evaluate(self._coef_j1, self.n_samples, psi)
        # rotation Jacobian: rigid rotations + bending slopes in the pitched frame
        cb, sb = np.cos(beta)[..., None], np.sin(beta)[..., None]
        x_p = cb * e_x + sb * tang
        y_p = sb * e_x - cb * tang
        g = np.broadcast_to(self.rigid_rotation, psij.shape + (s_n, 3, n)).copy()
        k_m = self.n_blade_modes
        omega_b = (-x_p[..., None] * self.slopes[None, None, :, 1, None, :]
                   + y_p[..., None] * self.slopes[None, None, :, 0, None, :])        # (P, B, S, 3, k)
        for j in range(nb):
            g[:, j, :, :, j * k_m:(j + 1) * k_m] += omega_b[:, j]
        e_s, e_x, tang = (np.ascontiguousarray(v) for v in (e_s, e_x, tang))
        return KinematicsSample(position=position, velocity=velocity, jacobian=jac, jacobian_psi=jac_psi,
                                rotation_jacobian=g, span_axis=e_s, chord_axis=e_c, cone_normal=e_x,
                                tangential=tang, blade_azimuth=psij,
                                section_frame=np.stack([np.cross(e_c, e_s), e_c, e_s], axis=-2),
                                nopitch_frame=np.stack([e_x, -tang, e_s], axis=-2))


def _linear_interpolation_matrix(x, xi):
    """Matrix W (len(xi), len(x)) with W @ f = the piecewise-linear interpolant of f(x) at xi,
    continued linearly beyond the first and last intervals (rows sum to 1; exact for f linear)."""
    x = np.asarray(x, dtype=float)
    xi = np.asarray(xi, dtype=float)
    k = np.clip(np.searchsorted(x, xi) - 1, 0, x.size - 2)
    t = (xi - x[k]) / (x[k + 1] - x[k])
    w = np.zeros((xi.size, x.size))
    rows = np.arange(xi.size)
    w[rows, k] = 1.0 - t
    w[rows, k + 1] = t
    return w


def _left_jacobian(phi):
    """Left Jacobian of the rotation group at rotation vectors phi (..., 3): R(phi + d) =
    R(J_l d) R(phi) to first order in d, J_l = I + (1 - cos t)/t^2 [phi x] + (t - sin t)/t^3 [phi x]^2."""
    t = np.linalg.norm(phi, axis=-1)[..., None, None]
    small = t < 1e-4
    ts = np.where(small, 1.0, t)
    a = np.where(small, 0.5 - t ** 2 / 24.0, (1.0 - np.cos(ts)) / ts ** 2)
    b = np.where(small, 1.0 / 6.0 - t ** 2 / 120.0, (ts - np.sin(ts)) / ts ** 3)
    k = cross_matrix(phi)
    return np.eye(3) + a * k + b * (k @ k)


@functools.lru_cache(maxsize=8)
def _section_kinematics(structure: TurbineStructure, rotor: AeroRotor) -> SectionKinematics:
    """:class:`SectionKinematics` once per (structure, rotor) pair (keyed by identity; the
    structural models are shared per process, engine.models.turbine.model)."""
    return SectionKinematics(structure, rotor)


# ==================================================================================================
@dataclass(frozen=True)
class AeroTerms:
    """Aerodynamic terms at P azimuths (generalised, in the structure's coordinates).

    Attributes
    ----------
    force : (P, n)
        Q_a, generalised aerodynamic force (N for coordinates in m).
    separation_rate : (P, nf)
        df/dt of the separation states, 1/s.
    section_force : (P, B, S, 3)
        Section forces per unit length, N/m, inertial.
    section_position : (P, B, S, 3)
        Deformed section positions relative to the undeformed apex, m.
    loads : SectionLoads
        Full section-load result at the state (angles of attack, coefficients, ...).
    d_force_q, d_force_qdot : (P, n, n) or None
        dQ_a/dq, dQ_a/dq'.
    d_force_f : (P, n, nf) or None
    d_rate_q, d_rate_qdot : (P, nf, n) or None
    d_rate_f : (P, nf, nf) or None (diagonal)
    """

    force: np.ndarray
    separation_rate: np.ndarray
    section_force: np.ndarray
    section_position: np.ndarray
    loads: object
    d_force_q: np.ndarray = None
    d_force_qdot: np.ndarray = None
    d_force_f: np.ndarray = None
    d_rate_q: np.ndarray = None
    d_rate_qdot: np.ndarray = None
    d_rate_f: np.ndarray = None


#: azimuth grids whose kinematic terms an AeroelasticModel keeps (:meth:`AeroelasticModel._azimuth_terms`)
_AZIMUTH_CACHE_SIZE = 4


@dataclass(frozen=True)
class _AzimuthTerms:
    """Azimuth-only terms of :meth:`AeroelasticModel.aero_terms` at P azimuths: the kinematics,
    the input Jacobians ``xq`` (P, B, S, 9, n) of (position, velocity, rotation), the undeformed
    inputs ``x0`` (P, B, S, 9), the virtual-work projection ``yproj`` (P, B, S, 6, n), the frozen
    induced velocity (P, B, S, 3), m/s, and the tower-top rotation part ``xr`` of ``xq`` (None
    unless the inflow follows the tower top)."""

    kinematics: KinematicsSample
    xq: np.ndarray
    x0: np.ndarray
    yproj: np.ndarray
    induced: np.ndarray
    xr: np.ndarray | None


class AeroelasticModel:
    """Nonlinear aeroelastic equations of the turbine at one operating point (module docstring).

    Parameters
    ----------
    structure : TurbineStructure
        Structural model (rotor speed, pitch, gravity, anisotropy in its parameters). The generator
        must be "locked" (no generator torque model to balance the aerodynamic torque).
    rotor : AeroRotor
        Aerodynamic rotor with the same tilt and precone as the structure.
    conditions : AeroConditions
    n_bem_azimuths : int, optional
        Azimuths of the steady BEM (frozen induction, Fourier-interpolated); default 1 for an
        axisymmetric inflow, else 36.
    """

    def __init__(self, structure: TurbineStructure, rotor: AeroRotor, conditions: AeroConditions,
                 n_bem_azimuths: int | None = None):
        p = structure.params
        require(p.generator == "locked", "the aeroelastic model needs generator='locked' "
                                         "(there is no generator torque to balance the aerodynamic torque)")
        require(p.rotor_speed > 0, f"the aerodynamic model needs a rotor speed > 0 (got "
                                   f"{p.rotor_speed:g} rad/s); use the structure-only model at standstill")
        self.structure = structure
        self.rotor = rotor
        self.conditions = conditions
        self.rotor_speed = p.rotor_speed
        self.n_blades = nb = structure.turbine.n_blades
        self.n = structure.n
        self.kinematics = _section_kinematics(structure, rotor)
        self.axisymmetric_inflow = (conditions.shear_exponent == 0.0 and conditions.yaw_error == 0.0
                                    and rotor.shaft_tilt == 0.0)
        n_az = n_bem_azimuths or (1 if self.axisymmetric_inflow else 36)
        psi_b = 2 * np.pi * np.arange(n_az) / n_az
        rpm = rad_s_to_rpm(p.rotor_speed)
        self.bem = steady_bem(rotor, conditions.wind_speed, rpm, math.degrees(float(np.mean(p.blade_pitch))),
                              shear_exponent=conditions.shear_exponent,
                              yaw_error_deg=math.degrees(conditions.yaw_error), azimuths=psi_b)
        self._n_bem = n_az
        self._coef_ind = real_fourier_coefficients(np.stack([self.bem.axial_induced_velocity,
                                                        self.bem.tangential_induced_velocity], axis=-1))
        self._coef_fst = real_fourier_coefficients(self.bem.f_static)
        s_n = rotor.n_sections
        self.ds_sections = (np.flatnonzero(rotor.has_dynamic_stall) if conditions.dynamic_stall
                            else np.zeros(0, dtype=int))
        self.n_ds = self.ds_sections.size
        self.nf = nb * self.n_ds
        self.n_states = 2 * self.n + self.nf
        coords = structure.coordinates
        sep = tuple(State(Coordinate(f"f_s{k + 1:02d}_{j}", f"f_s{k + 1:02d}", j), None)
                    for j in range(1, nb + 1) for k in self.ds_sections)
        self.states = tuple(State(c, 0) for c in coords) + tuple(State(c, 1) for c in coords) + sep
        self._ds_mask = np.zeros(s_n, dtype=bool)
        self._ds_mask[self.ds_sections] = True
        scale = conditions.perturbation_scale
        self.perturbations = {k: v * scale for k, v in PERTURBATIONS.items()}
        self._azimuth_cache = {}

    # ---------------------------------------------------------------------------------------------
    def induced_velocity(self, kin: KinematicsSample) -> np.ndarray:
        """Frozen induced velocity (P, B, S, 3) at the blade azimuths of ``kin``, m/s."""
        ind = real_fourier_evaluate(self._coef_ind, self._n_bem, kin.blade_azimuth.ravel())
        ind = ind.reshape(kin.blade_azimuth.shape + ind.shape[1:])                   # (P, B, S, 2)
        return -ind[..., 0, None] * kin.cone_normal - ind[..., 1, None] * kin.tangential

    def static_separation(self, psi) -> np.ndarray:
        """BEM f_st of the separation states at azimuths psi, (P, nf) (initial guesses)."""
        psi = np.atleast_1d(np.asarray(psi, dtype=float))
        psij = psi[:, None] + 2 * np.pi * np.arange(self.n_blades) / self.n_blades
        f = real_fourier_evaluate(self._coef_fst, self._n_bem, psij.ravel()).reshape(psij.shape + (-1,))
        return f[:, :, self.ds_sections].reshape(psi.size, self.nf)

    def split(self, y):
        """``(q, q', f)`` views of states ``y`` (P, N)."""
        n = self.n
        return y[:, :n], y[:, n:2 * n], y[:, 2 * n:]

    def _section_axes(self, kin, rot, rig):
        """Span and chord axes (..., 3) of the sections (any leading shape over (P, B, S)): the
        section frame turned by the bending rotation ``rot`` then by the rigid rotation ``rig`` of
        the rotor (broadcastable, e.g. (P, 1, 1, 3)), the no-pitch frame by ``rig`` alone;
        AeroDyn's axes of the section (``conditions.section_axes``)."""
        r_rig = small_rotation(rig, angle="exact")
        section = kin.section_frame @ np.swapaxes(r_rig @ small_rotation(rot), -1, -2)
        if self.conditions.section_axes == "aerodyn":
            return aerodyn_section_axes(section, kin.nopitch_frame @ np.swapaxes(r_rig, -1, -2))
        return section[..., 2, :], section[..., 1, :]

    def _section_outputs(self, induced, pos, vel, f, axes):
        """Section loads for local inputs (any leading shape over (P, B, S)): position, velocity,
        Oye state, and the span and chord ``axes`` of :meth:`_section_axes`; returns the outputs
        (..., 7) = (force (3), moment vector m e_s (3), df/dt) and the SectionLoads."""
        c = self.conditions
        rotor = self.rotor
        wind = free_wind(rotor.hub_height + pos[..., 2], c.wind_speed, c.shear_exponent,
                         rotor.reference_height, c.yaw_error)
        e_s, e_c = axes
        loads = section_loads(rotor, wind, induced, vel, e_c, e_s,
                              separation=None if f is None else f)
        out = np.concatenate([loads.force, loads.moment[..., None] * e_s,
                              loads.separation_rate[..., None]], axis=-1)
        return out, loads

    def _azimuth_terms(self, psi: np.ndarray) -> "_AzimuthTerms":
        """What :meth:`aero_terms` needs that depends on the azimuths alone (kinematics, input
        Jacobians, induced velocity), kept for the last few azimuth grids: the Newton iterations
        of the steady state and the linearisation evaluate the same grid many times."""
        key = psi.tobytes()
        hit = self._azimuth_cache.get(key)
        if hit is not None:
            return hit
        kin = self.kinematics.at(psi)
        om = self.rotor_speed
        # input Jacobians of (position, velocity, bending rotation) with respect to q (the rigid
        # rotation of the rotor, kinematics.rigid_rotation, is an input of its own)
        bending = kin.rotation_jacobian - self.kinematics.rigid_rotation
        xq = np.concatenate([kin.jacobian, om * kin.jacobian_psi, bending], axis=3)  # (P, B, S, 9, n)
        x0 = np.concatenate([kin.position, kin.velocity, np.zeros_like(kin.position)], axis=-1)
        yproj = np.concatenate([kin.jacobian, kin.rotation_jacobian], axis=3)                   # (P, B, S, 6, n)
        xr = None
        if self.conditions.inflow_follows_tower_top:
            jr, jr1, gr = self.kinematics.tower_rotation_parts(kin)
            xr = np.concatenate([jr, om * jr1, np.zeros_like(gr)], axis=3)   # rotation: in the rigid input
        terms = _AzimuthTerms(kinematics=kin, xq=xq, x0=x0, yproj=yproj, induced=self.induced_velocity(kin), xr=xr)
        for a in (xq, x0, yproj, terms.induced, xr, *vars(kin).values()):
            if isinstance(a, np.ndarray):
                a.flags.writeable = False   # shared by every later call on this grid
        if len(self._azimuth_cache) >= _AZIMUTH_CACHE_SIZE:
            self._azimuth_cache.pop(next(iter(self._azimuth_cache)))
        self._azimuth_cache[key] = terms
        return terms

    def forget_azimuth_terms(self):
        """Drop the kept azimuth-only terms (a few MB per grid; once the linear system is built
        they are rarely needed again)."""
        self._azimuth_cache.clear()

    def aero_terms(self, psi, y, derivatives: bool = False, tower_reference=None) -> AeroTerms:
        """Generalised aerodynamic force and separation rates at states ``y`` (P, N) and azimuths
        ``psi`` (P,); with ``derivatives`` also their Jacobians (module docstring).

        With ``conditions.inflow_follows_tower_top`` the rotation of the tower top is removed from
        the aerodynamic inputs (not from the virtual work): entirely when ``tower_reference`` is
        None (steady-state equations), or only its steady part ``tower_reference`` (coordinates
        (n,)) for the linearisation.
        """
        psi = np.atleast_1d(np.asarray(psi, dtype=float))
        y = np.atleast_2d(np.asarray(y, dtype=float))
        require(y.shape == (psi.size, self.n_states), f"states must have shape ({psi.size}, {self.n_states})")
        geo = self._azimuth_terms(psi)
        kin, xq, x0, yproj, induced, xr = geo.kinematics, geo.xq, geo.x0, geo.yproj, geo.induced, geo.xr
        q, qd, fs = self.split(y)
        nb, s_n = self.n_blades, self.rotor.n_sections
        jac = kin.jacobian
        inputs = x0 + np.einsum("pbsik,pk->pbsi", xq, q)
        inputs[..., 3:6] += np.einsum("pbsxk,pk->pbsx", jac, qd)
        rig_jac = self.kinematics.rigid_rotation                                   # (3, n)
        rig = q @ rig_jac.T
        if xr is not None:
            g_t = self.kinematics.tower_rotation
            if tower_reference is None:
                xq = xq - xr
                rig_jac = rig_jac - g_t
                q_ref = q
            else:
                q_ref = np.broadcast_to(np.asarray(tower_reference, dtype=float), q.shape)
            inputs = inputs - np.einsum("pbsik,pk->pbsi", xr, q_ref)
            rig = rig - q_ref @ g_t.T
        rig = rig[:, None, None, :]
        pos, vel, rot = inputs[..., :3], inputs[..., 3:6], inputs[..., 6:]
        if self.conditions.dynamic_stall:
            f = np.full((psi.size, nb, s_n), np.nan)          # NaN: quasi-steady, no state
            f[:, :, self.ds_sections] = fs.reshape(psi.size, nb, self.n_ds)
        else:
            f = None
        axes = self._section_axes(kin, rot, rig)
        out, loads = self._section_outputs(induced, pos, vel, f, axes)
        w = self.rotor.width
        force = np.einsum("s,pbsik,pbsi->pk", w, yproj, out[..., :6])
        rate = out[..., 6][:, :, self.ds_sections].reshape(psi.size, self.nf)
        terms = dict(force=force, separation_rate=rate, section_force=out[..., :3], section_position=pos,
                     loads=loads)
        if derivatives:
            terms.update(self._derivatives(kin, induced, pos, vel, rot, f, xq, yproj, out, rig, rig_jac, axes))
        return AeroTerms(**terms)

    def _derivatives(self, kin, induced, pos, vel, rot, f, xq, yproj, base, rig, rig_jac, axes):
        """Derivatives of the section outputs in the local inputs (position, velocity, bending
        rotation, f, rigid rotation ``rig`` (P, 1, 1, 3)), chained with the input Jacobians ``xq``
        (P, B, S, 9, n) and ``rig_jac`` (3, n) and the virtual-work projection ``yproj``
        (P, B, S, 6, n); ``base`` are the outputs at the unperturbed inputs, ``axes`` the section
        axes there (:meth:`_section_axes`).

        Central differences in the velocity and the rotation (12 perturbed inputs, evaluated in
        one vectorised call with a leading axis of perturbations). The others follow exactly from
        the structure of the loads: the position enters only through the free wind at the
        section's height, ``w = V(z) + v_ind - v``, so d/dx = d/dy = 0 and
        ``d/dz = -(d/dv) dV/dz`` with ``dV/dz = a V(z) / z`` (power-law shear); the outputs are
        linear in f (lift and separation rate, module docstring), so one forward difference is
        exact to round-off. The rigid rotation turns the section and its no-pitch frame together,
        so by the rotation equivariance of the loads a left rotation eps of both acts like the
        opposite rotation of the relative air velocity W = V + v_ind - v:
        ``d out / d eps = eps x out + (d out / d v) (eps x W)`` (no eps x term for df/dt), with
        ``eps = J_l(rig) d rig`` (left Jacobian of the rotation group)."""
        h = self.perturbations
        steps = np.array([h["velocity"]] * 3 + [h["rotation"]] * 3)
        # perturbation k = 2 i (+) and 2 i + 1 (-) of input i (velocity 0-2, rotation 3-5)
        delta = np.zeros((12, 6))
        delta[0::2] = np.diag(steps)
        delta[1::2] = -np.diag(steps)
        stacked = np.concatenate([vel, rot], axis=-1)[None] + delta[:, None, None, None, :]
        ff = None if f is None else np.broadcast_to(f, (12,) + f.shape)
        if f is not None:  # one more input: f + h_f at the unperturbed velocity and rotation
            stacked = np.concatenate([stacked, np.concatenate([vel, rot], axis=-1)[None]])
            ff = np.concatenate([ff, f[None] + h["separation"]])
        # only the 6 rotation perturbations turn the sections: their axes are computed for those
        # alone (index 1..6), the velocity and f perturbations take the unperturbed ones (index 0)
        turned = self._section_axes(kin, stacked[6:12, ..., 3:], rig)
        which = np.array([0] * 6 + list(range(1, 7)) + [0] * (stacked.shape[0] - 12))
        pert_axes = tuple(np.concatenate([a[None], t])[which] for a, t in zip(axes, turned))
        out = self._section_outputs(induced, pos, stacked[..., :3], ff, pert_axes)[0]
        n_in = 10 if f is not None else 9
        d = np.zeros(pos.shape[:3] + (7, n_in))
        d[..., 3:9] = np.moveaxis((out[0:12:2] - out[1:12:2]) / (2 * steps[:, None, None, None, None]), 0, -1)
        if f is not None:
            d[..., 9] = (out[12] - base) / h["separation"]
        c = self.conditions
        if c.shear_exponent != 0.0:
            z = self.rotor.hub_height + pos[..., 2]
            dwind = free_wind(z, c.wind_speed, c.shear_exponent, self.rotor.reference_height,
                              c.yaw_error) * (c.shear_exponent / z)[..., None]          # dV/dz
            d[..., 2] = -(d[..., 3:6] @ dwind[..., None])[..., 0]
        # rigid rotation (docstring): e (P, B, S, 7, 3)
        wind = free_wind(self.rotor.hub_height + pos[..., 2], c.wind_speed, c.shear_exponent,
                         self.rotor.reference_height, c.yaw_error)
        e = -d[..., 3:6] @ cross_matrix(wind + induced - vel)
        e[..., 0:3, :] -= cross_matrix(base[..., 0:3])
        e[..., 3:6, :] -= cross_matrix(base[..., 3:6])
        e = (e @ _left_jacobian(rig)) @ rig_jac                                      # (P, B, S, 7, n)
        jac = kin.jacobian                                      # velocity input Jacobian for q'
        w = self.rotor.width
        yw = yproj * w[None, None, :, None, None]
        p_n = pos.shape[0]
        d_f = d[..., :6, :9]
        n, nf = self.n, self.nf
        ywr = yw.reshape(p_n, -1, n).transpose(0, 2, 1)                              # (P, n, B S 6)
        dq = ywr @ (d_f @ xq + e[..., :6, :]).reshape(p_n, -1, n)
        dqd = ywr @ (d_f[..., 3:6] @ jac).reshape(p_n, -1, n)
        ds = self.ds_sections
        out = dict(d_force_q=dq, d_force_qdot=dqd)
        if f is not None:
            col = (d[..., None, :6, 9] @ yw)[..., 0, :]                              # (P, B, S, n)
            dfo = col[:, :, ds, :].reshape(p_n, nf, n)
            out["d_force_f"] = np.swapaxes(dfo, 1, 2)
            rq = ((d[..., None, 6, :9] @ xq)[..., 0, :] + e[..., 6, :])[:, :, ds, :].reshape(p_n, nf, n)
            rqd = (d[..., None, 6, 3:6] @ jac)[..., 0, :][:, :, ds, :].reshape(p_n, nf, n)
            rf = d[..., 6, 9][:, :, ds].reshape(p_n, nf)
            out.update(d_rate_q=rq, d_rate_qdot=rqd, d_rate_f=rf[:, :, None] * np.eye(nf)[None])
        else:
            out.update(d_force_f=np.zeros((p_n, n, 0)), d_rate_q=np.zeros((p_n, 0, n)),
                       d_rate_qdot=np.zeros((p_n, 0, n)), d_rate_f=np.zeros((p_n, 0, 0)))
        return out

    # ---------------------------------------------------------------------------------------------
    def derivative(self, psi, y) -> np.ndarray:
        """Right-hand side y' = F(psi, y) of the nonlinear equations (P, N), 1/s units of y."""
        psi = np.atleast_1d(np.asarray(psi, dtype=float))
        y = np.atleast_2d(np.asarray(y, dtype=float))
        q, qd, _ = self.split(y)
        m, c, k = self.structure.mck(psi)
        fs = self.structure.steady_load(psi)
        a = self.aero_terms(psi, y)
        rhs = fs + a.force - np.einsum("pij,pj->pi", c, qd) - np.einsum("pij,pj->pi", k, q)
        qdd = np.linalg.solve(m, rhs[..., None])[..., 0]
        return np.concatenate([qd, qdd, a.separation_rate], axis=1)

    def state_matrix_from_terms(self, m, c, k, terms: AeroTerms) -> np.ndarray:
        """A = dF/dy (P, N, N) from structural matrices and aerodynamic derivatives."""
        n, nf = self.n, self.nf
        p_n = m.shape[0]
        a = np.zeros((p_n, self.n_states, self.n_states))
        a[:, :n, n:2 * n] = np.eye(n)
        rhs = np.concatenate([terms.d_force_q - k, terms.d_force_qdot - c, terms.d_force_f], axis=2)
        a[:, n:2 * n, :] = np.linalg.solve(m, rhs)
        if nf:
            a[:, 2 * n:, :n] = terms.d_rate_q
            a[:, 2 * n:, n:2 * n] = terms.d_rate_qdot
            a[:, 2 * n:, 2 * n:] = terms.d_rate_f
        return a

    def jacobian(self, psi, y) -> np.ndarray:
        """dF/dy at (psi, y): the linearised state matrix, (P, N, N), 1/s."""
        psi = np.atleast_1d(np.asarray(psi, dtype=float))
        m, c, k = self.structure.mck(psi)
        return self.state_matrix_from_terms(m, c, k, self.aero_terms(psi, y, derivatives=True))

    def tip_deflection(self, q) -> np.ndarray:
        """Blade-tip deflections (P, B, 2): out of the rotor plane (downwind, "flap") and in plane
        towards the trailing edge against the rotation ("edge"), m, from the blade coordinates."""
        b = self.structure.basis
        shapes = b.blade_shapes                         # (n_free, 3): last node (u_x, u_x', u_y, u_y')
        tip = np.stack([shapes[-4], shapes[-2]])        # (2, 3) pitched-frame x, y per unit q
        q = np.atleast_2d(q)
        km = self.kinematics.n_blade_modes
        out = np.empty((q.shape[0], self.n_blades, 2))
        for j in range(self.n_blades):
            d = q[:, j * km:(j + 1) * km] @ tip.T       # (P, 2) pitched frame
            be = self.kinematics.blade_pitch[j]
            out[:, j, 0] = d[:, 0] * math.cos(be) + d[:, 1] * math.sin(be)
            out[:, j, 1] = -d[:, 0] * math.sin(be) + d[:, 1] * math.cos(be)
        return out
