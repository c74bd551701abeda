"""Independent check of the reference model matrices against MODELS.md (sections 1 and 2).

The matrices are re-typed here entry by entry from MODELS.md with plain loops at one azimuth
(no code shared with engine/models), so a sign or index slip in the vectorised model code fails.
"""
import numpy as np
import pytest

from engine.models import EdgewiseModel, FlapwiseModel

# MODELS.md section 1 parameter table
P = dict(J_b=4e6, J_x=8e6, J_z=6e6, G_b=8e7, G_x=7e8, G_z=4e8, c_b=1e5, c_x=1e6, c_z=8e5,
         m_b=12e3, L_s=4.0)


def flapwise_reference(psi, om, factors=(1.0, 1.0, 1.0), p=P):
    """M, C, K of MODELS.md section 1 at one blade-1 azimuth psi, written out entry by entry."""
    jb, J0 = p["J_b"], 3 * p["m_b"] * p["L_s"] ** 2
    x, z = 3, 4
    m = np.zeros((5, 5)); c = np.zeros((5, 5)); k = np.zeros((5, 5))
    for j in range(3):
        psij = psi + 2 * np.pi * j / 3
        cj, sj = np.cos(psij), np.sin(psij)
        m[j, j] = jb
        m[j, x] = jb * cj
        m[x, j] = jb * cj
        m[j, z] = -jb * sj
        m[z, j] = -jb * sj
        c[j, j] = p["c_b"]
        c[j, x] = -2 * om * jb * sj
        c[j, z] = -2 * om * jb * cj
        # C[x,j] = C[z,j] = 0
        k[j, j] = factors[j] * p["G_b"] + om ** 2 * jb
        k[x, j] = om ** 2 * jb * cj
        k[z, j] = -om ** 2 * jb * sj
        # K[j,x] = K[j,z] = 0
    m[x, x] = p["J_x"] + 1.5 * jb + J0
    m[z, z] = p["J_z"] + 1.5 * jb + J0
    c[x, x] = p["c_x"]
    c[x, z] = -3 * om * jb
    c[z, x] = +3 * om * jb
    c[z, z] = p["c_z"]
    k[x, x] = p["G_x"]
    k[z, z] = p["G_z"]
    return m, c, k


E = dict(e=0.04, J_t=400.0, S_b=2.0, k_t=600.0, c_t=8.0, k_b=15.0, c_b=0.1)


def edgewise_reference(psi, p=E):
    """Non-dimensional M, C, K of MODELS.md section 2 at one azimuth psi (entry by entry)."""
    t = 3
    m = np.zeros((4, 4)); c = np.zeros((4, 4)); k = np.zeros((4, 4))
    for j in range(3):
        psij = psi + 2 * np.pi * j / 3
        m[j, j] = 1.0
        m[j, t] = p["S_b"] * np.cos(psij)
        m[t, j] = p["S_b"] * np.cos(psij)
        c[j, j] = p["c_b"]
        c[t, j] = -2 * p["S_b"] * np.sin(psij)
        k[j, j] = p["k_b"] + p["e"] * p["S_b"]
        k[t, j] = -p["S_b"] * np.cos(psij)
    m[t, t] = p["J_t"]
    c[t, t] = p["c_t"]
    k[t, t] = p["k_t"]
    return m, c, k


AZIMUTHS = np.array([0.0, 0.3, 1.234, 2.0, np.pi, 5.1])


def test_flapwise_default_parameters_are_the_table_of_models_md():
    model = FlapwiseModel()
    for name, value in P.items():
        assert getattr(model, name) == value, name
    assert model.J_0 == pytest.approx(3 * 12e3 * 16.0, rel=1e-15)


