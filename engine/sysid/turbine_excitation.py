"""Point-force excitation of the linearised aeroelastic turbine about its steady state.

External point forces (blade-tip forces flapwise/edgewise on each blade, a force on the tower top
fore-aft/side-side) enter the equations of motion as generalised forces by virtual work with the
structure's point Jacobians at q = 0 (:meth:`engine.models.turbine.structure.TurbineStructure.point_kinematics`),

.. math:: Q(\\psi) = \\sum_p J_p(\\psi)^T \\mathbf F_p(\\psi), \\qquad
          \\dot x = A(\\psi) x + b(\\psi)\\, u(t), \\quad
          b(\\psi) = \\begin{bmatrix} 0 \\\\ M^{-1}(\\psi)\\, Q(\\psi) \\\\ 0 \\end{bmatrix}

(position rows 0, velocity rows ``M^-1 Q``, first-order Oye separation states 0; M the structural
mass matrix, the only one multiplying q'' in :mod:`engine.models.turbine.linearization`). Force
directions (unit vectors of :func:`engine.models.turbine.aero.geometry.rotor_frames`, the same rotation
chain as the structure, rotating with blade j):

- ``tip_flap_j``: along the cone normal of blade j (out of the rotor plane, downwind), N;
- ``tip_edge_j``: minus the tangential direction (in the rotor plane, towards the trailing edge,
  against the rotation), N — the sign convention of :meth:`AeroelasticModel.tip_deflection`;
- ``tower_top_fa`` / ``tower_top_ss``: inertial x (downwind) / y at the tower top, N.

``J_p`` of the tip is a trigonometric polynomial of degree 1 in the azimuth and so is the rotating
direction, hence Q has degree <= 2: it is sampled at 8 azimuths and evaluated by its Fourier series
(exact; checked against the direct evaluation off the grid in the tests).

:func:`simulate_turbine` integrates the linear system about the steady state for a harmonic force
``u(t) = cos(2 pi f t)`` over a number of revolutions followed by free decay, with
:func:`engine.sysid.simulate_system`, and records the blade signals of one blade coordinate and the
inertial (tower, drivetrain) coordinates as a :class:`engine.sysid.SignalRecord`.
"""
from __future__ import annotations

import re
from dataclasses import dataclass
from typing import Optional

import numpy as np

from engine.sysid.signals import SignalRecord
from engine.sysid.simulate import SimulationResult, check_record_size, simulate_system
from engine.core.system import Coordinate, PeriodicSystem, State
from engine.core.validation import check_finite, check_nonnegative, check_positive, require
from engine.models.turbine.aero.geometry import rotor_frames
from engine.core.fourier import real_fourier_coefficients, real_fourier_evaluate

__all__ = ["ForceInput", "force_input", "force_keys", "TurbineExcitation", "check_excitation_frequency",
           "simulate_turbine", "TOWER_TOP_KEYS"]

TOWER_TOP_KEYS = ("tower_top_fa", "tower_top_ss")
_TIP_KEY = re.compile(r"^tip_(flap|edge)_(\d+)$")
#: azimuth samples of Q(psi) (degree <= 2 in psi)
N_FORCE_SAMPLES = 8


def force_keys(n_blades: int = 3) -> tuple:
    """All valid force names: ``tip_flap_j``, ``tip_edge_j`` (j = 1..B), ``tower_top_fa``, ``tower_top_ss``."""
    tips = tuple(f"tip_{d}_{j}" for j in range(1, n_blades + 1) for d in ("flap", "edge"))
    return tips + TOWER_TOP_KEYS


def _checked_forces(forces, n_blades: int) -> dict:
    """Validated ``{name: amplitude in N}`` (InputError naming bad keys or values)."""
    require(isinstance(forces, dict) and len(forces) > 0,
            f"forces must be a non-empty dict of force name -> amplitude (N); names: "
            f"{', '.join(force_keys(n_blades))}; got {forces!r}")
    valid = set(force_keys(n_blades))
    bad = [k for k in forces if k not in valid]
    require(not bad, f"unknown force name(s) {', '.join(map(repr, bad))}; choose from "
                     f"{', '.join(force_keys(n_blades))}")
    return {k: check_finite(f"force {k!r} (N)", v) for k, v in forces.items()}


def _tower_top_point(structure) -> dict:
    """The tower top as a massless, non-rotating point of :meth:`TurbineStructure.point_kinematics`
    (position = tower-top translation; the tower map of every point, ``pt_l[-1]``)."""
    n = structure.n
    return {"a": np.zeros((1, 3)), "offset": np.zeros(1), "v0": np.zeros((1, 3)),
            "l": structure.pt_l[-1][None].copy(), "rcp": np.eye(3)[None], "rotating": np.zeros(1, dtype=bool),
            "sb": np.zeros((1, n, n))}


