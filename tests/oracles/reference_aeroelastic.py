"""Independent reference implementation of the aeroelastic turbine, for cross-checks.

The engine's aeroelastic model is :mod:`engine.models.turbine.aeroelastic` / :mod:`engine.models.turbine.model`.
This module couples the same structure (:mod:`engine.models.turbine.structure`) and strip
aerodynamics (:mod:`engine.models.turbine.aero`) with separate code (different kinematics of the sections: the exact
Jacobians of massless points at the aerodynamic stations; a first-order state-space Newton), so
that the two can be compared on thrust, power, steady deflections and aeroelastic damping.

State ``x = [q, q', f]``: structural coordinates (m), their rates (m/s) and one Oye separation
state per blade section with an airfoil (local names ``f1``, ``f2``, ... per blade; absent with
``dynamic_stall=False``, the quasi-steady model). Equations (azimuth psi = Omega t):

.. math::
    M(\\psi) q'' + C(\\psi) q' + K(\\psi) q = F(\\psi) + Q_a(q, q', f, \\psi), \\qquad
    f' = g(q, q', f, \\psi)

with the generalised aerodynamic force ``Q_a = sum_k J_k^T f_k dr_k`` (virtual work of the section
forces through the section Jacobians J_k of the structure) and the section velocity
``v_k = Omega dp_k/dpsi + J_k q' + Omega J_k,psi q``. The section frame turns with the tower-top
rotation and the drivetrain twist; induced velocities are frozen at the rigid-rotor BEM values; the
wind is evaluated at the undeformed section positions.

Periodic steady state (METHODS.md, "Periodic steady state by finite differences"): m equal steps
over one revolution, ``(x_{i+1} - x_i)/h = (r(x_i) + r(x_{i+1}))/2`` cyclic, solved by Newton with
the numerical Jacobian. Linearisation about it: structural matrices analytic, aerodynamic
derivatives by central differences (1e-5 m, 1e-4 m/s, 1e-4 for f), sampled on the same grid and
interpolated in azimuth by their Fourier series.
"""
from __future__ import annotations

import dataclasses
import functools
import math
from dataclasses import dataclass

import numpy as np
import scipy.sparse
import scipy.sparse.linalg

from engine.core.system import Coordinate, PeriodicSystem, State
from engine.core.validation import check_choice, check_finite, check_range, require
from engine.models.turbine.aero import load_aero_rotor, steady_bem
from engine.models.turbine.aero.geometry import chord_axis as _chord_axis
from engine.models.turbine.aero.geometry import rotor_frames
from engine.models.turbine.aero.inflow import free_wind
from engine.models.turbine.aero.section import integrate_rotor_loads, section_loads
from engine.models.turbine.definition import TurbineDefinition, load_turbine
from engine.models.turbine.structure import StructuralParameters, TurbineStructure, structural_basis

__all__ = ["OperatingConditions", "AeroelasticTurbine", "SteadyState", "default_turbine", "default_rotor"]

PERTURBATION = {"position": 1e-5, "velocity": 1e-4, "separation": 1e-4}


@functools.lru_cache(maxsize=1)
def default_turbine() -> TurbineDefinition:
    return load_turbine()


@functools.lru_cache(maxsize=1)
def default_rotor():
    return load_aero_rotor(turbine=default_turbine())


