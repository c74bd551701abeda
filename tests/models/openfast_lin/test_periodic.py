"""Periodic A(psi) from OpenFAST linearisation files and Floquet analysis of it.

A synthetic periodic system with a known answer (the anisotropic flapwise model, and the same with
first-order blade states added) is written as .lin files at many azimuths and imported back: the
fitted A(psi) must reproduce the model's A(psi) between the file azimuths, Floquet on it must
reproduce the engine's direct Floquet result, and the azimuth-averaged MBC (OpenFAST's answer)
must differ from it by the amount second-order perturbation theory predicts from the harmonics.
"""
from pathlib import Path

import numpy as np
import pytest

from engine.methods.registry import analyze
from engine.models import FlapwiseModel
from engine.models.openfast_lin.lin_set import load_lin_set
from engine.models.openfast_lin.mbc import mbc_average
from engine.models.openfast_lin.modes import lin_labelling
from engine.models.openfast_lin.periodic import (RESONANCE_LIMIT, AzimuthSamplingWarning, averaging_eigenvalue_shift,
                                                 periodic_fit, periodic_system)
from engine.io.lin_writer import write_system_lin_files
from engine.core.system import Coordinate, PeriodicSystem, State
from engine.core.validation import InputError

DATA = Path(__file__).resolve().parents[3] / "engine" / "data" / "openfast-lin"
ANISO = (1.1, 0.95, 0.95)


def _uniform(p, offset=0.05):
    return 2 * np.pi * np.arange(p) / p + offset


@pytest.fixture(scope="module")
def aniso_files(tmp_path_factory):
    system = FlapwiseModel(blade_stiffness_factors=ANISO).system(1.0)
    paths = write_system_lin_files(system, tmp_path_factory.mktemp("aniso"), _uniform(12))
    return system, load_lin_set(paths)


def test_states_tagged_from_descriptions(aniso_files):
    system, s = aniso_files
    ps = periodic_system(s)
    assert [st.name for st in ps.states] == system.state_names[:0] + [
        "flap_b1", "flap_b2", "flap_b3", "tilt", "yaw", "flap_b1_dot", "flap_b2_dot", "flap_b3_dot",
        "tilt_dot", "yaw_dot"]
    assert [(st.coordinate.local, st.coordinate.blade, st.order) for st in ps.states[:4]] == [
        ("flap", 1, 0), ("flap", 2, 0), ("flap", 3, 0), ("tilt", None, 0)]
    assert ps.rotor_speed == pytest.approx(1.0) and ps.n_blades == 3


def test_fit_reproduces_state_matrix_between_files(aniso_files):
    system, s = aniso_files
    fit = periodic_fit(s)
    assert fit.n_harmonics == 5 and fit.condition_number == pytest.approx(np.sqrt(2))
    assert fit.residual < 1e-12
    # the multi-blade matrix of this model has harmonics 1 and 2 only (stiffness anisotropy)
    norms = [np.linalg.norm(fit.coefficients[k]) for k in range(11)]
    assert min(norms[1:5]) > 1.0 and max(norms[5:]) < 1e-9
    assert 0.03 < fit.harmonic_ratio < 0.06
    ps = periodic_system(s)
    psi = np.linspace(0.01, 2 * np.pi, 17)  # not the file azimuths
    a_ref = system.state_matrix(psi)
    np.testing.assert_allclose(ps.state_matrix(psi), a_ref, rtol=0, atol=1e-10 * np.abs(a_ref).max())


def test_floquet_on_imported_files_reproduces_direct_floquet(aniso_files):
    system, s = aniso_files
    imported = analyze(periodic_system(s), method="floquet", labelling=lin_labelling(s))
    direct = analyze(system, method="floquet")
    np.testing.assert_allclose(imported.eigenvalues, direct.eigenvalues, rtol=1e-9)
    assert [m.harmonic_index for m in imported.modes] == [m.harmonic_index for m in direct.modes]
    assert [m.label for m in imported.modes] == ["flap BW", "flap S", "flap FW", "nacelle yaw", "tilt"]
    assert not imported.isotropic