def _generalised_force_direct(structure, forces: dict, psi) -> np.ndarray:
    """Q(psi) = sum_p J_p^T F_p, (P, n), evaluated point by point (reference for the Fourier form)."""
    psi = np.atleast_1d(np.asarray(psi, dtype=float))
    t = structure.turbine
    nb = t.n_blades
    tips = structure.blade_points(np.array([t.tip_radius]))           # one point per blade
    top = _tower_top_point(structure)
    amp_flap = np.array([forces.get(f"tip_flap_{j}", 0.0) for j in range(1, nb + 1)])
    amp_edge = np.array([forces.get(f"tip_edge_{j}", 0.0) for j in range(1, nb + 1)])
    f_top = np.array([forces.get("tower_top_fa", 0.0), forces.get("tower_top_ss", 0.0), 0.0])
    out = np.zeros((psi.size, structure.n))
    for i, ps in enumerate(psi):
        if amp_flap.any() or amp_edge.any():
            jac = structure.point_kinematics(float(ps), tips)[0]                  # (B, 3, n)
            fr = rotor_frames(ps + 2 * np.pi * np.arange(nb) / nb, t.shaft_tilt, t.precone)
            force = amp_flap[:, None] * fr.cone_normal - amp_edge[:, None] * fr.tangential  # (B, 3)
            out[i] += np.einsum("bxk,bx->k", jac, force)
        if f_top.any():
            jac = structure.point_kinematics(float(ps), top)[0]
            out[i] += jac[0].T @ f_top
    return out


@dataclass(frozen=True, eq=False)
class ForceInput:
    """State-space input vector ``b(psi)`` of point forces (module docstring); picklable callable.

    Attributes
    ----------
    forces : dict
        Force name -> amplitude, N.
    structure : TurbineStructure
        Supplies M(psi) and the point Jacobians.
    n_states : int
        N, states of the linear system.
    velocity_rows : ndarray of int
        State index of the velocity of every structural coordinate (structure order).
    coefficients : ndarray, shape (H, n)
        Fourier coefficients of Q(psi) on :data:`N_FORCE_SAMPLES` azimuths.
    """

    forces: dict
    structure: object
    n_states: int
    velocity_rows: np.ndarray
    coefficients: np.ndarray

    def generalised_force(self, psi) -> np.ndarray:
        """Q(psi) = sum_p J_p(psi)^T F_p(psi), shape (P, n): N for the coordinates in m."""
        return real_fourier_evaluate(self.coefficients, N_FORCE_SAMPLES, psi)

    def __call__(self, psi) -> np.ndarray:
        """b(psi), shape (P, N), in 1/s^2 per unit u (m/s^2 in the velocity rows of coordinates in m)."""
        psi = np.atleast_1d(np.asarray(psi, dtype=float))
        q = self.generalised_force(psi)
        m = self.structure.mck(psi)[0]
        out = np.zeros((psi.size, self.n_states))
        out[:, self.velocity_rows] = np.linalg.solve(m, q[..., None])[..., 0]
        return out


def force_input(model, forces: dict, system: Optional[PeriodicSystem] = None) -> ForceInput:
    """Input vector ``b(psi)`` of point forces about the steady state of ``model``.

    Parameters
    ----------
    model : TurbineModel
        Operating point (aeroelastic, or structure only with ``aero=False``).
    forces : dict
        Force name -> amplitude in N: ``tip_flap_j``, ``tip_edge_j`` (blade j = 1..3),
        ``tower_top_fa``, ``tower_top_ss`` (module docstring for the directions).
    system : PeriodicSystem, optional
        ``model.system()`` if already built (its state layout is used).

    Returns
    -------
    ForceInput
        ``b = force_input(model, forces); b(psi)`` has shape (P, N).
    """
    structure = model.structure
    forces = _checked_forces(forces, structure.turbine.n_blades)
    system = system if system is not None else model.system()
    index = {(s.coordinate.name, s.order): i for i, s in enumerate(system.states)}
    missing = [c.name for c in structure.coordinates if (c.name, 1) not in index]
    require(not missing, f"system {system.name!r} has no velocity states of {missing}")
    rows = np.array([index[(c.name, 1)] for c in structure.coordinates])
    grid = 2 * np.pi * np.arange(N_FORCE_SAMPLES) / N_FORCE_SAMPLES
    coef = real_fourier_coefficients(_generalised_force_direct(structure, forces, grid))
    return ForceInput(forces=forces, structure=structure, n_states=system.n_states, velocity_rows=rows,
                      coefficients=coef)


