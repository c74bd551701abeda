"""Time simulation with excitation and free decay (engine/sysid/simulate.py)."""
import numpy as np

from sysid_cases import linear_edgewise
import pytest

from engine.models import EdgewiseModel, FlapwiseModel
from engine.sysid import EDGEWISE_PROTOCOL, Excitation, simulate_edgewise, simulate_flapwise
from engine.sysid.simulate import simulate_second_order
from engine.core.validation import InputError


def _oscillator(omega):
    def mck(psi):
        p = np.asarray(psi).size
        return np.ones((p, 1, 1)), np.zeros((p, 1, 1)), np.full((p, 1, 1), omega ** 2)
    return mck


def test_forced_then_free_oscillator_matches_analytic_solution():
    # u'' + w^2 u = f cos(h psi) from rest: u = f/(w^2 - h^2) (cos h psi - cos w psi) while forced,
    # then free oscillation from the state at the switch-off (2 revolutions of forcing)
    w, h, f = 1.7, 3.0, 2.0
    exc = Excitation((f,), harmonic=h, revolutions=2.0)
    tau, u, i0, nfev = simulate_second_order(_oscillator(w), 1, exc, time_per_psi=1.0, decay_revolutions=3.0,
                                             samples_per_revolution=32)
    assert i0 == 64 and tau.size == 64 + 96 + 1 and nfev > 0
    amp = f / (w ** 2 - h ** 2)
    forced = amp * (np.cos(h * tau) - np.cos(w * tau))
    ps = 4 * np.pi
    us = amp * (np.cos(h * ps) - np.cos(w * ps))
    vs = amp * (-h * np.sin(h * ps) + w * np.sin(w * ps))
    free = us * np.cos(w * (tau - ps)) + vs / w * np.sin(w * (tau - ps))
    exact = np.where(tau < ps, forced, free)
    assert np.max(np.abs(u[0] - exact)) < 1e-8 * np.max(np.abs(exact))


def test_edgewise_protocol_record_layout_and_signals():
    sim = simulate_edgewise(decay_revolutions=2.0, rtol=1e-8, atol=1e-10)
    rec = sim.record
    assert rec.names == ("theta_1", "theta_2", "theta_3", "tower")
    assert rec.blade_names == ("theta_1", "theta_2", "theta_3")
    assert sim.decay_start == 16 * 64
    assert rec.n_samples == 18 * 64 + 1
    np.testing.assert_allclose(rec.psi[sim.decay_start], 32 * np.pi)
    assert rec.values[:, 0].tolist() == [0, 0, 0, 0]          # starts from rest
    decay = sim.free_decay()
    assert decay.n_samples == 2 * 64 + 1 and decay.time[0] == pytest.approx(32 * np.pi)
    assert np.all(np.abs(decay.values).max(axis=1) > 1e-3)      # every channel responds


def test_rotor_speed_scales_time_not_response():
    a = simulate_edgewise(decay_revolutions=1.0, rtol=1e-8, atol=1e-10)
    b = simulate_edgewise(rotor_speed=2.0, decay_revolutions=1.0, rtol=1e-8, atol=1e-10)
    np.testing.assert_allclose(b.time, a.time / 2.0)
    np.testing.assert_allclose(b.record.values, a.record.values, atol=1e-12)


def test_cubic_damping_reduces_and_negative_cubic_damping_increases_the_decay_amplitude():
    kw = dict(excitation=SHORT, decay_revolutions=2.0, rtol=1e-8, atol=1e-10)
    lin = simulate_edgewise(EdgewiseModel(), **kw).free_decay()
    pos = simulate_edgewise(EdgewiseModel(g_t=0.01, g_b=0.04), **kw).free_decay()
    neg = simulate_edgewise(EdgewiseModel(g_t=-0.002, g_b=-0.01), **kw).free_decay()
    rms = lambda r: np.sqrt(np.mean(r.signal("theta_1") ** 2))
    assert rms(pos) < 0.97 * rms(lin) < 0.97 * rms(neg)


SHORT = Excitation(EDGEWISE_PROTOCOL.amplitudes, harmonic=3.0, revolutions=4.0)


