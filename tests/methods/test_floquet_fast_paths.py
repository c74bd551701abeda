"""Closed-form Floquet factorisation of an isotropic rotor and Hill's method restricted to the
coupled harmonics, against the integrated Floquet analysis and the full hypermatrix."""
import numpy as np
import pytest

from engine.core.system import Coordinate, second_order_system
from engine.core.validation import InputError
from engine.methods.hill import harmonic_step
from engine.methods.registry import analyze
from engine.models import FlapwiseModel

ANISOTROPIC = (1.2, 0.9, 0.9)


def _rel(a, b):
    a, b = np.asarray(a), np.asarray(b)
    assert a.shape == b.shape
    return float(np.max(np.abs(a - b) / np.abs(b)))


def _eig_sets_close(a, b, tol):
    """Every eigenvalue of a has one of b within tol (relative) and vice versa (order-free)."""
    a, b = np.asarray(a), np.asarray(b)
    d = np.abs(a[:, None] - b[None, :]) / np.abs(b)[None, :]
    return a.size == b.size and d.min(axis=1).max() < tol and d.min(axis=0).max() < tol


@pytest.mark.parametrize("om", [0.7, 1.4, 3.0])
def test_closed_form_floquet_equals_integrated_for_isotropic_rotor(om):
    system = FlapwiseModel().system(om)
    closed = analyze(system, "floquet", closed_form=True)
    integrated = analyze(system, "floquet")
    assert closed.diagnostics.closed_form and not integrated.diagnostics.closed_form
    assert [m.label for m in closed.modes] == [m.label for m in integrated.modes]
    assert [m.harmonic_index for m in closed.modes] == [m.harmonic_index for m in integrated.modes]
    assert _rel(closed.eigenvalues, integrated.eigenvalues) < 1e-8
    np.testing.assert_allclose(np.sort(np.abs(closed.diagnostics.multipliers)),
                               np.sort(np.abs(integrated.diagnostics.multipliers)), rtol=1e-8)


def test_closed_form_is_not_used_for_an_anisotropic_rotor():
    system = FlapwiseModel(blade_stiffness_factors=ANISOTROPIC).system(1.4)
    res = analyze(system, "floquet", closed_form=True)
    assert not res.diagnostics.closed_form and res.diagnostics.n_steps >= 64


def _own_azimuth_system(eps=0.3, om=1.2):
    """Three uncoupled blades whose stiffness varies with their own azimuth,
    k_j = k (1 + eps cos psi_j), and a hub coordinate coupled to the blades' sum: in multi-blade
    coordinates only multiples of 3P remain."""
    coords = [Coordinate(f"flap_{j}", "flap", j) for j in (1, 2, 3)] + [Coordinate("hub", "hub")]

    def mck(psi):
        p = psi.size
        m = np.broadcast_to(np.diag([1.0, 1.0, 1.0, 3.0]), (p, 4, 4)).copy()
        m[:, 3, :3] = m[:, :3, 3] = 0.2
        c = np.broadcast_to(0.05 * np.eye(4), (p, 4, 4)).copy()
        k = np.zeros((p, 4, 4))
        for j in range(3):
            k[:, j, j] = 4.0 * (1 + eps * np.cos(psi + 2 * np.pi * j / 3))
        k[:, 3, 3] = 2.0
        return m, c, k

    return second_order_system("own-azimuth", coords, om, 3, mck)


def test_hill_keeps_only_the_coupled_harmonics_and_matches_the_full_hypermatrix():
    system = _own_azimuth_system()
    part = analyze(system, "hill", n_harmonics=12)
    full = analyze(system, "hill", n_harmonics=12, decouple=False)
    assert part.diagnostics.harmonic_step == 3 and full.diagnostics.harmonic_step == 1
    assert part.diagnostics.hypermatrix_size == 9 * 8 and full.diagnostics.hypermatrix_size == 25 * 8
    assert _eig_sets_close(part.eigenvalues, full.eigenvalues, 1e-10)
    ref = analyze(system, "floquet", n_steps=1024)
    assert _eig_sets_close(part.eigenvalues, ref.eigenvalues, 1e-8)


