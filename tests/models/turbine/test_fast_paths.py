"""The cheaper paths of the turbine operating point against the reference paths they replace:
the turbine's Floquet step count against 2048 steps, the derivatives of the section loads from
their structure against brute-force differences, the condensed Newton solve against a sparse LU,
the coarse Newton matrix against the full Jacobian, the closed-form Floquet factorisation of the
isotropic turbine against the integration, and Hill's method with only the 3P-coupled harmonics
against the Floquet result."""
import dataclasses

import numpy as np
import pytest
import scipy.sparse
import scipy.sparse.linalg

from engine.core.propagator import step_count
from engine.modal.labels import label_family
from engine.models.turbine.aeroelastic import AeroelasticModel
from engine.models.turbine.model import TurbineModel, floquet_step_count, multiblade_step_count
from engine.models.turbine.steady_state import CyclicTrapezoidSolver, isotropic_steady_state, periodic_steady_state


def _structural(result):
    """Eigenvalues of the modes the page shows (not the aero lag modes), by frequency."""
    return np.array([m.eigenvalue for m in result.modes if label_family(m.label) != "aero lag"])


def _shown_modes(result):
    return [m for m in result.modes if label_family(m.label) != "aero lag"]


def _labels(result):
    """Labels of the structural modes (how many heavily damped aero lag modes come out oscillating
    differs between methods and step counts; they are not shown)."""
    return [m.label for m in result.modes if label_family(m.label) != "aero lag"]


def _rel(a, b):
    assert a.shape == b.shape
    return float(np.max(np.abs(a - b) / np.abs(b)))


@pytest.fixture(scope="module")
def shear():
    return TurbineModel.operating_point(11.4, shear_exponent=0.3)


@pytest.mark.parametrize("wind_speed, conditions", [
    (11.4, dict(shear_exponent=0.3)),
    (4.0, dict(shear_exponent=0.3)),
    (6.0, dict(shear_exponent=0.3)),
    (8.0, dict(shear_exponent=0.3)),
    (4.0, dict(ice_mass=500.0, gravity=True, tilt=True)),
    (11.4, dict(ice_mass=500.0, gravity=True, tilt=True)),
])
def test_turbine_step_count_keeps_modes_within_1e6_of_2048_steps(wind_speed, conditions):
    """The page's Floquet analysis (multi-blade coordinates, :func:`multiblade_step_count`) and
    the blade-frame one (:func:`floquet_step_count`) against 2048 blade-frame steps: the same
    labels, the shown eigenvalues within 1e-6 (measured: multi-blade 1.4e-9 to 3.3e-8 with half
    the blade-frame steps at 4 to 8 m/s; blade frame 2e-8 to 4e-7)."""
    model = TurbineModel.operating_point(wind_speed, **conditions)
    n = floquet_step_count(model.system())
    assert n == {11.4: 64, 8.0: 128, 6.0: 128, 4.0: 256}[wind_speed]  # 4 m/s: 2.4 rpm on the schedule, T = 25 s
    n_mb = multiblade_step_count(model.system())
    assert n_mb == {11.4: 64, 8.0: 64, 6.0: 64, 4.0: 128}[wind_speed]
    fast = model.modes("floquet")
    blade = model.modes("floquet", multiblade=False)
    ref = model.modes("floquet", n_steps=2048, multiblade=False)
    assert fast.diagnostics.n_steps == n_mb and fast.diagnostics.multiblade
    assert blade.diagnostics.n_steps == n and not blade.diagnostics.multiblade
    assert _labels(fast) == _labels(ref) == _labels(blade) and len(_labels(ref)) >= 14
    assert _rel(_structural(fast), _structural(ref)) < 1e-7
    assert _rel(_structural(blade), _structural(ref)) < 1e-6
    # the mean multi-blade shapes (what Campbell sweeps track) agree with the reference's
    for a, b in zip(_shown_modes(fast), _shown_modes(ref)):
        va, vb = a.mean_shape(multiblade=True), b.mean_shape(multiblade=True)
        assert abs(np.vdot(va, vb)) ** 2 / (np.vdot(va, va).real * np.vdot(vb, vb).real) > 1 - 1e-6
    assert step_count(model.system()) >= 4 * n   # the generic rule (calibrated to ~1e-9)


def test_multiblade_step_count_falls_back_to_the_blade_frame_count_with_strong_anisotropy():
    """Above a variation of A_B of 1e-2 (here 5 t of ice: 3.8e-2) the halved counts are not
    accurate enough (2e-6 at 4 m/s): the multi-blade integration keeps the blade-frame count."""
    from engine.core.coleman import isotropy_check
    model = TurbineModel.operating_point(4.0, ice_mass=5000.0)
    assert isotropy_check(model.system()).variation > 1e-2
    assert multiblade_step_count(model.system()) == floquet_step_count(model.system()) == 256


