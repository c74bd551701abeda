"""Finite-element blade and tower beams against analytic solutions and published NREL 5-MW values."""
import numpy as np
import pytest
import scipy.optimize

from engine.models.turbine.beam import BladeBeam, TowerBeam
from engine.models.turbine.definition import BladeStructure, TowerStructure, load_turbine

L, M, EI = 10.0, 2.0, 3.0
OMEGA_REF = np.sqrt(EI / (M * L ** 4))      # frequency unit of the uniform beam, rad/s


def uniform_blade(twist=0.0, ei_edge=EI):
    x = np.array([0.0, 1.0])
    return BladeStructure(x, np.full(2, twist), np.full(2, M), np.full(2, EI), np.full(2, ei_edge))


def test_uniform_cantilever_matches_analytic():
    modes = BladeBeam(uniform_blade(), L, n_elements=20).modes(0.0, 0.0, 6)
    w = 2 * np.pi * modes.frequencies_hz / OMEGA_REF
    exact = np.array([1.875104069, 4.694091133, 7.854757438]) ** 2
    np.testing.assert_allclose(w[0::2], exact, rtol=2e-5)     # flap and edge are degenerate
    np.testing.assert_allclose(w[1::2], exact, rtol=2e-5)


@pytest.mark.parametrize("omega_bar, expected", [(1.0, 3.6816), (2.0, 4.1373), (3.0, 4.7973), (10.0, 11.2023)])
def test_rotating_uniform_beam_matches_wright_et_al(omega_bar, expected):
    """Flapwise frequencies of a rotating uniform cantilever (Wright, Smith, Thresher, Wang 1982,
    J. Appl. Mech. 49; no hub), and the edgewise relation omega_e^2 = omega_f^2 - Omega^2."""
    om = omega_bar * OMEGA_REF
    modes = BladeBeam(uniform_blade(), L, n_elements=20).modes(om, 0.0, 4)
    flap = 2 * np.pi * modes.frequency("flap1") / OMEGA_REF
    edge = 2 * np.pi * modes.frequency("edge1") / OMEGA_REF
    assert flap == pytest.approx(expected, abs=1e-4)
    assert edge == pytest.approx(np.sqrt(flap ** 2 - omega_bar ** 2), rel=1e-6)


def test_twist_rotates_principal_directions():
    """A blade twisted by 90 deg swaps flap and edge stiffness: the lower mode becomes in-plane."""
    soft_flap = uniform_blade(0.0, ei_edge=4 * EI)
    m0 = BladeBeam(soft_flap, L, n_elements=10).modes(0, 0, 2)
    assert m0.kinds == ("flap", "edge")
    m90 = BladeBeam(uniform_blade(np.pi / 2, ei_edge=4 * EI), L, n_elements=10).modes(0, 0, 2)
    assert m90.kinds == ("edge", "flap")
    np.testing.assert_allclose(m90.frequencies_hz, m0.frequencies_hz, rtol=1e-8)
    # pitch rotates the same way: the 0-twist blade pitched to 90 deg has its soft direction in plane
    mp = BladeBeam(soft_flap, L, n_elements=10).modes(0, np.pi / 2, 2)
    assert mp.kinds == ("edge", "flap")


def test_tower_with_tip_mass_matches_frequency_equation():
    mu = 0.7                                   # tip mass / beam mass
    tw = TowerStructure(np.array([0.0, 1.0]), np.full(2, M), np.full(2, EI), np.full(2, EI))
    modes = TowerBeam(tw, L, "fa", [[mu * M * L, 0], [0, 0]], n_elements=20).modes(2)

    def f(b):
        return 1 + np.cos(b) * np.cosh(b) + mu * b * (np.cos(b) * np.sinh(b) - np.sin(b) * np.cosh(b))

    exact = np.array([scipy.optimize.brentq(f, 0.5, 3), scipy.optimize.brentq(f, 3, 6.5)]) ** 2 * OMEGA_REF
    np.testing.assert_allclose(2 * np.pi * modes.frequencies_hz, exact, rtol=1e-5)


def test_tower_top_weight_at_euler_buckling_load_gives_zero_frequency():
    tw = TowerStructure(np.array([0.0, 1.0]), np.full(2, M), np.full(2, EI), np.full(2, EI))
    p_cr = np.pi ** 2 * EI / (4 * L ** 2)
    f0 = TowerBeam(tw, L, "fa", [[M * L, 0], [0, 0]], n_elements=20).modes(1).frequencies_hz[0]
    f = TowerBeam(tw, L, "fa", [[M * L, 0], [0, 0]], n_elements=20, top_weight=p_cr).modes(1).frequencies_hz[0]
    assert f < 1e-3 * f0
    fh = TowerBeam(tw, L, "fa", [[M * L, 0], [0, 0]], n_elements=20, top_weight=0.5 * p_cr).modes(1).frequencies_hz[0]
    assert 0.5 * f0 < fh < 0.8 * f0


@pytest.fixture(scope="module")
def nrel_blade():
    t = load_turbine()
    return BladeBeam(t.blades[0], t.blade_length, t.hub_radius, t.precone, n_elements=40), t


def test_nrel5mw_blade_modes_match_published(nrel_blade):
    """Jonkman et al. 2009, table 9-1 (FAST): 1st flap 0.6664, 1st edge 1.0793, 2nd flap 1.9337 Hz
    (our mass integrates the stations by the trapezoidal rule, 0.7 % below ElastoDyn's 17,740 kg)."""
    bb, _ = nrel_blade
    m = bb.modes(0.0, 0.0, 4)
    assert m.names[:3] == ("flap1", "edge1", "flap2")
    assert m.frequency("flap1") == pytest.approx(0.6664, rel=0.03)
    assert m.frequency("edge1") == pytest.approx(1.0793, rel=0.03)
    assert m.frequency("flap2") == pytest.approx(1.9337, rel=0.03)


def test_mesh_convergence(nrel_blade):
    bb, t = nrel_blade
    fine = BladeBeam(t.blades[0], t.blade_length, t.hub_radius, t.precone, n_elements=100).modes(0, 0, 3)
    np.testing.assert_allclose(bb.modes(0, 0, 3).frequencies_hz, fine.frequencies_hz, rtol=2e-3)


def test_centrifugal_stiffening_and_edge_near_cancellation(nrel_blade):
    """At rated speed flap modes stiffen clearly; for edge the centrifugal stiffening is nearly
    cancelled by the in-plane softening -Omega^2 int m u_edge^2."""
    bb, t = nrel_blade
    om = t.rated_rotor_speed
    m0, m1 = bb.modes(0.0, 0.0, 3), bb.modes(om, 0.0, 3)
    df1 = m1.frequency("flap1") ** 2 - m0.frequency("flap1") ** 2
    de1 = m1.frequency("edge1") ** 2 - m0.frequency("edge1") ** 2
    # Southwell: f^2 = f0^2 + k (Omega/2pi)^2 with k ~ 1.5-2 for flap, ~ 0.1-0.4 for edge
    k_flap = df1 / (om / 2 / np.pi) ** 2
    k_edge = de1 / (om / 2 / np.pi) ** 2
    assert 1.3 < k_flap < 2.5
    assert 0.0 < k_edge < 0.5
    assert m1.frequency("flap2") > m0.frequency("flap2") * 1.02
