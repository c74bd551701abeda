"""The four modal methods agree, invariants hold, hand-derived limits."""
import numpy as np
import pytest

from engine.methods.registry import analyze
from engine.core.coleman import coleman_state_matrix, time_invariance_error
from engine.models import EdgewiseModel, FlapwiseModel

ANISOTROPIC = (1.1, 0.95, 0.95)
METHODS = ["coleman", "floquet", "implicit-floquet", "hill"]


def rel(a, b):
    return np.max(np.abs(np.asarray(a) - np.asarray(b)) / np.abs(np.asarray(b)))


@pytest.fixture(scope="module")
def isotropic_results():
    out = {}
    for om in (0.3, 1.4, 3.0):
        system = FlapwiseModel().system(om)
        out[om] = {m: analyze(system, m) for m in METHODS}
    return out


@pytest.mark.parametrize("om", [0.3, 1.4, 3.0])
def test_isotropic_flapwise_all_methods_agree(isotropic_results, om):
    res = isotropic_results[om]
    ref = res["coleman"]
    assert ref.isotropic and ref.exact
    assert len(ref.modes) == 5
    for name in METHODS[1:]:
        r = res[name]
        assert r.success, r.message
        assert r.isotropic
        assert [m.label for m in r.modes] == [m.label for m in ref.modes]
        assert rel(r.frequencies_hz, ref.frequencies_hz) < 1e-8, name
        assert rel(r.damping_ratios, ref.damping_ratios) < 1e-8, name
        # frequency identification reproduces the Coleman frequency, not a shifted copy
        assert [m.harmonic_index for m in r.modes] == [m.harmonic_index for m in ref.modes]


def test_floquet_at_very_low_rotor_speed_matches_coleman():
    system = FlapwiseModel().system(0.05)
    ref = analyze(system, "coleman")
    r = analyze(system, "floquet")
    assert r.diagnostics.n_steps >= 4096
    assert rel(r.frequencies_hz, ref.frequencies_hz) < 1e-8
    assert rel(r.damping_ratios, ref.damping_ratios) < 1e-8


@pytest.mark.parametrize("om", [0.0, 0.7, 1.4])
def test_coleman_system_time_invariant_to_roundoff(om):
    psi = np.random.default_rng(1).uniform(0, 2 * np.pi, 12)
    a_b = coleman_state_matrix(FlapwiseModel().system(om), psi)
    assert time_invariance_error(a_b) < 1e-13
    a_b = coleman_state_matrix(FlapwiseModel(blade_stiffness_factors=ANISOTROPIC).system(om), psi)
    assert time_invariance_error(a_b) > 1e-3


def test_standstill_symmetric_mode_hand_derived():
    """At Omega = 0 the symmetric flap motion decouples (sum of cos, sin over blades vanish):
    J_b theta'' + c_b theta' + G_b theta = 0, lambda = -c_b/(2 J_b) + i sqrt(G_b/J_b - (c_b/2J_b)^2)."""
    model = FlapwiseModel()
    res = analyze(model.system(0.0), "coleman")
    sym = [m for m in res.modes if m.label == "1st flap collective"]
    assert len(sym) == 1
    sigma = -model.c_b / (2 * model.J_b)
    omega = np.sqrt(model.G_b / model.J_b - sigma ** 2)
    assert sym[0].sigma == pytest.approx(sigma, rel=1e-12)
    assert sym[0].frequency_hz == pytest.approx(omega / (2 * np.pi), rel=1e-12)
    assert abs(sym[0].eigenvalue) / (2 * np.pi) == pytest.approx(model.standstill_symmetric_frequency_hz(), rel=1e-12)
    undamped = analyze(FlapwiseModel(c_b=0, c_x=0, c_z=0).system(0.0), "coleman")
    assert np.max(np.abs(undamped.eigenvalues.real)) < 1e-12


@pytest.fixture(scope="module")
def anisotropic_results():
    system = FlapwiseModel(blade_stiffness_factors=ANISOTROPIC).system(1.4)
    return {m: analyze(system, m) for m in METHODS}


def test_anisotropic_floquet_hill_implicit_agree(anisotropic_results):
    fl = anisotropic_results["floquet"]
    assert not fl.isotropic and fl.exact
    hill = anisotropic_results["hill"]
    imp = anisotropic_results["implicit-floquet"]
    assert rel(hill.frequencies_hz, fl.frequencies_hz) < 1e-8
    assert rel(hill.damping_ratios, fl.damping_ratios) < 1e-8
    assert imp.success
    assert rel(imp.eigenvalues, fl.eigenvalues) < 1e-10
    co = anisotropic_results["coleman"]
    assert not co.isotropic and not co.exact and "approximation" in co.message
    # the averaged Coleman result is close to, but measurably different from, Floquet
    assert 1e-4 < rel(co.eigenvalues, fl.eigenvalues) < 5e-2