@dataclass(frozen=True)
class OperatingConditions:
    """Operating point and options of the aeroelastic model.

    Attributes
    ----------
    wind_speed : float
        Hub-height wind speed, m/s, in [0, 50].
    rpm : float
        Rotor speed, rev/min, in [0, 30].
    pitch_deg : float
        Collective pitch, deg, in [-10, 90].
    shear_exponent : float
        Power-law shear exponent in [0, 1].
    yaw_error_deg : float
        deg, in [-45, 45].
    ice_mass : float
        kg on blade 1 (>= 0).
    gravity, aero, dynamic_stall : bool
        Gravity on/off; aerodynamics on/off (structure only); Oye states (else quasi-steady).
    generator : {"locked", "free"}
    pitch_offsets_deg : tuple of 3 float
    blade_stiffness_factors : tuple of 3 float
    n_azimuths : int
        Steps per revolution of the periodic steady state (multiple of 3, >= 12).
    """

    wind_speed: float = 8.0
    rpm: float = 9.1311
    pitch_deg: float = 0.0
    shear_exponent: float = 0.0
    yaw_error_deg: float = 0.0
    ice_mass: float = 0.0
    gravity: bool = True
    aero: bool = True
    dynamic_stall: bool = True
    generator: str = "locked"
    pitch_offsets_deg: tuple = (0.0, 0.0, 0.0)
    blade_stiffness_factors: tuple = (1.0, 1.0, 1.0)
    n_azimuths: int = 36

    def __post_init__(self):
        check_range("wind_speed", self.wind_speed, 0.0, 50.0, "m/s")
        check_range("rpm", self.rpm, 0.0, 30.0, "rpm")
        check_range("pitch", self.pitch_deg, -10.0, 90.0, "deg")
        check_range("shear_exponent", self.shear_exponent, 0.0, 1.0)
        check_range("yaw_error", self.yaw_error_deg, -45.0, 45.0, "deg")
        check_finite("ice_mass", self.ice_mass)
        require(self.ice_mass >= 0, f"ice_mass must be >= 0 kg, got {self.ice_mass!r}")
        check_choice("generator", self.generator, ("locked", "free"))
        require(int(self.n_azimuths) % 3 == 0 and self.n_azimuths >= 12,
                f"n_azimuths must be a multiple of 3 and >= 12, got {self.n_azimuths!r}")

    @property
    def rotor_speed(self) -> float:
        return self.rpm * math.pi / 30.0

    def structural_parameters(self) -> StructuralParameters:
        return StructuralParameters(
            rotor_speed=self.rotor_speed, pitch=math.radians(self.pitch_deg),
            pitch_offsets=tuple(math.radians(x) for x in self.pitch_offsets_deg),
            blade_stiffness_factors=tuple(self.blade_stiffness_factors), ice_mass=self.ice_mass,
            gravity=self.gravity, generator=self.generator)

    @property
    def is_isotropic(self) -> bool:
        return (self.shear_exponent == 0 and self.yaw_error_deg == 0 and not self.gravity
                and self.structural_parameters().is_isotropic)


@dataclass(frozen=True)
class SteadyState:
    """Periodic steady state over one revolution (blade-1 azimuth grid).

    Attributes
    ----------
    azimuth : ndarray (m,)
        rad.
    states : ndarray (m, N)
        x = [q, q', f] at the grid points.
    thrust, torque, power : float
        Azimuth-averaged aerodynamic rotor thrust along the shaft (N), torque (N m), power (W).
    tip_flapwise, tip_edgewise : ndarray (m,)
        Blade-1 tip deflection out of the rotor plane (downwind +) and in plane (+ in the direction
        of rotation), m.
    residual : float
        Max-norm of the finite-difference equations at the solution, relative to the largest term.
    iterations : int
        Newton iterations.
    """

    azimuth: np.ndarray
    states: np.ndarray
    thrust: float
    torque: float
    power: float
    tip_flapwise: np.ndarray
    tip_edgewise: np.ndarray
    residual: float
    iterations: int


