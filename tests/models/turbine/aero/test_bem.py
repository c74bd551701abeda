"""Steady BEM of the NREL 5-MW rotor: published performance, momentum balance per annulus,
independent fixed-point solution, symmetry and shear, input errors."""
import dataclasses

import numpy as np
import pytest

from engine.models.turbine.aero.bem import rotor_polar_lookup, steady_bem
from engine.models.turbine.aero.rotor import load_aero_rotor
from engine.models.turbine.schedule import load_operating_schedule
from engine.core.validation import InputError


@pytest.fixture(scope="module")
def rotor():
    return load_aero_rotor()


@pytest.fixture(scope="module")
def flat_rotor(rotor):
    """No tilt and no cone: an axisymmetric rotor in uniform axial inflow."""
    return dataclasses.replace(rotor, shaft_tilt=0.0, precone=0.0)


def test_rated_point_matches_published_numbers(rotor):
    # NREL/TP-500-38060: rated 11.4 m/s, 12.1 rpm, 0 deg pitch; aerodynamic power about 5.3-5.5 MW
    r = steady_bem(rotor, 11.4, 12.1, 0.0)
    assert r.success
    assert 5.3e6 < r.power < 5.5e6
    assert 7.0e5 < r.thrust < 8.0e5
    assert r.power == pytest.approx(r.torque * 12.1 * np.pi / 30, rel=1e-12)
    assert 0.45 < r.power_coefficient < 16 / 27


def test_schedule_8ms_power(rotor):
    op = load_operating_schedule().at(8.0)
    r = steady_bem(rotor, 8.0, op.rpm, op.pitch_deg)
    assert 1.85e6 < r.power < 2.1e6
    assert 3.5e5 < r.thrust < 4.2e5


def test_above_rated_schedule_holds_power_near_rated(rotor):
    sched = load_operating_schedule()
    for ws in (14.0, 18.0, 24.0):
        op = sched.at(ws)
        r = steady_bem(rotor, ws, op.rpm, op.pitch_deg)
        assert 5.0e6 < r.power < 5.8e6, ws   # pitch schedule keeps ~5.3 MW mechanical power
        assert r.thrust < 5.0e5, ws           # thrust falls above rated


def test_momentum_balance_per_annulus(flat_rotor):
    """Blade-element and momentum forces agree per annulus where the momentum branch applies:
    B N'_L = 4 pi r rho V_x^2 a (1 - a) F and B T'_L = 4 pi r rho V_x (1 - a) V_y a' F (lift parts,
    drag excluded from the induction as in AeroDyn's AIDrag/TIDrag = False)."""
    rot = flat_rotor
    for ws, rpm in ((8.0, 9.1311), (11.4, 12.1)):
        r = steady_bem(rot, ws, rpm, 0.0)
        a, ap, F, phi = r.axial_induction[0], r.tangential_induction[0], r.loss_factor[0], r.inflow_angle[0]
        q = 0.5 * rot.air_density * r.relative_speed[0] ** 2 * rot.chord
        lift_n = rot.n_blades * q * r.cl[0] * np.cos(phi)
        lift_t = rot.n_blades * q * r.cl[0] * np.sin(phi)
        vx, vy, rad = r.normal_velocity[0], r.tangential_velocity[0], rot.radius
        mom_n = 4 * np.pi * rad * rot.air_density * vx ** 2 * a * (1 - a) * F
        mom_t = 4 * np.pi * rad * rot.air_density * vx * (1 - a) * vy * ap * F
        use = rot.has_dynamic_stall & (a < 0.4) & r.converged[0]
        assert use.sum() >= 12
        np.testing.assert_allclose(lift_n[use], mom_n[use], rtol=1e-8)
        np.testing.assert_allclose(lift_t[use], mom_t[use], rtol=1e-8)


def test_independent_fixed_point_iteration(flat_rotor):
    """Classical (a, a') fixed-point BEM iteration at mid-span gives the same induction."""
    rot = flat_rotor
    ws, rpm, k = 8.0, 9.1311, 9
    r = steady_bem(rot, ws, rpm, 0.0)
    B, rad, c = rot.n_blades, rot.radius[k], rot.chord[k]
    omega = rpm * np.pi / 30
    a, ap = 0.3, 0.0
    for _ in range(500):
        phi = np.arctan2(ws * (1 - a), omega * rad * (1 + ap))
        cl, _, _, _ = rotor_polar_lookup(rot, np.array([k]), np.array([phi - rot.twist[k]]))
        ftip = 2 / np.pi * np.arccos(np.exp(-B / 2 * (rot.tip_radius - rad) / (rad * np.sin(phi))))
        fhub = 2 / np.pi * np.arccos(np.exp(-B / 2 * (rad - rot.hub_radius) / (rot.hub_radius * np.sin(phi))))
        F = ftip * fhub
        sigma = B * c / (2 * np.pi * rad)
        a_new = 1 / (4 * F * np.sin(phi) ** 2 / (sigma * cl[0] * np.cos(phi)) + 1)
        ap_new = 1 / (4 * F * np.sin(phi) * np.cos(phi) / (sigma * cl[0] * np.sin(phi)) - 1)
        a, ap = 0.5 * a + 0.5 * a_new, 0.5 * ap + 0.5 * ap_new
    assert r.axial_induction[0, k] == pytest.approx(a, rel=1e-7)
    assert r.tangential_induction[0, k] == pytest.approx(ap, rel=1e-7)


