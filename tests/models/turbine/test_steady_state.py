"""Steady state of the aeroelastic turbine: single azimuth (isotropic) and periodic finite
differences (shear, gravity, icing)."""
import dataclasses

import numpy as np
import pytest

from engine.models.turbine.model import TurbineModel
from engine.models.turbine.steady_state import periodic_steady_state


@pytest.fixture(scope="module")
def iso():
    return TurbineModel(wind_speed=11.4, rpm=12.1, pitch=0.0, gravity=False, tilt=False)


@pytest.fixture(scope="module")
def shear():
    return TurbineModel(wind_speed=11.4, rpm=12.1, pitch=0.0, gravity=False, shear_exponent=0.2)


def test_isotropic_state_constant_in_blade_frames(iso):
    am, st = iso.aeroelastic, iso.steady_state
    assert not st.periodic
    q = st.states[0, :am.n]
    np.testing.assert_allclose(q[0:3], q[3:6], rtol=1e-9, atol=1e-12)
    np.testing.assert_allclose(q[0:3], q[6:9], rtol=1e-9, atol=1e-12)
    # the state is an equilibrium at every azimuth, not only at the solved one
    psi = np.linspace(0, 2 * np.pi, 7)[:-1] + 0.1
    rate = am.derivative(psi, st.at(psi))
    assert np.abs(rate).max() < 1e-8


def test_rated_loads_close_to_bem(iso):
    """Deflected rotor with frozen induction: thrust and power within a few percent of the
    rigid-rotor BEM; tip deflection downwind of a few metres."""
    s = iso.steady()
    bem = iso.aeroelastic.bem
    assert abs(s.thrust / bem.thrust - 1) < 0.1
    assert abs(s.power / bem.power - 1) < 0.1
    assert 3.0 < s.tip_flap_deflection < 8.0
    assert abs(s.tip_edge_deflection) < 1.5
    assert s.power == pytest.approx(s.torque * iso.rotor_speed)


def test_periodic_state_in_shear_satisfies_equations(shear):
    am, st = shear.aeroelastic, shear.steady_state
    assert st.periodic and st.residual < 1e-9
    y, psi = st.states, st.azimuths
    m = psi.size
    h = 2 * np.pi / am.rotor_speed / m
    f = am.derivative(psi, y)
    prev = np.roll(np.arange(m), 1)
    res = (y - y[prev]) - 0.5 * h * (f + f[prev])      # the cyclic trapezoidal equations
    assert np.abs(res).max() < 1e-9 * np.abs(y).max()
    q = y[:, :am.n]
    # the rotor sees the shear: blade deflection varies over the revolution
    assert np.ptp(q[:, 0]) > 0.05
    # 3-fold symmetry of an isotropic rotor: blade 2 at psi = blade 1 at psi + 2 pi / 3
    np.testing.assert_allclose(q[:, 3:6], np.roll(q[:, 0:3], -m // 3, axis=0), rtol=1e-7, atol=1e-9)


def test_periodic_state_converges_with_intervals(shear):
    """Trapezoidal rule: refinement 48 -> 96 intervals changes the state by O(h^2), little."""
    am = shear.aeroelastic
    coarse = shear.steady_state
    fine = periodic_steady_state(am, n_intervals=96, initial=coarse)
    psi = coarse.azimuths
    diff = np.abs(fine.at(psi)[:, :am.n] - coarse.states[:, :am.n]).max()
    assert diff < 2e-3 * np.ptp(coarse.states[:, 0])


def test_periodic_state_with_ice_is_1p_periodic():
    m = TurbineModel(wind_speed=11.4, rpm=12.1, pitch=0.0, gravity=True, ice_mass=1000.0, tilt=False)
    am, st = m.aeroelastic, m.steady_state
    assert st.periodic and st.residual < 1e-9
    q = st.states[:, :am.n]
    shifted = np.roll(q[:, 0:3], -st.azimuths.size // 3, axis=0)
    assert np.abs(q[:, 3:6] - shifted).max() > 1e-3          # blades no longer equivalent
    # gravity: 1P edgewise variation of the tip in the blade frame
    assert np.ptp(q[:, 1]) > 0.05


def test_yaw_error_periodic_and_less_power():
    base = TurbineModel(wind_speed=8.0, rpm=9.16, pitch=0.0, gravity=False, tilt=False)
    yawed = dataclasses.replace(base, yaw_error=20.0)
    assert base.is_isotropic and not yawed.is_isotropic
    s0, s1 = base.steady(), yawed.steady()
    assert s1.periodic and s1.residual < 1e-9
    # no skewed-wake model: power drops roughly like cos^2..cos^3 of the yaw error
    ratio = s1.power / s0.power
    assert np.cos(np.radians(20)) ** 3.5 < ratio < np.cos(np.radians(20)) ** 1.5
    assert s1.tip_flap_range[1] - s1.tip_flap_range[0] > 0.05


def test_model_input_errors_name_parameter_and_range():
    from engine.core.validation import InputError
    for kw, word in ((dict(wind_speed=-1.0), "wind_speed"), (dict(pitch=91.0), "pitch"),
                     (dict(pitch=-10.5), "pitch"), (dict(ice_mass=-2.0), "ice_mass"),
                     (dict(shear_exponent=1.5), "shear_exponent"), (dict(pitch_offsets=(0, 0, 20)), "pitch_offsets")):
        with pytest.raises(InputError, match=word):
            TurbineModel(**{"rpm": 10.0, "pitch": 0.0, **kw})
    with pytest.raises(InputError, match="operating point"):
        TurbineModel.operating_point(2.0)
    with pytest.raises(InputError, match="operating point"):
        TurbineModel(wind_speed=40.0)
