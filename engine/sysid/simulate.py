"""Time simulation of the reference models with prescribed excitation, then free decay.

The response of a second-order model (possibly with the cubic terms of MODELS.md section 2)

.. math:: M(\\psi) u'' + C(\\psi) u' + K(\\psi) u + C_{nl} u'^3 + K_{nl} u^3 = f(\\psi),
          \\qquad f = f_0 \\cos(h \\psi_1) \\text{ for } \\psi_1 \\le \\psi_{exc}, \\; 0 \\text{ after},

(element-wise cubes) is integrated from rest with :func:`scipy.integrate.solve_ivp` (DOP853 by
default, tight tolerances), in two pieces so that the switch-off of the excitation is a step
boundary. The excitation protocol of MODELS.md section 2 (system identification) is
``f0 = [4, -1, 3, 100]``, ``h = 3`` for 16 revolutions, then free decay; the signals are sampled at
a fixed number of samples per revolution throughout. Optional Gaussian measurement noise (seeded)
is added to the recorded signals.

The edgewise model is integrated in its own non-dimensional time psi; samples are reported at
``t = psi / Omega`` s for the given rotor speed (default 1 rad/s, as the engine CLI), so every
identified eigenvalue comes out in 1/s for that Omega. The flapwise model is integrated in
physical time with ``psi = Omega t``.
"""
from __future__ import annotations

from dataclasses import dataclass, field, replace
from typing import Callable, Optional, Sequence

import numpy as np
from scipy.integrate import solve_ivp

from engine.models import EdgewiseModel, FlapwiseModel
from engine.core.fourier import real_fourier_coefficients
from engine.core.system import PeriodicSystem
from engine.core.validation import InputError, check_choice, check_finite, check_nonnegative, check_positive, require
from engine.sysid.signals import SignalRecord

__all__ = ["check_record_size", "MAX_SIMULATED_REVOLUTIONS", "MAX_SAMPLES_PER_REVOLUTION",
           "MAX_SIMULATED_SAMPLES", "Excitation", "EDGEWISE_PROTOCOL", "FLAPWISE_PROTOCOL", "SimulationResult",
           "simulate_second_order", "simulate_edgewise", "simulate_flapwise", "simulate_model",
           "simulate_system"]

INTEGRATORS = ("DOP853", "Radau", "RK45", "LSODA")

#: bounds of a simulated record (checked before integrating: the work grows with the revolutions,
#: the memory with the samples)
MAX_SIMULATED_REVOLUTIONS = 1000.0
MAX_SAMPLES_PER_REVOLUTION = 4096
MAX_SIMULATED_SAMPLES = 2 ** 20


def check_record_size(excitation_revolutions: float, decay_revolutions: float, samples_per_revolution,
                      decay_name: str = "decay_revolutions", spr_name: str = "samples_per_revolution") -> int:
    """Validate the length and sampling of a simulated record before anything is integrated;
    returns the samples per revolution. InputError names the input and the limit."""
    spr = samples_per_revolution
    require(isinstance(spr, (int, np.integer)) and not isinstance(spr, bool) and 4 <= spr <= MAX_SAMPLES_PER_REVOLUTION,
            f"{spr_name} must be an integer in [4, {MAX_SAMPLES_PER_REVOLUTION}], got {samples_per_revolution!r}")
    decay = check_positive(decay_name, decay_revolutions, "revolutions")
    revs = check_nonnegative("excitation revolutions", excitation_revolutions) + decay
    require(revs <= MAX_SIMULATED_REVOLUTIONS,
            f"{decay_name}: the simulation would cover {revs:g} revolutions (excitation and free decay), more "
            f"than the limit of {MAX_SIMULATED_REVOLUTIONS:g}")
    require(revs * spr <= MAX_SIMULATED_SAMPLES,
            f"{spr_name}: {revs:g} revolutions at {spr} samples per revolution are {revs * spr:.4g} samples, "
            f"more than the limit of {MAX_SIMULATED_SAMPLES}; use fewer samples per revolution or revolutions")
    return int(spr)