def test_axisymmetric_rotor_same_at_every_azimuth(flat_rotor):
    r = steady_bem(flat_rotor, 10.0, 11.0, 1.0, n_azimuths=6)
    np.testing.assert_allclose(r.normal_force, np.broadcast_to(r.normal_force[0], r.normal_force.shape),
                               rtol=1e-10)
    r1 = steady_bem(flat_rotor, 10.0, 11.0, 1.0)
    assert r1.azimuth.size == 1 and r1.thrust == pytest.approx(r.thrust, rel=1e-10)


def test_shear_loads_upper_blade_more(flat_rotor):
    r = steady_bem(flat_rotor, 10.0, 11.0, 0.0, shear_exponent=0.2, azimuths=[0.0, np.pi])
    assert r.blade_thrust[1] > 1.05 * r.blade_thrust[0]    # psi = pi points up, into faster wind
    uniform = steady_bem(flat_rotor, 10.0, 11.0, 0.0)
    assert r.blade_thrust[0] < uniform.blade_thrust[0] < r.blade_thrust[1]


def test_extra_inflow_adds_to_the_free_wind(flat_rotor):
    """A uniform extra inflow of 0.5 m/s along the wind is a 0.5 m/s faster wind; a local one only
    changes the sections it touches."""
    psi = [0.0, np.pi]
    base = steady_bem(flat_rotor, 10.0, 11.0, 2.0, azimuths=psi)
    same = steady_bem(flat_rotor, 10.0, 11.0, 2.0, azimuths=psi, extra_inflow=np.zeros(3))
    assert same.thrust == base.thrust
    faster = steady_bem(flat_rotor, 10.5, 11.0, 2.0, azimuths=psi)
    extra = steady_bem(flat_rotor, 10.0, 11.0, 2.0, azimuths=psi, extra_inflow=[0.5, 0.0, 0.0])
    assert extra.thrust == pytest.approx(faster.thrust, rel=1e-12)
    local = np.zeros((2, flat_rotor.n_sections, 3))
    local[0, 3, 0] = -1.0                      # a deficit at one section of the lower blade
    r = steady_bem(flat_rotor, 10.0, 11.0, 2.0, azimuths=psi, extra_inflow=local)
    changed = np.flatnonzero(r.normal_force.ravel() != base.normal_force.ravel())
    assert changed.tolist() == [3] and r.normal_velocity[0, 3] == pytest.approx(base.normal_velocity[0, 3] - 1.0)
    with pytest.raises(InputError, match=r"extra_inflow must broadcast to \(azimuths, sections, 3\)"):
        steady_bem(flat_rotor, 10.0, 11.0, 2.0, azimuths=psi, extra_inflow=np.zeros((3, 2)))


def test_standstill_has_no_induction(rotor):
    r = steady_bem(rotor, 10.0, 0.0, 90.0)
    assert np.all(r.axial_induction == 0) and r.power == 0.0
    assert np.all(np.isfinite(r.normal_force))


@pytest.mark.parametrize("kwargs, message", [
    (dict(wind_speed=-1.0), r"wind_speed must be in \[0, 100\] m/s, got -1.0"),
    (dict(pitch_deg=95.0), r"pitch must be in \[-10, 90\] deg, got 95.0"),
    (dict(rpm=-3.0), r"rpm must be in \[0, 100\] rpm"),
    (dict(shear_exponent=1.5), r"shear_exponent must be in \[0, 1\]"),
    (dict(yaw_error_deg=120.0), r"yaw_error must be in \[-90, 90\] deg"),
])
def test_bad_operating_inputs(rotor, kwargs, message):
    args = dict(wind_speed=8.0, rpm=9.0, pitch_deg=0.0)
    args.update(kwargs)
    with pytest.raises(InputError, match=message):
        steady_bem(rotor, **args)