@pytest.mark.parametrize("conditions", [dict(shear_exponent=0.3), dict(shear_exponent=0.2, yaw_error=np.radians(10.0))])
def test_section_derivatives_match_brute_force_differences_in_shear(shear, conditions):
    """The position derivatives come from the velocity derivatives and dV/dz of the shear, the
    separation derivatives from one forward difference (the loads are linear in f): the state
    matrix equals central differences of the nonlinear right-hand side in every state."""
    am = shear.aeroelastic
    am = AeroelasticModel(am.structure, am.rotor, dataclasses.replace(am.conditions, **conditions))
    psi = np.array([0.4, 2.5])
    y = isotropic_steady_state(am).at(psi)
    a = am.jacobian(psi, y)
    n_st = am.n_states
    h = np.r_[np.full(am.n, 1e-4), np.full(am.n, 1e-3), np.full(am.nf, 1e-4)]
    brute = np.empty_like(a)
    for i in range(n_st):
        e = np.zeros(n_st)
        e[i] = h[i]
        brute[:, :, i] = (am.derivative(psi, y + e) - am.derivative(psi, y - e)) / (2 * h[i])
    scale = np.abs(brute).max(axis=1, keepdims=True) + 1e-12
    assert np.max(np.abs(a - brute) / scale) < 1e-5
    # the shear terms are there: without the position derivatives the matrix differs
    assert np.abs(am.aero_terms(psi, y, derivatives=True).d_force_q).max() > 0


def test_condensed_newton_solve_equals_sparse_lu():
    rng = np.random.default_rng(3)
    m, n, h = 12, 7, 0.1
    a = rng.normal(size=(m, n, n)) - 3.0 * np.eye(n)
    rhs = rng.normal(size=m * n)
    eye = np.eye(n)
    prev = np.roll(np.arange(m), 1)
    rows, cols, vals = [], [], []
    for i in range(m):
        for j, blk in ((i, eye - 0.5 * h * a[i]), (prev[i], -eye - 0.5 * h * a[prev[i]])):
            r, c = np.meshgrid(np.arange(n) + i * n, np.arange(n) + j * n, indexing="ij")
            rows.append(r.ravel()), cols.append(c.ravel()), vals.append(blk.ravel())
    mat = scipy.sparse.csc_matrix((np.concatenate(vals), (np.concatenate(rows), np.concatenate(cols))),
                                  shape=(m * n, m * n))
    ref = scipy.sparse.linalg.spsolve(mat, rhs)
    np.testing.assert_allclose(CyclicTrapezoidSolver(a, h).solve(rhs), ref, rtol=1e-10, atol=1e-12)


def test_coarse_newton_matrix_gives_the_same_periodic_state(shear):
    am = shear.aeroelastic
    start = isotropic_steady_state(am)
    fast = periodic_steady_state(am, initial=start)              # Newton matrix from 16 nodes
    full = periodic_steady_state(am, initial=start, jacobian_nodes=None)
    assert fast.residual < 1e-9 and full.residual < 1e-9
    assert np.abs(fast.states - full.states).max() <= 1e-10 * np.abs(full.states).max()


def test_isotropic_turbine_closed_form_floquet_equals_integration(shear):
    iso = shear.isotropic_reference()
    assert iso is not None and iso.is_isotropic
    closed = iso.modes("floquet")
    assert closed.diagnostics.closed_form and closed.diagnostics.n_steps is None
    integrated = iso.modes("floquet", closed_form=False, n_steps=256)
    assert not integrated.diagnostics.closed_form
    assert _labels(closed) == _labels(integrated)
    assert _rel(_structural(closed), _structural(integrated)) < 1e-8
    both = [(a, b) for a in closed.modes for b in integrated.modes
            if label_family(a.label) != "aero lag" and a.label == b.label]
    assert len(both) == len(_labels(closed))
    for a, b in both:
        assert a.harmonic_index == b.harmonic_index
        assert abs(a.first_order_share - b.first_order_share) < 1e-6


def test_hill_in_shear_uses_3p_harmonics_and_matches_floquet(shear):
    hill = shear.modes("hill")
    assert hill.diagnostics.harmonic_step == 3
    assert hill.diagnostics.hypermatrix_size == 9 * shear.system().n_states   # r = -12, -9, ..., 12
    ref = shear.modes("floquet", n_steps=512)
    assert _labels(hill) == _labels(ref)
    assert _rel(_structural(hill), _structural(ref)) < 1e-6