@dataclass(frozen=True)
class Excitation:
    """Harmonic excitation ``f = scale * f0 cos(harmonic * psi_1)`` for ``revolutions`` rotor turns.

    Attributes
    ----------
    amplitudes : tuple of float
        f0, one value per degree of freedom (units of the model's generalised forces: per unit
        psi^2 for the non-dimensional edgewise model, N m for the flapwise model).
    harmonic : float
        Excitation frequency in multiples of the rotor speed (3 = 3P).
    revolutions : float
        Duration of the excitation in rotor revolutions (>= 0); free decay follows.
    scale : float
        Factor on all amplitudes (the CLI's ``--excitation-scale``).
    """

    amplitudes: tuple
    harmonic: float = 3.0
    revolutions: float = 16.0
    scale: float = 1.0

    def __post_init__(self):
        object.__setattr__(self, "amplitudes", tuple(check_finite("excitation amplitude", a)
                                                     for a in self.amplitudes))
        check_nonnegative("harmonic", self.harmonic)
        check_nonnegative("excitation revolutions", self.revolutions)
        check_finite("excitation scale", self.scale)

    def force(self, psi: float) -> np.ndarray:
        return self.scale * np.asarray(self.amplitudes) * np.cos(self.harmonic * psi)


#: MODELS.md section 2: f0 = [4, -1, 3, 100], cos(3 psi_1), psi_1 in [0, 32 pi].
EDGEWISE_PROTOCOL = Excitation((4.0, -1.0, 3.0, 100.0), harmonic=3.0, revolutions=16.0)
#: An analogous protocol for the flapwise model (illustrative, N m): unequal blade moments and
#: tilt/yaw moments at 3P for 16 revolutions.
FLAPWISE_PROTOCOL = Excitation((4e5, -1e5, 3e5, 1e6, 1e6), harmonic=3.0, revolutions=16.0)


@dataclass(frozen=True)
class SimulationResult:
    """Sampled response of an excited, then freely decaying model.

    Attributes
    ----------
    record : SignalRecord
        All samples (excitation and free decay) of the positions, named by coordinate.
    decay_start : int
        Index of the first sample of the free decay (excitation switched off at or before it).
    noise : float
        Standard deviation of the added measurement noise relative to each signal's RMS over the
        free decay (0 = none).
    seed : int or None
        Seed of the noise generator.
    model : str
        Model name.
    parameters : dict
        Model and protocol parameters (for reporting).
    n_function_evaluations : int
        Right-hand-side evaluations used by the integrator (cost measure).
    clean : SignalRecord or None
        The record without measurement noise (None: ``record`` is noise-free).
    """

    record: SignalRecord
    decay_start: int
    noise: float = 0.0
    seed: Optional[int] = None
    model: str = ""
    parameters: dict = field(default_factory=dict)
    n_function_evaluations: int = 0
    clean: Optional[SignalRecord] = None

    @property
    def noise_free(self) -> SignalRecord:
        """The simulated signals without measurement noise."""
        return self.record if self.clean is None else self.clean

    def with_noise(self, noise: float, seed: Optional[int] = 0) -> "SimulationResult":
        """The same simulation with new measurement noise (standard deviation ``noise`` relative to
        each signal's free-decay RMS, seeded), without integrating again."""
        noise = check_nonnegative("noise", noise)
        clean = self.noise_free
        noisy = clean.with_values(_add_noise(clean.values, self.decay_start, noise, seed))
        return replace(self, record=noisy, noise=noise, seed=seed, clean=clean if noise else None)

    @property
    def time(self) -> np.ndarray:
        return self.record.time

    @property
    def psi(self) -> np.ndarray:
        return self.record.psi

    @property
    def signals(self) -> dict:
        """Signal name -> samples (all samples)."""
        return {n: self.record.values[i] for i, n in enumerate(self.record.names)}

    def free_decay(self, revolutions: Optional[float] = None, start_revolutions: float = 0.0) -> SignalRecord:
        """The free-decay part of the record (optionally ``revolutions`` long, starting
        ``start_revolutions`` after the switch-off)."""
        spr = self.record.samples_per_revolution
        i0 = self.decay_start + int(round(check_nonnegative("start_revolutions", start_revolutions) * spr))
        if revolutions is None:
            i1 = self.record.n_samples
        else:
            i1 = i0 + int(round(check_positive("revolutions", revolutions) * spr))
        require(i1 <= self.record.n_samples and i1 - i0 >= 2,
                f"free decay has {(self.record.n_samples - self.decay_start) / spr:g} revolutions; "
                f"requested {start_revolutions:g} + {revolutions} revolutions")
        return self.record.slice(i0, i1)