def test_averaged_mbc_differs_as_anisotropy_predicts(aniso_files):
    system, s = aniso_files
    floquet = analyze(system, method="floquet").eigenvalues
    averaged = np.array([m.eigenvalue for m in mbc_average(s).modes])
    shift = averaging_eigenvalue_shift(periodic_fit(s))
    checked = 0
    for lam_avg in averaged:
        k = int(np.argmin(np.abs(shift.eigenvalues - lam_avg)))
        assert abs(shift.eigenvalues[k] - lam_avg) < 1e-9 * abs(lam_avg)  # average = F_0
        lam_floq = floquet[np.argmin(np.abs(floquet - lam_avg))]
        actual = lam_floq - lam_avg
        assert abs(actual) > 1e-5  # averaging loses something for every mode
        if shift.resonance[k] < RESONANCE_LIMIT:
            assert abs(actual - shift.shift[k]) < 0.2 * abs(actual)
            checked += 1
    assert checked == 2  # the nacelle modes; the flap modes interact (BW and FW are near 2P resonance)


def test_averaging_error_is_quadratic_in_anisotropy(tmp_path):
    diffs, reso = [], []
    for eps in (0.1, 0.05):
        f = (1 + eps, 1 - eps / 2, 1 - eps / 2)
        system = FlapwiseModel(blade_stiffness_factors=f).system(1.0)
        s = load_lin_set(write_system_lin_files(system, tmp_path / str(eps), _uniform(8)))
        shift = averaging_eigenvalue_shift(periodic_fit(s))
        up = shift.eigenvalues.imag > 0
        order = np.argsort(shift.eigenvalues[up].imag)
        diffs.append(np.abs(shift.shift[up][order]))
        reso.append(shift.resonance[up][order])
        # the estimate agrees with Floquet - average for the non-resonant modes
        floquet = analyze(system, method="floquet").eigenvalues
        for lam0, d, r in zip(shift.eigenvalues[up][order], shift.shift[up][order], reso[-1]):
            if r < RESONANCE_LIMIT:
                actual = floquet[np.argmin(np.abs(floquet - lam0))] - lam0
                assert abs(actual - d) < 0.2 * abs(actual)
    sel = (reso[0] < RESONANCE_LIMIT) & (reso[1] < RESONANCE_LIMIT)
    assert sel.sum() == 2
    np.testing.assert_allclose(diffs[0][sel] / diffs[1][sel], 4.0, rtol=0.05)


def _with_lag_states(system: PeriodicSystem, tau=2.0, gain=0.3, back=5.0) -> PeriodicSystem:
    """Add a first-order lag state per blade (a_j' = -tau a_j + gain theta_j'; theta_j'' -= back a_j)."""
    n = system.n_states
    states = tuple(system.states) + tuple(State(Coordinate(f"lag_{j}", "lag", j), None) for j in (1, 2, 3))

    def a_fun(psi):
        a0 = system.state_matrix(psi)
        a = np.zeros((a0.shape[0], n + 3, n + 3))
        a[:, :n, :n] = a0
        for j in range(3):
            a[:, n + j, n + j] = -tau
            a[:, n + j, 5 + j] = gain
            a[:, 5 + j, n + j] = -back
        return a

    return PeriodicSystem("lagged", states, system.rotor_speed, 3, a_fun)


def test_first_order_states_round_trip(tmp_path):
    system = _with_lag_states(FlapwiseModel(blade_stiffness_factors=ANISO).system(1.0))
    s = load_lin_set(write_system_lin_files(system, tmp_path, _uniform(8)))
    assert (s.layout.n_dof2, s.layout.n_dof1) == (5, 3)
    np.testing.assert_array_equal(s.layout.triplets1, [[10, 11, 12]])
    ps = periodic_system(s)
    assert [(st.coordinate.local, st.coordinate.blade, st.order) for st in ps.states[10:]] == [
        ("lag", 1, None), ("lag", 2, None), ("lag", 3, None)]
    psi = np.linspace(0, 6, 5)
    np.testing.assert_allclose(ps.state_matrix(psi), system.state_matrix(psi), atol=1e-9)
    iso = _with_lag_states(FlapwiseModel().system(1.0))
    r = mbc_average(load_lin_set(write_system_lin_files(iso, tmp_path / "iso", [0.2, 1.9, 4.4])))
    assert r.time_variation < 1e-12  # isotropic rotor with lag states: A_NR constant (T2q term right)


