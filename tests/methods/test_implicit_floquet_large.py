"""Implicit Floquet analysis on a large system: a chain of 30 flapwise rotors (300 states).

METHODS.md, "Implicit Floquet analysis": the number of period integrations needed depends on the
dynamics (separation of the wanted multipliers), not on N. The isotropic chain has the Coleman
analysis as exact reference; the anisotropic variant is checked against the classical Floquet
analysis with the same discrete propagator (same step count), which isolates the Arnoldi error.

The step count is fixed at 128 per period (not the automatic count) to keep the test fast: the
sixth-order Magnus error at h = T/128 is then about 7e-8 relative (measured), hence the 1e-6
tolerance against Coleman.
"""
import numpy as np
import pytest

from engine.methods.registry import analyze
from engine.models.chain import RotorChainModel
from engine.core.system import second_order_system

OMEGA = 0.5  # rad/s: long period -> well separated multiplier moduli
N_STEPS = 128
CHAIN = RotorChainModel(n_rotors=30)


@pytest.fixture(autouse=True, scope="module")
def single_blas_thread():
    """300 x 300 matrices gain little from BLAS threads, and on a shared 2-core machine the
    threads oversubscribe the cores (measured 3-5x slower); use one thread if threadpoolctl is
    installed (it is a transitive dependency of the test extras, not required)."""
    try:
        from threadpoolctl import threadpool_limits
    except ImportError:  # pragma: no cover
        yield
        return
    with threadpool_limits(limits=1, user_api="blas"):
        yield


@pytest.fixture(scope="module")
def chain_coleman():
    return analyze(CHAIN.system(OMEGA), "coleman")


def test_chain_model_structure():
    sys = CHAIN.system(OMEGA)
    assert sys.n_states == 300
    names = {s.coordinate.local for s in sys.states}
    assert {"flap_r1", "flap_r7", "flap_r30", "tilt_r7", "yaw_r30"} <= names
    assert [s.coordinate.blade for s in sys.states[:5]] == [1, 2, 3, None, None]
    # blockwise A equals the generic second-order construction with the full M
    generic = second_order_system("chain", CHAIN.coordinates(), OMEGA, 3, lambda p: CHAIN.mck(p, OMEGA))
    psi = np.array([0.2, 2.9])
    np.testing.assert_allclose(sys.state_matrix(psi), generic.state_matrix(psi), rtol=1e-12, atol=1e-12)
    # coupling: symmetric springs between neighbouring nacelles only
    _, _, k = CHAIN.mck(np.array([0.0]), 0.0)
    assert np.allclose(k[0], k[0].T)
    assert k[0, 3, 8] == pytest.approx(-0.02 * 7e8) and k[0, 4, 9] == pytest.approx(-0.02 * 4e8)
    assert k[0, 3, 13] == 0.0
    # a single-rotor chain is the flapwise model
    from engine.models import FlapwiseModel
    one = RotorChainModel(n_rotors=1).system(1.4)
    np.testing.assert_allclose(one.state_matrix(psi), FlapwiseModel().system(1.4).state_matrix(psi),
                               rtol=1e-14, atol=1e-13)


def test_isotropic_chain_least_damped_modes_converge_fast(chain_coleman,
                                                           record_property):
    sys = CHAIN.system(OMEGA)
    assert chain_coleman.isotropic and chain_coleman.exact
    res = analyze(sys, "implicit-floquet", n_exponents=10, n_steps=N_STEPS)
    n_int = res.diagnostics.n_integrations
    record_property("n_integrations", n_int)
    print(f"\nimplicit Floquet, {sys.n_states} states: {n_int} period integrations for 10 exponents")
    assert res.success, res.message
    assert n_int < 60  # far fewer than the 300 integrations of the classical analysis
    # the five least damped oscillating modes of the Coleman analysis, same identified frequency
    ref = sorted(chain_coleman.modes, key=lambda m: -m.sigma)[:5]
    assert len(res.modes) == 5
    got = sorted(res.modes, key=lambda m: -m.sigma)
    for m, r in zip(got, ref):
        assert abs(m.eigenvalue - r.eigenvalue) < 1e-6 * abs(r.eigenvalue)
        assert abs(m.sigma - r.sigma) < 2e-3 * abs(r.sigma)
        assert m.label == r.label
    # rotor 1 first, then rotor 2 (damping grows along the chain)
    assert {m.label.split()[-1] for m in got} == {"flap_r1", "flap_r2"}
    # the symmetric flap mode is decoupled and constant-coefficient: Magnus is exact for it
    s1 = [m for m in got if m.label == "1st S flap_r1"][0]
    assert abs(s1.eigenvalue - complex(-0.0125, np.sqrt(20 + OMEGA ** 2 - 0.0125 ** 2))) < 1e-12


def test_anisotropic_chain_implicit_matches_classical_floquet():
    """80 states (> 64, so the expm_multiply path), stiffness anisotropy on every rotor."""
    chain = RotorChainModel(n_rotors=8, blade_stiffness_factors=(1.1, 0.95, 0.95))
    sys = chain.system(OMEGA)
    classical = analyze(sys, "floquet", n_steps=N_STEPS)
    res = analyze(sys, "implicit-floquet", n_exponents=10, n_steps=N_STEPS)
    assert not res.isotropic and not classical.isotropic
    assert res.success, res.message
    assert res.diagnostics.n_integrations < 50
    ref = sorted(classical.modes, key=lambda m: -m.sigma)[:5]
    got = sorted(res.modes, key=lambda m: -m.sigma)
    for m, r in zip(got, ref):
        # same discrete propagator: only the Arnoldi error remains
        assert abs(m.eigenvalue - r.eigenvalue) < 1e-9 * abs(r.eigenvalue)
        assert m.harmonic_index == r.harmonic_index