def _integration_failed(sol, period: float) -> InputError:
    """The error for an integration that stopped (``solve_ivp`` failed): with fixed tolerances
    this is a response that grows without bound, i.e. the model's parameters (an unstable model)."""
    revs = float(sol.t[-1]) / period if sol.t.size else 0.0
    y = sol.y[:, -1] if sol.y.size else np.array([np.nan])
    peak = float(np.max(np.abs(y))) if np.all(np.isfinite(y)) else float("inf")
    return InputError(f"the simulated response diverges (integration stopped after {revs:.3g} revolutions, "
                      f"largest state {peak:.3g}: {sol.message.rstrip('.')}); the model is unstable with these "
                      "parameters (e.g. negative nonlinear damping); reduce the excitation or the nonlinear factors")


def simulate_second_order(mck: Callable, n_dof: int, excitation: Excitation, *, time_per_psi: float,
                          decay_revolutions: float, samples_per_revolution: int,
                          cubic_damping: Optional[Sequence[float]] = None,
                          cubic_stiffness: Optional[Sequence[float]] = None,
                          method: str = "DOP853", rtol: float = 1e-10, atol: float = 1e-12):
    """Integrate ``M u'' + C u' + K u + C_nl u'^3 + K_nl u^3 = f`` from rest.

    Parameters
    ----------
    mck : callable
        ``psi -> (M, C, K)`` for an array of blade-1 azimuths (each (P, n, n)); the matrices are
        written in the integration time ``tau = time_per_psi * psi`` (``time_per_psi = 1`` for a
        model in psi, ``1 / Omega`` for a model in seconds).
    n_dof : int
        Number of degrees of freedom n.
    excitation : Excitation
        Harmonic excitation during the first ``excitation.revolutions`` revolutions.
    time_per_psi : float
        Integration time units per radian of azimuth.
    decay_revolutions : float
        Length of the free decay after the excitation, revolutions.
    samples_per_revolution : int
        Output samples per revolution (the whole record is sampled uniformly).
    cubic_damping, cubic_stiffness : sequence of float, optional
        Diagonals of C_nl and K_nl (same time units as C and K).
    method, rtol, atol :
        :func:`scipy.integrate.solve_ivp` settings.

    Returns
    -------
    tau : ndarray (N,), positions : ndarray (n, N), decay_start : int, nfev : int
    """
    check_choice("integrator", method, INTEGRATORS)
    spr = check_record_size(excitation.revolutions, decay_revolutions, samples_per_revolution)
    require(len(excitation.amplitudes) == n_dof,
            f"excitation needs {n_dof} amplitudes (one per degree of freedom), got {len(excitation.amplitudes)}")
    c_nl = np.zeros(n_dof) if cubic_damping is None else np.asarray(cubic_damping, dtype=float)
    k_nl = np.zeros(n_dof) if cubic_stiffness is None else np.asarray(cubic_stiffness, dtype=float)
    require(c_nl.shape == (n_dof,) and k_nl.shape == (n_dof,),
            f"cubic coefficients must have {n_dof} entries, got {c_nl.shape} and {k_nl.shape}")

    n_exc = int(round(excitation.revolutions * spr))
    n_total = n_exc + int(round(decay_revolutions * spr)) + 1
    dtau = 2 * np.pi * time_per_psi / spr
    tau_samples = dtau * np.arange(n_total)
    tau_switch = excitation.revolutions * 2 * np.pi * time_per_psi
    f0 = excitation.scale * np.asarray(excitation.amplitudes, dtype=float)
    harmonic = excitation.harmonic

    matrices = _azimuth_interpolant(mck, n_dof)

    def rhs(tau, x, forced):
        u, v = x[:n_dof], x[n_dof:]
        m, c, k = matrices(tau / time_per_psi)
        rhs_force = -(c @ v) - (k @ u) - c_nl * v ** 3 - k_nl * u ** 3
        if forced:
            rhs_force = rhs_force + f0 * np.cos(harmonic * tau / time_per_psi)
        return np.concatenate([v, np.linalg.solve(m, rhs_force)])

    x0 = np.zeros(2 * n_dof)
    out = np.zeros((n_dof, n_total))
    nfev = 0
    pieces = []
    if tau_switch > 0:
        pieces.append((0.0, tau_switch, True))
    pieces.append((tau_switch, tau_samples[-1], False))
    for tau_a, tau_b, forced in pieces:
        # samples in [tau_a, tau_b) (the last piece includes its end); the end point is always
        # evaluated too, to hand the exact state to the next piece
        last = tau_b == tau_samples[-1]
        sel = (tau_samples >= tau_a - 1e-9 * dtau) & (
            (tau_samples <= tau_b + 1e-9 * dtau) if last else (tau_samples < tau_b - 1e-9 * dtau))
        t_eval = np.clip(tau_samples[sel], tau_a, tau_b)
        if not last:
            t_eval = np.append(t_eval, tau_b)
        with np.errstate(over="ignore", invalid="ignore"):  # a diverging response is reported below
            sol = solve_ivp(rhs, (tau_a, tau_b), x0, method=method, t_eval=t_eval, rtol=rtol, atol=atol,
                            args=(forced,))
        if not sol.success:
            raise _integration_failed(sol, 2 * np.pi * time_per_psi)
        nfev += sol.nfev
        out[:, sel] = sol.y[:n_dof] if last else sol.y[:n_dof, :-1]
        x0 = sol.y[:, -1]
        require(np.all(np.isfinite(x0)), "time integration diverged (response grew without bound); "
                                         "reduce the excitation or the negative nonlinear coefficients")
    decay_start = int(np.searchsorted(tau_samples, tau_switch - 1e-9 * dtau))
    return tau_samples, out, decay_start, nfev


