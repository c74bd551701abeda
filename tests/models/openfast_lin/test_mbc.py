"""Azimuth-averaged MBC3 in OpenFAST's convention.

Checked against (1) the reference numbers of openfast_toolbox's own tests for the same sample
files (linearization/tests/test_campbell_data.py), (2) an independent implementation written here
from the published MBC equations (Bir 2008, NREL/CP-500-42553: q_j = q0 + qc cos psi_j +
qs sin psi_j, x = L(psi) x_NR, x_NR' = L^-1 (A L - dL/dt) x_NR, built as dense matrices from the
blade azimuths, with a general inverse), (3) invariants (standstill: a static similarity keeps the
eigenvalues; isotropic rotor: A_NR identical at every azimuth and equal to the engine's Coleman).
"""
from pathlib import Path

import numpy as np
import pytest

from engine.methods.registry import analyze
from engine.models import FlapwiseModel
from engine.models.openfast_lin.lin_set import load_lin_set
from engine.models.openfast_lin.mbc import mbc3_matrices, mbc_average
from engine.io.lin_writer import write_system_lin_files

DATA = Path(__file__).resolve().parents[3] / "engine" / "data" / "openfast-lin"
MAIN = [DATA / "5MW_Land_Lin_Rotating" / f"Main.{i}.lin" for i in (1, 12, 24)]
WS03 = [DATA / "ws00_ws03" / f"ws03.0.{i}.lin" for i in (1, 13, 34)]


# -------------------------------------------------------------------------------------------------
# independent implementation (Bir 2008, first-order form of the transformation)
def bir_nonrotating_matrix(a, rotating_groups, n_dof2, psi, omega, omega_dot):
    """A_NR = L^-1 (A L - L') for one file, from scratch.

    ``rotating_groups``: list of (blade-1, blade-2, blade-3) position indices (0..n_dof2-1).
    Positions q = T q_NR; velocities q' = T q_NR' + Omega dT/dpsi q_NR.
    """
    n = a.shape[0]
    t = np.eye(n2 := n_dof2)
    dt = np.zeros((n2, n2))
    d2t = np.zeros((n2, n2))
    for grp in rotating_groups:
        for j, row in enumerate(grp):
            pj = psi + 2 * np.pi * j / 3
            t[row, grp] = [1.0, np.cos(pj), np.sin(pj)]
            dt[row, grp] = [0.0, -np.sin(pj), np.cos(pj)]
            d2t[row, grp] = [0.0, -np.cos(pj), -np.sin(pj)]
    L = np.zeros((n, n))
    L[:n2, :n2] = t
    L[n2:2 * n2, :n2] = omega * dt
    L[n2:2 * n2, n2:2 * n2] = t
    L[2 * n2:, 2 * n2:] = np.eye(n - 2 * n2)
    Ldot = np.zeros((n, n))  # d/dt of L with psi' = Omega, Omega' = omega_dot
    Ldot[:n2, :n2] = omega * dt
    Ldot[n2:2 * n2, :n2] = omega ** 2 * d2t + omega_dot * dt
    Ldot[n2:2 * n2, n2:2 * n2] = omega * dt
    return np.linalg.solve(L, a @ L - Ldot)


def independent_average(linset):
    speeds = linset.toolbox_rotor_speeds()
    om, omd = speeds.omega, speeds.omega_dot
    groups = [list(g) for g in linset.layout.triplets2]
    mats = [bir_nonrotating_matrix(a, groups, linset.layout.n_dof2, psi, w, wd)
            for a, psi, w, wd in zip(linset.state_matrices, linset.azimuths, om, omd)]
    return np.array(mats)


@pytest.mark.parametrize("files", [MAIN, WS03], ids=["Main", "ws03"])
def test_average_agrees_with_independent_implementation(files):
    s = load_lin_set(files)
    ours = mbc3_matrices(s)
    ref = independent_average(s)
    np.testing.assert_allclose(ours, ref, rtol=0, atol=1e-10 * np.abs(ref).max())
    lam_ours = np.sort_complex(np.linalg.eigvals(ours.mean(axis=0)))
    lam_ref = np.sort_complex(np.linalg.eigvals(ref.mean(axis=0)))
    np.testing.assert_allclose(lam_ours, lam_ref, rtol=1e-9, atol=1e-9)


def test_ws03_matches_openfast_toolbox_reference():
    # openfast_toolbox test_mbc3_ED_Azi3: Freq[:3] to 3 decimals, damping ratio (%) to 4 decimals
    r = mbc_average(load_lin_set(WS03))
    np.testing.assert_almost_equal(r.natural_frequencies_hz[:3], [0.31402747, 0.33140717, 0.6263423], 3)
    np.testing.assert_almost_equal(r.damping_ratios[:3] * 100, [0.43860177, 6.03443072, 2.48116647], 4)
    assert r.transformed and r.n_rigid_body == 2  # drivetrain free: generator and rotor azimuth


@pytest.mark.parametrize("name,freq,logdec", [
    ("Standstill.1.lin", [0.427, 0.450, 0.669], [1.9505, 2.1309, 5.0649]),
    ("Standstill_old.1.lin", [0.427, 0.449, 0.667], [1.9497, 2.1162, 5.0113]),
])
def test_standstill_matches_openfast_toolbox_reference(name, freq, logdec):
    r = mbc_average(load_lin_set(DATA / name))
    np.testing.assert_almost_equal(r.natural_frequencies_hz[:3], freq, 3)
    np.testing.assert_almost_equal(r.damping_ratios[:3] * 100 * 2 * np.pi, logdec, 4)


def test_standstill_transformation_keeps_eigenvalues():
    s = load_lin_set(DATA / "ws00_ws03" / "ws00.0.1.lin")
    r = mbc_average(s)
    lam = np.linalg.eigvals(s.state_matrices[0])
    lam = np.sort(np.abs(lam[lam.imag > 0]))
    # the toolbox's rotor speed includes the drivetrain-twist rate of the operating point (8.7e-6
    # rad/s here), so the transformation is a similarity only up to that
    np.testing.assert_allclose(np.sort([abs(m.eigenvalue) for m in r.modes]), lam, rtol=1e-7)


def test_rotating_set_documented_numbers():
    r = mbc_average(load_lin_set(MAIN))
    np.testing.assert_allclose(
        r.natural_frequencies_hz,
        [0.5878, 0.7225, 0.8416, 0.9371, 1.2371, 1.8373, 1.9870, 2.1337, 2.2561], atol=5e-5)
    np.testing.assert_allclose(r.damping_ratios[:5], [0.6311, 0.5253, 0.4401, 0.0163, 0.0124], atol=5e-5)
    assert 1e-3 < r.time_variation < 1e-2  # the 3 files' A_NR differ (gravity, 4-digit output)
    assert r.names[1:4] == ["flap1:a0", "flap1:a1", "flap1:b1"] and r.names[11] == "flap1:a0_dot"


def test_isotropic_rotor_time_invariant_and_equal_to_engine_coleman(tmp_path):
    system = FlapwiseModel().system(1.2)
    paths = write_system_lin_files(system, tmp_path, [0.3, 1.7, 2.9, 5.1])
    r = mbc_average(load_lin_set(paths))
    assert r.time_variation < 1e-12
    coleman = analyze(system, method="coleman")
    np.testing.assert_allclose(sorted(abs(m.eigenvalue) for m in coleman.modes),
                               r.natural_frequencies_hz * 2 * np.pi, rtol=1e-10)
    np.testing.assert_allclose(sorted(m.damping_ratio for m in coleman.modes),
                               sorted(r.damping_ratios), rtol=1e-9)