def test_noise_is_seeded_and_relative_to_signal_rms():
    kw = dict(excitation=SHORT, decay_revolutions=4.0, rtol=1e-8, atol=1e-10)
    clean = simulate_edgewise(**kw)
    a = simulate_edgewise(noise=0.05, seed=7, **kw)
    b = simulate_edgewise(noise=0.05, seed=7, **kw)
    c = simulate_edgewise(noise=0.05, seed=8, **kw)
    np.testing.assert_array_equal(a.record.values, b.record.values)
    assert not np.array_equal(a.record.values, c.record.values)
    d = a.record.values - clean.record.values   # noise on every sample
    rms = np.sqrt(np.mean(clean.record.values[:, a.decay_start:] ** 2, axis=1))
    np.testing.assert_allclose(d.std(axis=1) / rms, 0.05, rtol=0.1)


def test_flapwise_simulation_in_physical_time():
    sim = simulate_flapwise(FlapwiseModel(), rotor_speed=1.4, decay_revolutions=1.0, rtol=1e-8, atol=1e-12)
    rec = sim.record
    assert rec.names == ("theta_1", "theta_2", "theta_3", "tilt", "yaw")
    np.testing.assert_allclose(rec.dt, 2 * np.pi / 1.4 / 64)
    np.testing.assert_allclose(rec.psi, 1.4 * rec.time)
    assert np.abs(sim.free_decay().values).max() > 1e-3


def test_bad_simulation_input_names_the_parameter():
    with pytest.raises(InputError, match="samples_per_revolution"):
        simulate_edgewise(samples_per_revolution=2)
    with pytest.raises(InputError, match="noise"):
        simulate_edgewise(noise=-0.1)
    with pytest.raises(InputError, match="rotor_speed"):
        simulate_edgewise(rotor_speed=0.0)
    with pytest.raises(InputError, match="4 amplitudes"):
        simulate_edgewise(excitation=Excitation((1.0, 2.0)))
    with pytest.raises(InputError, match="integrator"):
        simulate_edgewise(method="Euler")
    sim = simulate_edgewise(decay_revolutions=1.0, rtol=1e-6, atol=1e-8)
    with pytest.raises(InputError, match="free decay has 1"):
        sim.free_decay(5.0)
    assert EDGEWISE_PROTOCOL.amplitudes == (4.0, -1.0, 3.0, 100.0)


def test_generic_periodic_system_simulation_agrees_with_the_second_order_path():
    from engine.sysid import simulate_system
    exc = Excitation((4.0, -1.0, 3.0, 100.0), harmonic=3.0, revolutions=2.0)
    kw = dict(decay_revolutions=1.0, rtol=1e-9, atol=1e-11)
    a = simulate_system(EdgewiseModel().system(1.0), exc, **kw)
    b = simulate_edgewise(excitation=exc, **kw)
    assert a.record.names == b.record.names and a.record.blade_names == b.record.blade_names
    assert a.decay_start == b.decay_start == 128
    np.testing.assert_allclose(a.record.values, b.record.values, atol=1e-7)
    # state-space forcing and a free decay from an initial state
    sys5 = FlapwiseModel().system(1.4)
    x0 = np.zeros(10); x0[0] = 0.01
    free = simulate_system(sys5, initial_state=x0, decay_revolutions=0.5, rtol=1e-9, atol=1e-12)
    assert free.decay_start == 0 and free.record.values[0, 0] == pytest.approx(0.01)
    with pytest.raises(InputError, match="forcing_vector must have 10 entries"):
        simulate_system(sys5, Excitation((1.0,)), forcing_vector=np.ones(3))
    with pytest.raises(InputError, match="unknown blade coordinate 'edge'"):
        simulate_system(sys5, initial_state=x0, blade_coordinate="edge", decay_revolutions=0.1)


def test_with_noise_reuses_the_clean_simulation():
    sim = linear_edgewise()
    noisy = sim.with_noise(0.02, seed=5)
    assert noisy.noise == 0.02 and noisy.noise_free is sim.record
    assert np.array_equal(noisy.with_noise(0.0).record.values, sim.record.values)
    assert np.array_equal(noisy.record.values, sim.with_noise(0.02, seed=5).record.values)
    assert not np.array_equal(noisy.record.values, sim.record.values)