def _azimuth_interpolant(mck: Callable, n_dof: int, max_harmonic: int = 8) -> Callable:
    """``psi -> (M, C, K)`` as a trigonometric polynomial in psi, fitted once from samples.

    The reference models' matrices are low-order trigonometric polynomials in the azimuth (degree 1
    for both MODELS.md models), so a discrete Fourier fit on 2 H + 2 azimuths reproduces them to
    round-off and is much cheaper inside the integrator than rebuilding the matrices at every
    right-hand-side evaluation. The fit is verified at off-grid azimuths; if it does not reproduce
    the model (not a trigonometric polynomial of degree <= H) the model's own function is used.
    """
    n_psi = 2 * max_harmonic + 2
    grid = 2 * np.pi * np.arange(n_psi) / n_psi
    stacked = np.concatenate(mck(grid), axis=2)                    # (P, n, 3n)
    spectrum = real_fourier_coefficients(stacked)                  # harmonics 0..H+1
    scale = max(np.abs(stacked).max(), 1e-300)
    used = [h for h in range(max_harmonic + 1) if np.abs(spectrum[h]).max() > 1e-13 * scale]
    rows, harmonics, is_sine = [], [], []
    for h in used:
        rows.append(2 * spectrum[h].real if h else spectrum[0].real); harmonics.append(h); is_sine.append(False)
        if h:
            rows.append(-2 * spectrum[h].imag); harmonics.append(h); is_sine.append(True)
    coefs = np.array(rows).reshape(len(rows), -1)                  # (n_basis, n * 3n)
    harmonics, is_sine = np.array(harmonics, dtype=float), np.array(is_sine)
    shape = (n_dof, 3 * n_dof)

    def fitted(psi):
        basis = np.where(is_sine, np.sin(harmonics * psi), np.cos(harmonics * psi))
        a = (basis @ coefs).reshape(shape)
        return a[:, :n_dof], a[:, n_dof:2 * n_dof], a[:, 2 * n_dof:]

    def direct(psi):
        return tuple(a[0] for a in mck(np.array([psi])))

    check = np.array([0.1234, 1.7, 4.4, 5.9])
    exact = np.concatenate(mck(check), axis=2)
    approx = np.array([np.concatenate(fitted(p), axis=1) for p in check])
    return fitted if np.abs(approx - exact).max() <= 1e-11 * scale else direct