def test_isotropic_three_uneven_files_give_exact_floquet(tmp_path):
    system = FlapwiseModel().system(1.3)
    s = load_lin_set(write_system_lin_files(system, tmp_path, [0.0067, 2.0948, 5.7600]))
    with pytest.warns(AzimuthSamplingWarning, match=r"too uneven for 1 harmonic\(s\) .*fitting 0"):
        ps = periodic_system(s)  # default H drops to 0 for these uneven azimuths
    assert ps.parameters["n_harmonics"] == 0
    np.testing.assert_allclose(analyze(ps, method="floquet").eigenvalues,
                               analyze(system, method="floquet").eigenvalues, rtol=1e-9)


def test_too_few_or_uneven_azimuths():
    s = load_lin_set([DATA / "ws00_ws03" / f"ws03.0.{i}.lin" for i in (1, 13, 34)])
    with pytest.raises(InputError, match=r"n_harmonics = 2 needs at least 5 linearisation files .* has 3"):
        periodic_fit(s, n_harmonics=2)
    with pytest.warns(AzimuthSamplingWarning, match=r"uneven for 1 harmonic\(s\): .*condition number"):
        fit = periodic_fit(s, n_harmonics=1)
    assert fit.condition_number == pytest.approx(6.3067, rel=1e-4)
    with pytest.warns(AzimuthSamplingWarning, match="fitting 0 harmonic"):
        assert periodic_fit(s).n_harmonics == 0
    with pytest.raises(InputError, match="n_harmonics must be >= 0"):
        periodic_fit(s, n_harmonics=-1)


def test_clustered_azimuths_refused(tmp_path):
    system = FlapwiseModel().system(1.0)
    s = load_lin_set(write_system_lin_files(system, tmp_path, [0.0, 1e-3, 2e-3, 3e-3, 4e-3]))
    with pytest.raises(InputError, match=r"too uneven to fit 2 harmonic\(s\)"):
        periodic_fit(s, n_harmonics=2)


def test_sample_sets_floquet_close_to_averaged_mbc():
    """The real rotating sets: Floquet on the fitted periodic system stays close to OpenFAST's
    averaged MBC (nearly isotropic rotor), with the differences averaging hides."""
    for files in ([DATA / "5MW_Land_Lin_Rotating" / f"Main.{i}.lin" for i in (1, 12, 24)],):
        s = load_lin_set(files)
        ps = periodic_system(s)
        assert ps.parameters["n_harmonics"] == 1 and ps.parameters["harmonic_ratio"] < 0.01
        res = analyze(ps, method="floquet")
        avg = mbc_average(s)
        for m in avg.modes[3:]:  # the three lowest are overdamped-ish rotor-speed modes
            lam = res.eigenvalues[np.argmin(np.abs(res.eigenvalues - m.eigenvalue))]
            assert abs(lam - m.eigenvalue) < 0.02 * abs(m.eigenvalue)


def test_standstill_periodic_system_is_the_file(tmp_path):
    s = load_lin_set(DATA / "Standstill.1.lin")
    ps = periodic_system(s)
    np.testing.assert_array_equal(ps.state_matrix(1.0), s.state_matrices[0])
    other = tmp_path / "Standstill.2.lin"
    other.write_text((DATA / "Standstill.1.lin").read_text().replace(
        "Azimuth:                             0.0000 rad", "Azimuth:                             1.0000 rad"))
    with pytest.raises(InputError, match="at standstill .* separate configurations"):
        periodic_system(load_lin_set([DATA / "Standstill.1.lin", other]))