def _reference_exponents(model, n_steps=1024):
    """Characteristic exponents of ``model`` from a tight reference path that shares none of the
    fast paths: the periodic steady state with the full Newton matrix to a residual tolerance of
    1e-12, the monodromy as the product of scipy.linalg.expm of the sixth-order Magnus exponents of
    ``n_steps`` steps (no batched exponential, no balancing), and its eigenvalues (1/s, principal
    branch)."""
    import scipy.linalg

    from engine.core.propagator import magnus_exponents
    from engine.models.turbine.linearization import linearize
    am = model.aeroelastic
    # the isotropic start to 1e-12 (at 1e-13 its residual floor, 2.3e-10 in the ~1e6 N generalised
    # forces, is above the 1e3 tol the Newton test asks)
    steady = periodic_steady_state(am, n_intervals=model.n_intervals, tol=1e-12,
                                   initial=isotropic_steady_state(am, tol=1e-12), jacobian_nodes=None)
    system = linearize(am, steady)
    mono = np.eye(system.n_states)
    for omega in magnus_exponents(system, n_steps):
        mono = scipy.linalg.expm(omega) @ mono
    return np.log(np.linalg.eigvals(mono).astype(complex)) / system.period, system.period


@pytest.mark.parametrize("wind_speed, conditions", [
    (11.4, dict(shear_exponent=0.3)),
    (4.0, dict(shear_exponent=0.3)),
    (6.0, dict(shear_exponent=0.3)),
    (8.0, dict(shear_exponent=0.3)),
])
def test_operating_point_eigenvalues_within_1e6_of_a_tight_reference(wind_speed, conditions):
    """The page's point (``model.modes()``: steady state, linearisation, Floquet with the turbine's
    step count) against the tight reference path: every shown mode (not the aero lag modes) has a
    reference multiplier within 1e-6 of its eigenvalue, relative (the identified eigenvalue
    lambda = ln(rho)/T + i k Omega, compared on the multiplier rho = exp(lambda T) and mapped back
    on the same branch). Measured with the multi-blade integration: 1.5e-9 at rated (64 steps),
    3e-8 at 4 m/s (128 steps), 1.4e-9 and 7e-9 at 6 and 8 m/s (64 steps); in the blade frame it
    was 4.0e-7 at rated (64 steps) and 7e-8 at 4 m/s (256 steps)."""
    model = TurbineModel.operating_point(wind_speed, **conditions)
    fast = model.modes()
    shown = _structural(fast)
    assert len(shown) >= 14
    ref, period = _reference_exponents(model)
    worst = 0.0
    for lam in shown:
        # distance on the unit of the branch: the reference exponent shifted by the identified
        # harmonic, ln(rho_ref / rho) / T added to lambda
        shift = np.log(np.exp((ref - lam) * period)) / period
        worst = max(worst, float(np.min(np.abs(shift))) / abs(lam))
    assert worst < 1e-6


def test_preload_fills_the_per_process_caches_a_forked_sweep_worker_inherits():
    from engine.models.turbine import model as turbine_model
    from engine.models.turbine.structure import structural_basis
    structural_basis.cache_clear()
    turbine_model._aero_rotor.cache_clear()
    TurbineModel(shear_exponent=0.3).preload()
    assert structural_basis.cache_info().currsize == 1
    assert turbine_model._aero_rotor.cache_info().currsize == 1
    TurbineModel(aero=False, rpm=10.0, pitch=0.0).preload()   # structure only: no aerodynamic rotor
    assert turbine_model._aero_rotor.cache_info().currsize == 1


def test_contracted_point_hessians_equal_the_full_second_derivatives(shear):
    """K's second-derivative term sum_p sum_x w_px p_kl[p, x] from the factored Hessians (one
    product) equals the contraction of the full p_kl (P, 3, n, n), shortening terms included."""
    st = dataclasses.replace(shear, ice_mass=800.0).structure
    hess = st._kinematics(0.7)[3]
    pkl = st.point_kinematics(0.7)[3]
    assert np.any(hess.shortening)
    w = np.random.default_rng(1).normal(size=(pkl.shape[0], 3))
    full = np.einsum("px,pxkl->kl", w, pkl)
    np.testing.assert_allclose(hess.contracted(w), full, rtol=0, atol=1e-13 * np.abs(full).max())
    assert st.point_kinematics(0.7, hessian=False)[3] is None