def _add_noise(values: np.ndarray, decay_start: int, noise: float, seed: Optional[int]) -> np.ndarray:
    """Gaussian noise with standard deviation ``noise`` times each signal's free-decay RMS."""
    if noise == 0:
        return values
    rng = np.random.default_rng(seed)
    rms = np.sqrt(np.mean(values[:, decay_start:] ** 2, axis=1, keepdims=True))
    return values + noise * rms * rng.standard_normal(values.shape)


def simulate_edgewise(model: Optional[EdgewiseModel] = None, *, rotor_speed: float = 1.0,
                      excitation: Excitation = EDGEWISE_PROTOCOL, decay_revolutions: float = 16.0,
                      samples_per_revolution: int = 64, noise: float = 0.0, seed: Optional[int] = 0,
                      method: str = "DOP853", rtol: float = 1e-10, atol: float = 1e-12) -> SimulationResult:
    """Excitation and free decay of the edgewise model (MODELS.md section 2), linear or nonlinear.

    The model's cubic damping and stiffness (``g_t, g_b, d_t, d_b``) are included when nonzero. The
    equations are integrated in psi; samples are reported at ``t = psi / rotor_speed`` s. Signals:
    ``theta_1, theta_2, theta_3`` (blade edgewise hinge angles, rad) and ``tower``
    (``ubar_t = u_t / H``).

    Parameters
    ----------
    model : EdgewiseModel, optional
        Parameters (default: the linear reference values).
    rotor_speed : float
        Omega in rad/s (> 0) used to convert psi to time; default 1 rad/s.
    excitation : Excitation
        Default: the protocol f0 = [4, -1, 3, 100], cos(3 psi_1), 16 revolutions.
    decay_revolutions : float
        Free decay recorded after the excitation, revolutions (default 16).
    samples_per_revolution : int
        Default 64.
    noise : float
        Gaussian measurement noise, standard deviation relative to each signal's free-decay RMS.
    seed : int or None
        Seed of the noise generator.
    """
    model = model or EdgewiseModel()
    om = check_positive("rotor_speed", rotor_speed, "rad/s")
    noise = check_nonnegative("noise", noise)
    c_nl, k_nl = model.nonlinear_coefficients()
    tau, u, i0, nfev = simulate_second_order(
        model.mck_nondimensional, 4, excitation, time_per_psi=1.0, decay_revolutions=decay_revolutions,
        samples_per_revolution=samples_per_revolution, cubic_damping=c_nl, cubic_stiffness=k_nl,
        method=method, rtol=rtol, atol=atol)
    names = ("theta_1", "theta_2", "theta_3", "tower")
    record = SignalRecord(time=tau / om, psi=tau, values=u, names=names, rotor_speed=om,
                          blade_names=names[:3], blade_coordinate="edge")
    params = {"g_t": model.g_t, "g_b": model.g_b, "d_t": model.d_t, "d_b": model.d_b,
              "excitation_amplitudes": list(excitation.amplitudes), "excitation_scale": excitation.scale,
              "excitation_harmonic": excitation.harmonic, "excitation_revolutions": excitation.revolutions,
              "decay_revolutions": decay_revolutions, "samples_per_revolution": samples_per_revolution}
    return SimulationResult(record, i0, 0.0, seed, "edgewise", params, nfev).with_noise(noise, seed)