def test_harmonic_step_of_sampled_blocks():
    a = {0: np.eye(2), 3: np.ones((2, 2)), -3: np.ones((2, 2)), 6: 0.1 * np.ones((2, 2)), 1: np.zeros((2, 2))}
    assert harmonic_step(a) == 3
    assert harmonic_step({**a, 2: 1e-3 * np.ones((2, 2))}) == 1
    assert harmonic_step({0: np.eye(2), 1: np.zeros((2, 2))}) == 0


def test_hill_of_a_time_invariant_expansion_is_the_coleman_result():
    system = FlapwiseModel().system(1.4)
    res = analyze(system, "hill")
    assert res.diagnostics.hypermatrix_size == system.n_states
    assert _rel(res.eigenvalues, analyze(system, "coleman").eigenvalues) < 1e-10


@pytest.mark.parametrize("system", [FlapwiseModel(blade_stiffness_factors=ANISOTROPIC).system(1.4),
                                    _own_azimuth_system()], ids=["flapwise", "own-azimuth"])
def test_multiblade_integration_equals_the_blade_frame_one(system):
    """phi(t) = T(psi) phi_B(t) T(0)^-1: the same multipliers, identified modes and shapes from
    the integration in multi-blade coordinates as in the blade frame (converged step counts)."""
    mb = analyze(system, "floquet", n_steps=1024, multiblade=True)
    bl = analyze(system, "floquet", n_steps=1024)
    assert mb.diagnostics.multiblade and not bl.diagnostics.multiblade
    assert [m.label for m in mb.modes] == [m.label for m in bl.modes]
    assert [m.harmonic_index for m in mb.modes] == [m.harmonic_index for m in bl.modes]
    assert _rel(mb.eigenvalues, bl.eigenvalues) < 1e-9
    for a, b in zip(mb.modes, bl.modes):
        np.testing.assert_allclose(a.multiblade_spectrum, b.multiblade_spectrum, atol=1e-7)
        np.testing.assert_allclose(a.physical_spectrum, b.physical_spectrum, atol=1e-7)
        assert a.first_order_share == pytest.approx(b.first_order_share, abs=1e-9)


def test_multiblade_integration_is_more_accurate_for_the_same_steps():
    """A_B varies only by the anisotropy (here +-10 % stiffness): 32 steps in multi-blade
    coordinates beat 32 in the blade frame against 2048 (measured 1e3 times)."""
    system = FlapwiseModel(blade_stiffness_factors=ANISOTROPIC).system(1.4)
    ref = analyze(system, "floquet", n_steps=2048).eigenvalues
    err_mb = _rel(analyze(system, "floquet", n_steps=32, multiblade=True).eigenvalues, ref)
    err_bl = _rel(analyze(system, "floquet", n_steps=32).eigenvalues, ref)
    assert err_mb < err_bl / 10


def test_shape_samples_between_the_steps():
    """More shape samples than steps: the step ends are the plain samples, the monodromy is the
    same, and the samples between are those of a finer integration to the first order of the
    variation of A over a step."""
    from engine.core.propagator import Propagator
    system = FlapwiseModel(blade_stiffness_factors=ANISOTROPIC).system(1.4)
    prop = Propagator(system, 64)
    plain, mono = prop.fundamental_solution(64)
    sub, mono_sub = prop.fundamental_solution(256)
    np.testing.assert_allclose(mono_sub, mono, rtol=0, atol=1e-11 * np.abs(mono).max())
    np.testing.assert_allclose(sub[::4], plain, rtol=0, atol=1e-11 * np.abs(plain).max())
    fine, _ = Propagator(system, 256).fundamental_solution(256)
    err = np.abs(sub - fine).max() / np.abs(fine).max()
    assert 1e-12 < err < (2 * np.pi / 64) * 0.3   # h Omega times the stiffness variation (measured 5e-3)
    res = analyze(system, "floquet", n_steps=64, n_samples=256)
    assert _rel(res.eigenvalues, analyze(system, "floquet", n_steps=64).eigenvalues) < 1e-10
    with pytest.raises(InputError, match="n_samples must be a power of two"):
        analyze(system, "floquet", n_steps=64, n_samples=96)
