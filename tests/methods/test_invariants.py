"""Invariants of the flapwise model and the Floquet machinery (independent checks).

- At standstill the model is a symmetric mechanical system: with S = blockdiag(K, M) and
  E = x^T S x / 2 = u'^T M u' / 2 + u^T K u / 2, dE/dt = x^T S A x = -u'^T C u', i.e.
  S A + A^T S = -2 blockdiag(0, C): energy is conserved without damping.
- With Omega > 0 the rotating-frame matrices are time-varying and non-symmetric, so that simple
  energy is not an invariant; what holds for the undamped system is that all Floquet multipliers
  lie on the unit circle (no growth or decay in any mode), isotropic or not.
- Liouville: det(Phi(T)) = exp(int_0^T tr A dt), so the sum of all N characteristic exponents'
  real parts equals the period mean of tr A = -tr(M^-1 C). The Magnus step conserves it exactly
  (tr of a commutator is 0) up to the Gauss quadrature of tr A.
"""
import numpy as np
import pytest
import scipy.linalg

from engine.methods.registry import analyze
from engine.core.coleman import isotropy_check
from engine.models import EdgewiseModel, FlapwiseModel
from engine.core.propagator import Propagator, step_count

UNDAMPED = dict(c_b=0.0, c_x=0.0, c_z=0.0)


def test_standstill_energy_balance_identity():
    model = FlapwiseModel(blade_stiffness_factors=(1.1, 0.95, 0.95))
    psi = np.array([0.0, 0.8, 2.5])
    a = model.system(0.0).state_matrix(psi)
    m, c, k = model.mck(psi, 0.0)
    for i in range(psi.size):
        s = scipy.linalg.block_diag(k[i], m[i])
        lhs = s @ a[i] + a[i].T @ s
        rhs = -2 * scipy.linalg.block_diag(np.zeros((5, 5)), c[i])
        np.testing.assert_allclose(lhs, rhs, atol=1e-8 * np.abs(s).max())


def test_standstill_undamped_energy_conserved_and_exponents_imaginary():
    model = FlapwiseModel(**UNDAMPED)
    a = model.system(0.0).state_matrix(0.9)
    m, _, k = (x[0] for x in model.mck(np.array([0.9]), 0.0))
    lam = np.linalg.eigvals(a)
    assert np.abs(lam.real).max() < 1e-12 * np.abs(lam).max()
    rng = np.random.default_rng(1)
    x0 = rng.standard_normal(10)
    energy = lambda x: 0.5 * x[5:] @ m @ x[5:] + 0.5 * x[:5] @ k @ x[:5]
    e0 = energy(x0)
    for t in (0.3, 1.7, 10.0, 55.0):
        assert energy(scipy.linalg.expm(a * t) @ x0) == pytest.approx(e0, rel=1e-10)


@pytest.mark.parametrize("om", [0.4, 1.4, 3.0])
@pytest.mark.parametrize("factors", [(1.0, 1.0, 1.0), (1.1, 0.95, 0.95)])
def test_undamped_multipliers_on_unit_circle(om, factors):
    sys = FlapwiseModel(blade_stiffness_factors=factors, **UNDAMPED).system(om)
    res = analyze(sys, "floquet")
    rho = res.diagnostics.multipliers
    assert rho.size == 10
    np.testing.assert_allclose(np.abs(rho), 1.0, atol=1e-10)
    assert all(abs(m.sigma) < 1e-10 for m in res.modes)
    if factors[0] == factors[1]:
        lam = np.linalg.eigvals(isotropy_check(sys).mean)
        assert np.abs(lam.real).max() < 1e-12 * np.abs(lam).max()


def test_undamped_edgewise_multipliers_on_unit_circle():
    res = analyze(EdgewiseModel(c_b=0.0, c_t=0.0).system(1.0), "floquet")
    np.testing.assert_allclose(np.abs(res.diagnostics.multipliers), 1.0, atol=1e-10)


@pytest.mark.parametrize("om", [0.7, 2.0])
def test_liouville_trace_identity(om):
    model = FlapwiseModel(blade_stiffness_factors=(1.1, 0.95, 0.95))
    sys = model.system(om)
    psi = 2 * np.pi * np.arange(512) / 512
    mean_trace = np.trace(sys.state_matrix(psi), axis1=1, axis2=2).mean()  # spectral for periodic
    m, c, _ = model.mck(psi, om)
    np.testing.assert_allclose(mean_trace, -np.trace(np.linalg.solve(m, c), axis1=1, axis2=2).mean(),
                               rtol=1e-12)
    _, mono = Propagator(sys, step_count(sys)).fundamental_solution(1)
    period = 2 * np.pi / om
    assert np.log(abs(np.linalg.det(mono))) / period == pytest.approx(mean_trace, rel=1e-10)
    res = analyze(sys, "floquet")
    sum_sigma = np.sum(np.log(np.abs(res.diagnostics.multipliers))) / period
    assert sum_sigma == pytest.approx(mean_trace, rel=1e-9)
    # the identified modes (one per conjugate pair) carry the full sum twice over
    assert 2 * sum(md.sigma for md in res.modes) == pytest.approx(mean_trace, rel=1e-9)


@pytest.mark.parametrize("om", [0.2, 1.0, 2.5])
def test_damped_model_is_stable(om):
    res = analyze(FlapwiseModel(blade_stiffness_factors=(1.1, 0.95, 0.95)).system(om), "floquet")
    assert all(m.sigma < 0 for m in res.modes)
    assert np.abs(res.diagnostics.multipliers).max() < 1