def simulate_flapwise(model: Optional[FlapwiseModel] = None, *, rotor_speed: float = 1.4,
                      excitation: Excitation = FLAPWISE_PROTOCOL, decay_revolutions: float = 16.0,
                      samples_per_revolution: int = 64, noise: float = 0.0, seed: Optional[int] = 0,
                      cubic_damping: Optional[Sequence[float]] = None,
                      cubic_stiffness: Optional[Sequence[float]] = None,
                      method: str = "DOP853", rtol: float = 1e-10, atol: float = 1e-14) -> SimulationResult:
    """Excitation and free decay of the flapwise model (MODELS.md section 1), in physical time.

    Signals ``theta_1..3`` (flap hinge angles), ``tilt``, ``yaw`` (rad). The optional cubic terms
    (diagonals of C_nl in N m s^3 and K_nl in N m per rad^3) give a nonlinear variant analogous to
    the edgewise one; MODELS.md defines none for this model.
    """
    model = model or FlapwiseModel()
    om = check_positive("rotor_speed", rotor_speed, "rad/s")
    noise = check_nonnegative("noise", noise)
    tau, u, i0, nfev = simulate_second_order(
        lambda psi: model.mck(psi, om), 5, excitation, time_per_psi=1.0 / om,
        decay_revolutions=decay_revolutions, samples_per_revolution=samples_per_revolution,
        cubic_damping=cubic_damping, cubic_stiffness=cubic_stiffness, method=method, rtol=rtol, atol=atol)
    names = ("theta_1", "theta_2", "theta_3", "tilt", "yaw")
    record = SignalRecord(time=tau, psi=om * tau, values=u, names=names, rotor_speed=om,
                          blade_names=names[:3], blade_coordinate="flap")
    params = {"blade_stiffness_factors": list(model.blade_stiffness_factors),
              "excitation_amplitudes": list(excitation.amplitudes), "excitation_scale": excitation.scale,
              "decay_revolutions": decay_revolutions, "samples_per_revolution": samples_per_revolution}
    return SimulationResult(record, i0, 0.0, seed, "flapwise", params, nfev).with_noise(noise, seed)