# ==================================================================================================
@dataclass(frozen=True)
class TurbineExcitation:
    """Harmonic point forces ``F_p cos(2 pi f t)`` for ``revolutions`` rotor turns, then free decay.

    Attributes
    ----------
    forces : dict
        Force name -> amplitude, N (:func:`force_input`).
    frequency_hz : float
        Excitation frequency f, Hz (>= 0; 0 = constant force switched off after the excitation).
    revolutions : float
        Duration of the excitation in rotor revolutions (> 0).
    scale : float
        Factor on all amplitudes (the CLI's ``--excitation-scale``).
    """

    forces: dict
    frequency_hz: float
    revolutions: float = 4.0
    scale: float = 1.0

    def __post_init__(self):
        require(isinstance(self.forces, dict), f"forces must be a dict, got {self.forces!r}")
        check_nonnegative("excitation frequency_hz", self.frequency_hz, "Hz")
        check_positive("excitation revolutions", self.revolutions)
        check_finite("excitation scale", self.scale)

    @property
    def scaled_forces(self) -> dict:
        return {k: self.scale * float(v) for k, v in self.forces.items()}


@dataclass(frozen=True, eq=False)
class _FullStateSystem:
    """``psi -> A`` of ``x' = A x (+ b(psi) c)`` with an exciter oscillator ``(c, s)`` appended
    (``c' = -w s, s' = w c``: ``c = cos(w t)`` exactly from ``c(0) = 1, s(0) = 0``), azimuths
    shifted by ``psi0`` (second piece of the record). Without ``b`` the plain system, shifted."""

    system: PeriodicSystem
    psi0: float
    b: Optional[ForceInput] = None
    omega: float = 0.0

    def __call__(self, psi):
        psi = np.atleast_1d(np.asarray(psi, dtype=float)) + self.psi0
        a = self.system.state_matrix(psi)
        if self.b is None:
            return a
        n = a.shape[1]
        out = np.zeros((psi.size, n + 2, n + 2))
        out[:, :n, :n] = a
        out[:, :n, n] = self.b(psi)
        out[:, n, n + 1] = -self.omega
        out[:, n + 1, n] = self.omega
        return out


def check_excitation_frequency(frequency_hz: float, rotor_speed: float, samples_per_revolution: int) -> float:
    """The excitation frequency (Hz) must be resolved by the record: at most the Nyquist frequency
    ``samples_per_revolution * Omega / (4 pi)`` of the sampling (rotor speed Omega in rad/s);
    returns it. InputError otherwise (an unresolved excitation aliases, and the integrator would
    follow its oscillation with ever smaller steps)."""
    f = check_nonnegative("excitation frequency_hz", frequency_hz, "Hz")
    om = check_positive("rotor_speed", rotor_speed, "rad/s")
    nyquist = samples_per_revolution * om / (4 * np.pi)
    require(f <= nyquist, f"excitation frequency {f:g} Hz is above the Nyquist frequency {nyquist:.4g} Hz of "
                          f"{samples_per_revolution} samples per revolution at {om:.4g} rad/s")
    return f


def _all_positions(system: PeriodicSystem, function, n_states: int) -> PeriodicSystem:
    """The same dynamics with every state tagged as an inertial position, so that
    :func:`simulate_system` records the full state (needed to continue the integration)."""
    states = tuple(State(Coordinate(f"x{i}", f"x{i}"), 0) for i in range(n_states))
    return PeriodicSystem(name=system.name, states=states, rotor_speed=system.rotor_speed, n_blades=system.n_blades,
                          state_matrix_function=function)