class AeroelasticTurbine:
    """Aeroelastic model at one operating point (module docstring)."""

    def __init__(self, conditions: OperatingConditions = OperatingConditions(), turbine=None, rotor=None):
        self.conditions = c = conditions
        self.turbine = t = turbine if turbine is not None else default_turbine()
        self.structure = s = TurbineStructure(t, c.structural_parameters(), structural_basis(t))
        self.n = s.n
        self.m = int(c.n_azimuths)
        self.azimuth = 2 * np.pi * np.arange(self.m) / self.m
        om = c.rotor_speed
        mck = s.mck(self.azimuth)
        self._m, self._c, self._k = mck
        self._f = s.steady_load(self.azimuth)
        self._minv = np.linalg.inv(self._m)
        self._coriolis_setup()
        self.aero = bool(c.aero)
        self.n_f = 0
        if not self.aero:
            return
        self.rotor = r = rotor if rotor is not None else default_rotor()
        nb, ns = t.n_blades, r.n_sections
        self.ds_sections = np.flatnonzero(r.has_dynamic_stall) if c.dynamic_stall else np.array([], dtype=int)
        self.n_f = nb * self.ds_sections.size
        pts = s.blade_points(r.radius)
        self.sections = np.tile(np.arange(ns), nb)
        self.bem = steady_bem(r, c.wind_speed, c.rpm, c.pitch_deg, shear_exponent=c.shear_exponent,
                              yaw_error_deg=c.yaw_error_deg, azimuths=self.azimuth)
        es = s.basis.shaft_axis
        jac, jac1, y0 = [], [], []
        for psi in self.azimuth:
            J, J1, _, _, y, _ = s.point_kinematics(psi, pts)
            jac.append(J)
            jac1.append(J1)
            y0.append(y)
        self.J = np.array(jac)                       # (m, Ps, 3, n)
        self.J1 = np.array(jac1)
        y0 = np.array(y0)                            # (m, Ps, 3) from the apex
        self.rigid_velocity = om * np.cross(es, y0)
        apex = np.array([0.0, 0.0, t.tower_length]) + s.basis.apex
        self.apex = apex
        self.position = apex + y0
        self.wind = free_wind(self.position[..., 2], c.wind_speed, c.shear_exponent, r.reference_height,
                              math.radians(c.yaw_error_deg))
        # blade j at grid index i has azimuth index (i + j m / B) mod m
        idx = (np.arange(self.m)[:, None] + np.arange(nb)[None, :] * (self.m // nb)) % self.m  # (m, B)
        from engine.models.turbine.aero.section import frozen_induced_velocity
        ind = frozen_induced_velocity(r, self.bem)   # (m, ns, 3) at blade azimuth
        self.induced = ind[idx].reshape(self.m, nb * ns, 3)
        fr = rotor_frames(self.azimuth[idx].ravel(), r.shaft_tilt, r.precone)
        pitch = np.radians(c.pitch_deg + np.asarray(c.pitch_offsets_deg))       # (B,)
        theta = r.twist[None, None, :] + pitch[None, :, None]                  # (1, B, ns)
        tang = fr.tangential.reshape(self.m, nb, 1, 3)
        cone = fr.cone_normal.reshape(self.m, nb, 1, 3)
        self.chord0 = _chord_axis(tang, cone, np.broadcast_to(theta, (self.m, nb, ns))).reshape(self.m, nb * ns, 3)
        self.span0 = np.broadcast_to(fr.span.reshape(self.m, nb, 1, 3), (self.m, nb, ns, 3)).reshape(self.m, nb * ns, 3)
        # rigid rotation of the section frame by the coordinates: dtheta = L2 q e_x + L3 q e_y + L5 q e_s
        lrow = s.pt_l[-1]
        self.rotation_map = (lrow[2][:, None] * np.eye(3)[0] + lrow[3][:, None] * np.eye(3)[1]
                             + lrow[5][:, None] * es[None, :])                # (n, 3)
        self.width = np.tile(r.width, nb)

    # ---------------------------------------------------------------------------------------------
    @property
    def n_states(self) -> int:
        return 2 * self.n + self.n_f

    def _split(self, x):
        n = self.n
        return x[..., :n], x[..., n:2 * n], x[..., 2 * n:]

    def aero_terms(self, x):
        """Generalised aerodynamic force (m, K, n) and separation rates (m, K, n_f) for states
        ``x`` of shape (m, K, N) (K states per grid point)."""
        if not self.aero:
            z = np.zeros(x.shape[:2] + (self.n,))
            return z, np.zeros(x.shape[:2] + (0,))
        q, v, f = self._split(x)
        om = self.conditions.rotor_speed
        vel = (self.rigid_velocity[:, None] + np.einsum("mpxk,mKk->mKpx", self.J, v)
               + om * np.einsum("mpxk,mKk->mKpx", self.J1, q))
        dth = q @ self.rotation_map                                      # (m, K, 3)
        chord = self.chord0[:, None] + np.cross(dth[:, :, None, :], self.chord0[:, None])
        span = self.span0[:, None] + np.cross(dth[:, :, None, :], self.span0[:, None])
        nb, ns = self.turbine.n_blades, self.rotor.n_sections
        sep = None
        if self.conditions.dynamic_stall:
            sep = np.full(x.shape[:2] + (nb, ns), np.nan)      # NaN: quasi-steady sections
            sep[..., self.ds_sections] = f.reshape(x.shape[:2] + (nb, self.ds_sections.size))
            sep = sep.reshape(x.shape[:2] + (nb * ns,))
        loads = section_loads(self.rotor, self.wind[:, None], self.induced[:, None], vel, chord, span,
                              separation=sep, sections=self.sections)
        qa = np.einsum("mpxk,mKpx->mKk", self.J, loads.force * self.width[:, None])
        rate = np.zeros(x.shape[:2] + (0,))
        if self.conditions.dynamic_stall:
            rate = loads.separation_rate.reshape(x.shape[:2] + (nb, ns))[..., self.ds_sections]
            rate = rate.reshape(x.shape[:2] + (self.n_f,))
        return qa, rate

    def _coriolis_setup(self):
        """Rotor-frame displacement of the blade points per mode (beam convention: rotation about
        +x, blade along z before cone and pitch), span axes and point masses, for
        :meth:`_shortening_coriolis`."""
        b = self.structure.basis
        t = self.turbine
        c = self.conditions
        pitch = np.radians(c.pitch_deg + np.asarray(c.pitch_offsets_deg))
        self._cor_p, self._cor_es = [], []
        for j in range(t.n_blades):
            cp, sp = math.cos(pitch[j]), math.sin(pitch[j])
            cc, sc = math.cos(t.precone), math.sin(t.precone)
            rcp = np.array([[cc, 0, sc], [0, 1, 0], [-sc, 0, cc]]) @ np.array([[cp, sp, 0], [-sp, cp, 0], [0, 0, 1]])
            self._cor_p.append(np.einsum("ij,pjk->pik", rcp, b.blade_phi))        # (ng, 3, K)
            self._cor_es.append(rcp[:, 2])
        self._cor_mass = b.blade_point_mass
        self._cor_slopes = b.blade_slope_integrals                                 # (ng, K, K)

    def _shortening_coriolis(self, q, v):
        """Coriolis force of the radially shortened blades beyond the structure's linear Coriolis
        matrix, (..., n): each blade point moves by ``P q - s(q) e_s`` with the shortening
        ``s = q^T S_p q / 2``, so its Jacobian is ``J(q) = P - e_s (S_p q)^T`` and the Coriolis
        force ``-2 Omega sum_p m_p J^T (e_x x J q')``; minus the same at q = 0."""
        om = self.conditions.rotor_speed
        k = self._cor_slopes.shape[1]
        out = np.zeros(q.shape)
        ex = np.array([1.0, 0.0, 0.0])
        for j, (p, es) in enumerate(zip(self._cor_p, self._cor_es)):
            sl = slice(k * j, k * (j + 1))
            bq = np.einsum("pkl,...l->...pk", self._cor_slopes, q[..., sl])       # (..., ng, K)
            u0 = np.einsum("pik,...k->...pi", p, v[..., sl])                        # P q'
            ds = np.einsum("...pk,...k->...p", bq, v[..., sl])                      # s'
            full = u0 - ds[..., None] * es                                          # J q'
            f_full = np.cross(ex, full)
            f_lin = np.cross(ex, u0)
            m = self._cor_mass[:, None]
            gen = (np.einsum("pik,...pi->...k", p * m[..., None], f_full - f_lin)
                   - np.einsum("...pk,...p->...k", bq * m, f_full @ es))
            out[..., sl] = -2 * om * gen
        return out

    def rhs(self, x):
        """x' for states (m, K, N) at the grid points (nonlinear aerodynamics and the Coriolis force
        of the shortened blades)."""
        q, v, f = self._split(x)
        qa, rate = self.aero_terms(x)
        force = self._f[:, None] + qa - np.einsum("mij,mKj->mKi", self._c, v) - np.einsum("mij,mKj->mKi", self._k, q)
        force = force + self._shortening_coriolis(q, v)
        acc = np.einsum("mij,mKj->mKi", self._minv, force)
        return np.concatenate([v, acc, rate], axis=-1)

    def _steps(self):
        n = self.n
        return np.r_[np.full(n, PERTURBATION["position"]), np.full(n, PERTURBATION["velocity"]),
                     np.full(self.n_f, PERTURBATION["separation"])]

    def jacobian(self, x, scale: float = 1.0):
        """A_i = d x'/d x at states x (m, N) by central differences (structural part exact), (m, N, N)."""
        nst = self.n_states
        h = self._steps() * scale
        pert = np.concatenate([np.diag(h), -np.diag(h)])              # (2N, N)
        xs = x[:, None, :] + pert[None]                               # (m, 2N, N)
        r = self.rhs(xs)
        d = (r[:, :nst] - r[:, nst:]) / (2 * h)[None, :, None]        # (m, N(pert), N(out))
        return np.transpose(d, (0, 2, 1))

    # ---------------------------------------------------------------------------------------------
    def _initial_state(self):
        x = np.zeros((self.m, self.n_states))
        if self.aero and self.n_f:
            nb = self.turbine.n_blades
            idx = (np.arange(self.m)[:, None] + np.arange(nb)[None, :] * (self.m // nb)) % self.m
            fst = self.bem.f_static[idx][..., self.ds_sections]        # (m, B, nds)
            x[:, 2 * self.n:] = fst.reshape(self.m, -1)
        for _ in range(3):        # quasi-static deflection under the loads
            qa, _ = self.aero_terms(x[:, None])
            x[:, :self.n] = np.linalg.solve(self._k, (self._f + qa[:, 0])[..., None])[..., 0]
        return x

    def steady_state(self, tol: float = 1e-9, max_iterations: int = 20) -> SteadyState:
        """Periodic steady state by finite differences and Newton (module docstring)."""
        m, nst = self.m, self.n_states
        om = self.conditions.rotor_speed
        require(om > 0, "the periodic steady state needs rpm > 0")
        h = (2 * np.pi / m) / om
        x = self._initial_state()
        eye = scipy.sparse.identity(nst, format="csr")
        nxt = (np.arange(m) + 1) % m
        it = 0
        for it in range(1, max_iterations + 1):
            r = self.rhs(x[:, None])[:, 0]
            res = (x[nxt] - x) / h - 0.5 * (r + r[nxt])
            a = self.jacobian(x)
            blocks = [[None] * m for _ in range(m)]
            for i in range(m):
                blocks[i][i] = scipy.sparse.csr_matrix(-eye / h - 0.5 * a[i])
                blocks[i][nxt[i]] = scipy.sparse.csr_matrix(eye / h - 0.5 * a[nxt[i]]) + (
                    blocks[i][nxt[i]] if blocks[i][nxt[i]] is not None else 0)
            jac = scipy.sparse.bmat(blocks, format="csc")
            dx = scipy.sparse.linalg.spsolve(jac, -res.ravel()).reshape(m, nst)
            x = x + dx
            if np.max(np.abs(dx)) < tol * max(1.0, np.max(np.abs(x))):
                break
        r = self.rhs(x[:, None])[:, 0]
        res = (x[nxt] - x) / h - 0.5 * (r + r[nxt])
        scale = max(np.max(np.abs(x[nxt] - x)) / h, np.max(np.abs(r)), 1e-30)
        thrust, torque = self._rotor_loads(x)
        flap, edge = self._tip_deflection(x)
        return SteadyState(self.azimuth.copy(), x, thrust, torque, torque * om, flap, edge,
                           float(np.max(np.abs(res)) / scale), it)

    def _rotor_loads(self, x):
        if not self.aero:
            return 0.0, 0.0
        q, v, f = self._split(x[:, None])
        om = self.conditions.rotor_speed
        nb, ns = self.turbine.n_blades, self.rotor.n_sections
        vel = (self.rigid_velocity[:, None] + np.einsum("mpxk,mKk->mKpx", self.J, v)
               + om * np.einsum("mpxk,mKk->mKpx", self.J1, q))
        # recompute forces (same as aero_terms) for the rotor-load integration
        dth = q @ self.rotation_map
        chord = self.chord0[:, None] + np.cross(dth[:, :, None, :], self.chord0[:, None])
        span = self.span0[:, None] + np.cross(dth[:, :, None, :], self.span0[:, None])
        sep = None
        if self.conditions.dynamic_stall:
            sep = np.full((self.m, 1, nb, ns), np.nan)
            sep[..., self.ds_sections] = f.reshape(self.m, 1, nb, self.ds_sections.size)
            sep = sep.reshape(self.m, 1, nb * ns)
        loads = section_loads(self.rotor, self.wind[:, None], self.induced[:, None], vel, chord, span,
                              separation=sep, sections=self.sections)
        shaft = self.structure.basis.shaft_axis
        th, tq = [], []
        for i in range(self.m):
            rl = integrate_rotor_loads(self.rotor, loads.force[i, 0].reshape(nb, ns, 3),
                                       self.position[i].reshape(nb, ns, 3), self.apex, shaft)
            th.append(rl.thrust)
            tq.append(rl.torque)
        return float(np.mean(th)), float(np.mean(tq))

    def _tip_deflection(self, x):
        b = self.structure.basis
        t = self.turbine
        tip = b.blade_beam.mesh.basis_at([t.blade_length])[:, 0, :] @ b.blade_shapes     # (2, 3)
        q1 = x[:, 0:3]
        d = q1 @ tip.T                                                  # (m, 2) pitched frame
        beta = math.radians(self.conditions.pitch_deg + self.conditions.pitch_offsets_deg[0])
        # pitched frame -> coned blade frame: R_z(-beta); y_b points against the rotation
        c, s = math.cos(beta), math.sin(beta)
        out_of_plane = c * d[:, 0] + s * d[:, 1]
        in_plane = -s * d[:, 0] + c * d[:, 1]
        return out_of_plane, -in_plane

    # ---------------------------------------------------------------------------------------------
    def linear_system(self, steady: SteadyState | None = None, name: str = "turbine") -> PeriodicSystem:
        """Linearised periodic system about the steady state (module docstring)."""
        c = self.conditions
        if steady is None and self.aero:
            steady = self.steady_state()
        if steady is None:
            return dataclasses.replace(self.structure.system(name), parameters=self._parameters(None))
        a = self.jacobian(steady.states)                              # (m, N, N)
        coef = np.fft.rfft(a, axis=0) / self.m
        mh = self.m

        def state_matrix(psi):
            psi = np.atleast_1d(np.asarray(psi, dtype=float))
            nh = coef.shape[0]
            w = np.full(nh, 2.0)
            w[0] = 1.0
            if mh % 2 == 0:
                w[-1] = 1.0
            e = np.exp(1j * np.outer(psi, np.arange(nh))) * w
            return np.real(np.tensordot(e, coef, axes=(1, 0)))

        coords = self.structure.coordinates
        states = tuple(State(co, 0) for co in coords) + tuple(State(co, 1) for co in coords)
        nb = self.turbine.n_blades
        for j in range(1, nb + 1):
            for k in self.ds_sections:
                states += (State(Coordinate(f"f{k + 1}_{j}", f"f{k + 1}", j), None),)
        return PeriodicSystem(name=name, states=states, rotor_speed=c.rotor_speed, n_blades=nb,
                              state_matrix_function=state_matrix, parameters=self._parameters(steady))

    def _parameters(self, steady):
        c = self.conditions
        p = {"wind_speed": c.wind_speed, "rpm": c.rpm, "pitch_deg": c.pitch_deg,
             "shear_exponent": c.shear_exponent, "yaw_error_deg": c.yaw_error_deg, "ice_mass": c.ice_mass,
             "gravity": c.gravity, "aero": c.aero, "dynamic_stall": c.dynamic_stall, "generator": c.generator}
        if steady is not None:
            p.update({"thrust": steady.thrust, "torque": steady.torque, "power": steady.power,
                      "steady_residual": steady.residual})
        return p