def simulate_system(system: PeriodicSystem, excitation: Optional[Excitation] = None, *,
                    forcing_vector: Optional[Sequence[float]] = None,
                    initial_state: Optional[Sequence[float]] = None, blade_coordinate: Optional[str] = None,
                    decay_revolutions: float = 16.0, samples_per_revolution: int = 64, noise: float = 0.0,
                    seed: Optional[int] = 0, method: str = "DOP853", rtol: float = 1e-10,
                    atol: float = 1e-12) -> SimulationResult:
    """Excitation and free decay of any linear :class:`engine.core.system.PeriodicSystem`.

    .. math:: \\dot x = A(\\Omega t)\\, x + g(t), \\qquad
              g = \\cos(h \\Omega t) \\begin{bmatrix} 0 \\\\ M^{-1}(\\Omega t) f_0 \\end{bmatrix}
              \\text{ (generalised forces) or } g = \\cos(h \\Omega t)\\, b_0,

    for ``t`` up to ``excitation.revolutions`` rotor periods, then free decay; integrated in
    physical time (s) from ``initial_state`` (default rest). This is the route for models that are
    only available as a periodic system (e.g. a linearised aeroelastic turbine about its steady
    state, with first-order aerodynamic states).

    Parameters
    ----------
    system : PeriodicSystem
        Rotor speed > 0.
    excitation : Excitation, optional
        With one amplitude per position coordinate (generalised forces; needs the system's
        ``mck_function``), or with ``forcing_vector``.
    forcing_vector : sequence of float, optional
        b_0 of length N (state-space input); ``excitation.amplitudes`` is then ignored except for
        harmonic, duration and scale (give ``(1.0,)``).
    initial_state : sequence of float, optional
        x(0), length N.
    blade_coordinate : str, optional
        Blade-local coordinate recorded as the blade signals (default: the first one of the system);
        the record holds these B blade signals and every inertial position coordinate.
    decay_revolutions, samples_per_revolution, noise, seed, method, rtol, atol :
        As for :func:`simulate_edgewise`.
    """
    om = check_positive("rotor_speed", system.rotor_speed, "rad/s")
    noise = check_nonnegative("noise", noise)
    check_choice("integrator", method, INTEGRATORS)
    spr = check_record_size(excitation.revolutions if excitation is not None else 0.0, decay_revolutions,
                            samples_per_revolution)
    n = system.n_states
    pos = system.position_indices
    coords = system.coordinates
    exc = excitation or Excitation((0.0,), revolutions=0.0)
    if forcing_vector is not None:
        b0 = np.asarray(forcing_vector, dtype=float)
        require(b0.shape == (n,), f"forcing_vector must have {n} entries (one per state), got {b0.shape}")
        force_state = lambda psi: exc.scale * b0 * np.cos(exc.harmonic * psi)  # noqa: E731
    elif excitation is not None and exc.revolutions > 0:
        require(system.mck_function is not None,
                "generalised-force excitation needs a second-order system (mck_function); give forcing_vector")
        require(len(exc.amplitudes) == len(pos),
                f"excitation needs {len(pos)} amplitudes (one per position coordinate), got {len(exc.amplitudes)}")
        vel = np.array([i for i, st in enumerate(system.states) if st.order == 1])
        f0 = exc.scale * np.asarray(exc.amplitudes)

        def force_state(psi):
            m = system.mck_function(np.array([psi]))[0][0]
            g = np.zeros(n)
            g[vel] = np.linalg.solve(m, f0) * np.cos(exc.harmonic * psi)
            return g
    else:
        force_state = lambda psi: np.zeros(n)  # noqa: E731
    x0 = np.zeros(n) if initial_state is None else np.asarray(initial_state, dtype=float)
    require(x0.shape == (n,), f"initial_state must have {n} entries, got {x0.shape}")

    def rhs(t, x, forced):
        psi = om * t
        a = system.state_matrix(psi)
        return a @ x + force_state(psi) if forced else a @ x

    period = 2 * np.pi / om
    n_exc = int(round(exc.revolutions * spr))
    n_total = n_exc + int(round(check_positive("decay_revolutions", decay_revolutions) * spr)) + 1
    t_samples = period / spr * np.arange(n_total)
    t_switch = exc.revolutions * period
    states = np.zeros((n, n_total))
    nfev = 0
    pieces = ([(0.0, t_switch, True)] if t_switch > 0 else []) + [(t_switch, t_samples[-1], False)]
    eps = 1e-9 * period / spr
    for ta, tb, forced in pieces:
        last = tb == t_samples[-1]
        sel = (t_samples >= ta - eps) & ((t_samples <= tb + eps) if last else (t_samples < tb - eps))
        t_eval = np.clip(t_samples[sel], ta, tb)
        if not last:
            t_eval = np.append(t_eval, tb)
        with np.errstate(over="ignore", invalid="ignore"):  # a diverging response is reported below
            sol = solve_ivp(rhs, (ta, tb), x0, method=method, t_eval=t_eval, rtol=rtol, atol=atol, args=(forced,))
        if not sol.success:
            raise _integration_failed(sol, period)
        nfev += sol.nfev
        states[:, sel] = sol.y if last else sol.y[:, :-1]
        x0 = sol.y[:, -1]
    i0 = int(np.searchsorted(t_samples, t_switch - eps))

    blade_locals = [c.local for c in coords if c.is_blade]
    local = blade_coordinate if blade_coordinate is not None else (blade_locals[0] if blade_locals else None)
    if local is not None:
        require(local in blade_locals, f"unknown blade coordinate {local!r}; choose one of "
                                       f"{', '.join(dict.fromkeys(blade_locals))}")
    blade_idx = sorted((c.blade, k) for k, c in enumerate(coords) if c.is_blade and c.local == local)
    chosen = [k for _, k in blade_idx] + [k for k, c in enumerate(coords) if not c.is_blade]
    names = tuple(coords[k].name for k in chosen)
    values = states[pos[chosen]]
    record = SignalRecord(time=t_samples, psi=om * t_samples, values=values, names=names, rotor_speed=om,
                          blade_names=tuple(coords[k].name for _, k in blade_idx) or None,
                          blade_coordinate=local or "blade")
    params = {"excitation_amplitudes": list(exc.amplitudes), "excitation_scale": exc.scale,
              "decay_revolutions": decay_revolutions, "samples_per_revolution": spr}
    return SimulationResult(record, i0, 0.0, seed, system.name, params, nfev).with_noise(noise, seed)


def simulate_model(model, **kwargs) -> SimulationResult:
    """Dispatch on the model type (EdgewiseModel or FlapwiseModel)."""
    if isinstance(model, EdgewiseModel):
        return simulate_edgewise(model, **kwargs)
    if isinstance(model, FlapwiseModel):
        return simulate_flapwise(model, **kwargs)
    raise InputError(f"cannot simulate model of type {type(model).__name__}; choose EdgewiseModel or FlapwiseModel")