def test_implicit_floquet_converges_step_by_step(anisotropic_results):
    """All ten multipliers of the flapwise model have similar moduli (0.72..0.96), so Arnoldi
    needs the full Krylov space (10 integrations) and is then exact; stopping earlier is reported
    as not converged. (Early convergence on a large system: tests/methods/test_implicit_floquet_large.py.)"""
    fl = anisotropic_results["floquet"]
    imp = anisotropic_results["implicit-floquet"]
    assert imp.diagnostics.converged and imp.diagnostics.n_integrations == 10
    system = FlapwiseModel(blade_stiffness_factors=ANISOTROPIC).system(1.4)
    partial = analyze(system, "implicit-floquet", max_iterations=8)
    assert not partial.success and "did not converge" in partial.message
    assert rel(imp.eigenvalues, fl.eigenvalues) < 1e-10


def test_anisotropic_shapes_carry_extra_harmonics(anisotropic_results, isotropic_results):
    """Multi-blade (inertial-frame) spectra: only j = 0 for the isotropic rotor; the anisotropic
    rotor's modes have visible j != 0 components (at multiples of Omega)."""
    def side_band(mode, pos):
        spec = np.abs(mode.multiblade_spectrum[:, pos])
        centre = spec[mode.harmonics == 0].max()
        return spec[mode.harmonics != 0].max() / centre

    fl = anisotropic_results["floquet"]
    iso = isotropic_results[1.4]["floquet"]
    assert max(side_band(m, iso.position_indices) for m in iso.modes) < 1e-8
    assert min(side_band(m, fl.position_indices) for m in fl.modes) > 1e-3


@pytest.mark.parametrize("order, steps", [(4, (64, 128, 256, 512)), (6, (32, 64, 128, 256))])
def test_floquet_error_converges_at_the_propagator_order(order, steps):
    system = FlapwiseModel(blade_stiffness_factors=ANISOTROPIC).system(1.4)
    ref = analyze(system, "floquet", n_steps=8192, order=6).eigenvalues
    errs = [rel(analyze(system, "floquet", n_steps=n, order=order).eigenvalues, ref) for n in steps]
    orders = np.log2(np.array(errs[:-1]) / np.array(errs[1:]))
    assert np.all(orders > order - 0.3) and np.all(orders < order + 0.3), orders


def test_edgewise_coleman_floquet_agree_and_scale_with_rotor_speed():
    model = EdgewiseModel()
    r1 = {m: analyze(model.system(1.0), m) for m in ("coleman", "floquet")}
    assert r1["coleman"].isotropic
    assert [m.label for m in r1["coleman"].modes] == ["1st tower", "1st BW edge", "1st S edge", "1st FW edge"]
    assert rel(r1["floquet"].eigenvalues, r1["coleman"].eigenvalues) < 1e-8
    r2 = analyze(model.system(2.5), "floquet")
    # non-dimensional model: eigenvalues scale with Omega, damping ratios are unchanged
    assert rel(r2.eigenvalues, 2.5 * r1["coleman"].eigenvalues) < 1e-8
    assert rel(r2.damping_ratios, r1["coleman"].damping_ratios) < 1e-8


def test_sparse_shift_invert_hill_finds_the_band_of_interest(anisotropic_results):
    system = FlapwiseModel(blade_stiffness_factors=ANISOTROPIC).system(1.4)
    dense = {m.label: m for m in anisotropic_results["hill"].modes}
    band = analyze(system, "hill", shift=2j * np.pi * 1.5, n_eigenvalues=8)
    assert {m.label for m in band.modes} == {"1st yaw", "1st tilt"}
    for m in band.modes:
        assert abs(m.eigenvalue - dense[m.label].eigenvalue) / abs(m.eigenvalue) < 1e-10


def test_ordinals_of_labels():
    from engine.modal.labels import ordinal
    assert [ordinal(i) for i in (1, 2, 3, 4, 11, 12, 13, 21, 22, 112)] == \
        ["1st", "2nd", "3rd", "4th", "11th", "12th", "13th", "21st", "22nd", "112th"]
