"""Harmonic transfer function against an independent one-period integration (Floquet steady state)."""
import numpy as np
import pytest
from scipy.integrate import solve_ivp

from engine.methods.forced_response import force_input, forced_response
from engine.models import FlapwiseModel
from engine.core.validation import InputError


def steady_state_at_zero(system, b, w):
    """x(0) of the steady response to b(t) e^{iwt}: x(T) = Phi x(0) + p(T) = e^{iwT} x(0)."""
    t_end = system.period
    n = system.n_states

    def rhs(t, y):
        a = system.state_matrix_at_time(t)
        x = y[:n] + 1j * y[n:2 * n]
        phi = y[2 * n:].reshape(2, n, n)
        dx = a @ x + b(np.array([system.rotor_speed * t]))[0] * np.exp(1j * w * t)
        return np.concatenate([dx.real, dx.imag, (a @ phi[0]).ravel(), (a @ phi[1]).ravel()])

    y0 = np.concatenate([np.zeros(2 * n), np.eye(n).ravel(), np.zeros(n * n)])
    sol = solve_ivp(rhs, (0, t_end), y0, method="DOP853", rtol=1e-11, atol=1e-13)
    y = sol.y[:, -1]
    p = y[:n] + 1j * y[n:2 * n]
    phi = y[2 * n:2 * n + n * n].reshape(n, n)
    return np.linalg.solve(np.exp(1j * w * t_end) * np.eye(n) - phi, p)


@pytest.mark.parametrize("factors", [(1, 1, 1), (1.1, 0.95, 0.95)])
def test_harmonic_transfer_function_matches_floquet_steady_state(factors):
    system = FlapwiseModel(blade_stiffness_factors=factors).system(1.4)
    b = force_input(system, {"tilt": 1e6})
    w = 3.3
    resp = forced_response(system, b, [w], n_harmonics=12)
    x0_htf = resp.amplitudes[0].sum(axis=0)
    x0_ref = steady_state_at_zero(system, b, w)
    assert np.max(np.abs(x0_htf - x0_ref)) / np.max(np.abs(x0_ref)) < 1e-7


def test_anisotropic_rotor_has_side_bands_isotropic_does_not():
    """A tilt moment on the nacelle: for the isotropic rotor the inertial tilt response stays at the
    input frequency (multi-blade system time-invariant); the anisotropic rotor adds side bands at
    w +/- n Omega in the tilt coordinate."""
    w = np.array([2.5])
    side = {}
    for name, factors in (("iso", (1, 1, 1)), ("aniso", (1.1, 0.95, 0.95))):
        system = FlapwiseModel(blade_stiffness_factors=factors).system(1.4)
        r = forced_response(system, force_input(system, {"tilt": 1e6}), w)
        tilt = np.abs(r.state("tilt")[0])
        side[name] = tilt[r.harmonics != 0].max() / tilt[r.harmonics == 0][0]
    assert side["iso"] < 1e-10
    assert side["aniso"] > 1e-3


def test_resonance_peak_at_modal_frequency():
    from engine.methods.registry import analyze
    system = FlapwiseModel().system(1.4)
    tilt_mode = [m for m in analyze(system, "coleman").modes if m.label == "1st tilt"][0]
    w = np.linspace(8.0, 12.0, 801)
    r = forced_response(system, force_input(system, {"tilt": 1e6}), w)
    peak = w[np.argmax(r.rms()[:, system.state_names.index("tilt")])]
    assert peak == pytest.approx(tilt_mode.eigenvalue.imag, abs=0.01)


def test_force_on_unknown_coordinate_is_refused():
    with pytest.raises(InputError, match="unknown coordinate 'mast'"):
        force_input(FlapwiseModel().system(1.0), {"mast": 1.0})