@pytest.mark.parametrize("om", [0.0, 0.7, 1.4, 3.0])
@pytest.mark.parametrize("factors", [(1.0, 1.0, 1.0), (1.1, 0.95, 0.95), (0.9, 1.2, 1.05)])
def test_flapwise_matrices_match_models_md_entry_by_entry(om, factors):
    m_e, c_e, k_e = FlapwiseModel(blade_stiffness_factors=factors).mck(AZIMUTHS, om)
    for i, psi in enumerate(AZIMUTHS):
        m, c, k = flapwise_reference(psi, om, factors)
        # exact up to the last bit of cos/sin evaluation: compare with a tiny absolute floor
        np.testing.assert_allclose(m_e[i], m, rtol=1e-14, atol=1e-8)
        np.testing.assert_allclose(c_e[i], c, rtol=1e-14, atol=1e-8)
        np.testing.assert_allclose(k_e[i], k, rtol=1e-14, atol=1e-6)


def test_flapwise_state_matrix_is_the_second_order_form():
    """A = [[0, I], [-M^-1 K, -M^-1 C]] of METHODS.md from the reference M, C, K."""
    om = 1.4
    sys = FlapwiseModel(blade_stiffness_factors=(1.1, 0.95, 0.95)).system(om)
    a_e = sys.state_matrix(AZIMUTHS)
    for i, psi in enumerate(AZIMUTHS):
        m, c, k = flapwise_reference(psi, om, (1.1, 0.95, 0.95))
        a = np.block([[np.zeros((5, 5)), np.eye(5)],
                      [-np.linalg.solve(m, k), -np.linalg.solve(m, c)]])
        np.testing.assert_allclose(a_e[i], a, rtol=1e-12, atol=1e-12)
    # states: positions then velocities, blade coordinates tagged 1..3 with a common local name
    names = sys.state_names
    assert names == ["theta_1", "theta_2", "theta_3", "tilt", "yaw",
                     "theta_1_dot", "theta_2_dot", "theta_3_dot", "tilt_dot", "yaw_dot"]
    blades = [s.coordinate.blade for s in sys.states]
    assert blades == [1, 2, 3, None, None, 1, 2, 3, None, None]
    assert {s.coordinate.local for s in sys.states[:3]} == {"flap"}


def test_flapwise_psi_is_the_time_azimuth():
    """state_matrix_at_time(t) is A at psi = Omega t (azimuth zero at t = 0)."""
    sys = FlapwiseModel().system(1.4)
    t = np.array([0.0, 0.5, 2.0])
    np.testing.assert_array_equal(sys.state_matrix_at_time(t), sys.state_matrix(1.4 * t))


def test_edgewise_default_parameters_are_models_md():
    model = EdgewiseModel()
    for name, value in E.items():
        assert getattr(model, name) == value, name


@pytest.mark.parametrize("om", [1.0, 0.6, 2.5])
def test_edgewise_matrices_match_models_md_and_scale_with_rotor_speed(om):
    """Non-dimensional matrices match MODELS.md; with d/dt = Omega d/dpsi the dimensional system is
    (M, Omega C, Omega^2 K), so the exponents are Omega times the per-psi exponents."""
    model = EdgewiseModel()
    m_e, c_e, k_e = model.mck_nondimensional(AZIMUTHS)
    md, cd, kd = model.mck(AZIMUTHS, om)
    for i, psi in enumerate(AZIMUTHS):
        m, c, k = edgewise_reference(psi)
        np.testing.assert_allclose(m_e[i], m, rtol=1e-14, atol=1e-14)
        np.testing.assert_allclose(c_e[i], c, rtol=1e-14, atol=1e-14)
        np.testing.assert_allclose(k_e[i], k, rtol=1e-14, atol=1e-14)
        np.testing.assert_allclose(md[i], m, rtol=1e-14, atol=1e-14)
        np.testing.assert_allclose(cd[i], om * c, rtol=1e-14, atol=1e-14)
        np.testing.assert_allclose(kd[i], om ** 2 * k, rtol=1e-14, atol=1e-14)
    # eigenvalues of A at a fixed azimuth scale exactly with Omega
    lam1 = np.sort_complex(np.linalg.eigvals(EdgewiseModel().system(1.0).state_matrix(0.4)))
    lam = np.sort_complex(np.linalg.eigvals(EdgewiseModel().system(om).state_matrix(0.4)))
    np.testing.assert_allclose(lam, om * lam1, rtol=1e-11, atol=1e-11)
