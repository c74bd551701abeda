"""Aeroelastic coupling: section kinematics against the structure, rigid-rotor loads against the
BEM, linearisation against brute-force differences and step-size insensitivity."""
import dataclasses

import numpy as np
import pytest

from engine.models.turbine.aeroelastic import AeroelasticModel
from engine.models.turbine.model import TurbineModel
from engine.models.turbine.steady_state import isotropic_steady_state


@pytest.fixture(scope="module")
def rated():
    return TurbineModel(wind_speed=11.4, rpm=12.1, pitch=0.0, gravity=False)


def _model(base, **cond):
    am = base.aeroelastic
    c = dataclasses.replace(am.conditions, **cond)
    return AeroelasticModel(am.structure, am.rotor, c)


def test_undeformed_sections_reproduce_bem(rated):
    am = rated.aeroelastic
    psi = am.bem.azimuth[:3]
    y = np.zeros((psi.size, am.n_states))
    y[:, 2 * am.n:] = am.static_separation(psi)
    t = am.aero_terms(psi, y)
    # blade 1 at the BEM azimuths: same angle of attack and normal force as the BEM
    np.testing.assert_allclose(t.loads.angle_of_attack[:, 0], am.bem.angle_of_attack[:3], atol=1e-10)
    fx = np.einsum("psx,psx->ps", t.section_force[:, 0], am.kinematics.at(psi).cone_normal[:, 0])
    np.testing.assert_allclose(fx, am.bem.normal_force[:3], rtol=1e-9, atol=1e-6)


def test_section_positions_match_structure_chain(rated):
    am = rated.aeroelastic
    s = am.structure
    ng = s.basis.blade_z0.size
    for psi in (0.3, 2.0):
        y0 = s.point_kinematics(psi)[4]
        kin = am.kinematics.at(np.array([psi]))
        for j in range(3):
            np.testing.assert_allclose(am.kinematics.interp @ y0[j * ng:(j + 1) * ng], kin.position[0, j],
                                       atol=1e-9)


def test_jacobian_fourier_fit_exact_off_grid(rated):
    am = rated.aeroelastic
    s = am.structure
    ng = s.basis.blade_z0.size
    psi = 1.2345
    jac = s.point_kinematics(psi)[0]
    kin = am.kinematics.at(np.array([psi]))
    for j in range(3):
        np.testing.assert_allclose(np.einsum("sp,pxk->sxk", am.kinematics.interp, jac[j * ng:(j + 1) * ng]),
                                   kin.jacobian[0, j], atol=1e-10)


def test_rotation_jacobian_consistent_with_slope(rated):
    """dJ/dr = G x e_s (rotation of the blade axis), rigid columns exactly, bending approximately."""
    am = rated.aeroelastic
    kin = am.kinematics.at(np.array([0.7]))
    k = 12                                   # outboard sections k, k+1
    r = am.kinematics.radius
    dj = (kin.jacobian[0, :, k + 1] - kin.jacobian[0, :, k]) / (r[k + 1] - r[k])    # (B, 3, n)
    g = 0.5 * (kin.rotation_jacobian[0, :, k] + kin.rotation_jacobian[0, :, k + 1])
    gxe = np.cross(np.swapaxes(g, 1, 2), kin.span_axis[0, :, k][:, None, :], axis=-1)
    gxe = np.swapaxes(gxe, 1, 2)
    rigid = [i for i, c in enumerate(am.structure.coordinates) if not c.is_blade]
    np.testing.assert_allclose(dj[:, :, rigid], gxe[:, :, rigid], atol=1e-9)
    blade = [0, 1, 2]
    err = np.abs(dj[0][:, blade] - gxe[0][:, blade]).max()
    assert err < 1e-2 * np.abs(dj[0][:, blade]).max()    # secant over 4 m vs mean slope: O(h^2)


@pytest.mark.parametrize("axes", ["exact", "aerodyn"])
def test_linearisation_matches_brute_force_differences(rated, axes):
    """A from the chained local-input differences = central differences of the full nonlinear
    right-hand side in every state (the rigid rotation's columns by the equivariance of the
    loads), with either section axes."""
    am = rated.aeroelastic if axes == "exact" else _model(rated, section_axes=axes)
    st = isotropic_steady_state(am)
    psi = np.array([0.4])
    y = st.at(psi)
    a = am.jacobian(psi, y)[0]
    n_st = am.n_states
    h = np.r_[np.full(am.n, 1e-4), np.full(am.n, 1e-3), np.full(am.nf, 1e-4)]
    brute = np.empty((n_st, n_st))
    for i in range(n_st):
        e = np.zeros(n_st)
        e[i] = h[i]
        brute[:, i] = (am.derivative(psi, y + e)[0] - am.derivative(psi, y - e)[0]) / (2 * h[i])
    scale = np.abs(brute).max(axis=0) + 1e-12
    assert np.max(np.abs(a - brute) / scale) < 1e-5


@pytest.mark.parametrize("scale", [0.1, 10.0])
def test_aero_derivatives_insensitive_to_perturbation_size(rated, scale):
    am = rated.aeroelastic
    st = isotropic_steady_state(am)
    psi = np.array([0.0, 1.1])
    ref = am.jacobian(psi, st.at(psi))
    other = _model(rated, perturbation_scale=scale).jacobian(psi, st.at(psi))
    assert np.abs(other - ref).max() <= 1e-6 * np.abs(ref).max()
    col = np.abs(ref).max(axis=1, keepdims=True) + 1e-9
    assert np.max(np.abs(other - ref) / col) < 1e-5


def test_quasi_steady_has_no_separation_states(rated):
    m = dataclasses.replace(rated, dynamic_stall=False)
    sys_ = m.system()
    assert sys_.n_states == 2 * m.structure.n
    assert sys_.mck_function is not None
    full = rated.system()
    seps = [s for s in full.states if s.order is None]
    assert len(seps) == 3 * 14          # the 14 interior nodes with lift (the tip node is quasi-steady)
    assert {s.coordinate.blade for s in seps} == {1, 2, 3}
    assert "f_s07" in {s.coordinate.local for s in seps}