def simulate_turbine(model, excitation: TurbineExcitation, *, decay_revolutions: float = 2.0,
                     samples_per_revolution: int = 64, blade_coordinate: str = "edge1", noise: float = 0.0,
                     seed: Optional[int] = 0, system: Optional[PeriodicSystem] = None, method: str = "DOP853",
                     rtol: float = 1e-8, atol: float = 1e-12) -> SimulationResult:
    """Forced response and free decay of the turbine linearised about its steady state.

    .. math:: \\dot x = A(\\Omega t) x + b(\\Omega t) \\cos(2\\pi f t)\\ (t < T_e), \\qquad
              \\dot x = A(\\Omega t) x\\ (t \\ge T_e)

    from rest, ``T_e = excitation.revolutions * 2 pi / Omega``, x the perturbation about the
    steady state. Integrated with :func:`engine.sysid.simulate_system` (scipy ``solve_ivp``) in
    two pieces: the forced piece with the exact exciter oscillator ``(c, s)`` appended to the
    state (``c = cos(2 pi f t)``), so the time-dependent input vector ``b(psi) c`` is part of a
    periodic system, then the free decay from the state at ``T_e`` (a sharp switch-off at a step
    boundary).

    Parameters
    ----------
    model : TurbineModel
    excitation : TurbineExcitation
        Forces, frequency (Hz) and duration; ``revolutions * samples_per_revolution`` must be an
        integer (the switch-off falls on a sample).
    decay_revolutions : float
        Free decay recorded after the excitation, revolutions (> 0).
    samples_per_revolution : int
        >= 4 (default 64).
    blade_coordinate : str
        Blade-local coordinate recorded on every blade (``flap1``, ``edge1``, ``flap2``); the
        record also holds every inertial position coordinate (tower, drivetrain), in m.
    noise, seed :
        Gaussian measurement noise relative to each signal's free-decay RMS, and its seed.
    system : PeriodicSystem, optional
        ``model.system()`` if already built.
    method, rtol, atol :
        Integrator (scipy name) and tolerances (atol in the states' units: m, m/s, Oye f).

    Returns
    -------
    SimulationResult
        ``record`` (all samples), ``decay_start`` (first free-decay sample), the function
        evaluations of both pieces; ``free_decay(revs)`` gives the record to identify.
    """
    spr = check_record_size(excitation.revolutions, decay_revolutions, samples_per_revolution)
    check_excitation_frequency(excitation.frequency_hz, model.rotor_speed, spr)
    system = system if system is not None else model.system()
    om = check_positive("rotor_speed", system.rotor_speed, "rad/s")
    n_exc = excitation.revolutions * spr
    require(abs(n_exc - round(n_exc)) < 1e-9,
            f"excitation revolutions * samples_per_revolution must be an integer (the switch-off falls on "
            f"a sample), got {excitation.revolutions:g} * {spr}")
    n_exc = int(round(n_exc))
    decay_revolutions = check_positive("decay_revolutions", decay_revolutions, "revolutions")
    coords = system.coordinates
    blade_locals = list(dict.fromkeys(c.local for c in coords if c.is_blade))
    require(blade_coordinate in blade_locals,
            f"unknown blade coordinate {blade_coordinate!r}; choose one of {', '.join(blade_locals)}")
    b = force_input(model, excitation.scaled_forces, system)
    n = system.n_states
    w = 2 * np.pi * excitation.frequency_hz
    opts = dict(samples_per_revolution=spr, method=method, rtol=rtol, atol=atol)
    # piece 1: forced, full state recorded (exciter oscillator appended)
    forced = _all_positions(system, _FullStateSystem(system, 0.0, b, w), n + 2)
    x0 = np.zeros(n + 2)
    x0[n] = 1.0
    s1 = simulate_system(forced, initial_state=x0, decay_revolutions=excitation.revolutions, **opts)
    x_forced = s1.record.values[:n]                                            # (N, n_exc + 1)
    # piece 2: free decay from the state at the switch-off
    psi_e = om * s1.record.time[-1]
    free = _all_positions(system, _FullStateSystem(system, psi_e), n)
    s2 = simulate_system(free, initial_state=x_forced[:, -1], decay_revolutions=decay_revolutions, **opts)
    states = np.concatenate([x_forced[:, :-1], s2.record.values], axis=1)
    time = np.concatenate([s1.record.time[:-1], s1.record.time[-1] + s2.record.time])
    pos = system.position_indices
    blade = sorted((c.blade, k) for k, c in enumerate(coords) if c.is_blade and c.local == blade_coordinate)
    chosen = [k for _, k in blade] + [k for k, c in enumerate(coords) if not c.is_blade]
    record = SignalRecord(time=time, psi=om * time, values=states[pos[chosen]],
                          names=tuple(coords[k].name for k in chosen), rotor_speed=om,
                          blade_names=tuple(coords[k].name for _, k in blade), blade_coordinate=blade_coordinate)
    params = {"forces": dict(b.forces), "excitation_frequency_hz": float(excitation.frequency_hz),
              "excitation_revolutions": float(excitation.revolutions), "decay_revolutions": decay_revolutions,
              "samples_per_revolution": spr, "operating_point": _model_parameters(model)}
    result = SimulationResult(record, n_exc, 0.0, seed, "turbine", params,
                              s1.n_function_evaluations + s2.n_function_evaluations)
    return result.with_noise(check_nonnegative("noise", noise), seed)


def _model_parameters(model) -> dict:
    try:
        return model.parameters()
    except AttributeError:
        return {}
