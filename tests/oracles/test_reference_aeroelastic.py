"""Reference aeroelastic NREL 5-MW implementation: periodic steady state, linearisation, damping."""
import numpy as np
import pytest

from engine.methods.registry import analyze
from engine.modal.labels import Labelling
from engine.modal.openfast_labels import openfast_labeler
from oracles.reference_aeroelastic import AeroelasticTurbine, OperatingConditions
from engine.core.validation import InputError


@pytest.fixture(scope="module")
def rated_qs():
    """8 m/s, quasi-steady aerodynamics, no gravity (tilt still makes the inflow 1P-periodic)."""
    ae = AeroelasticTurbine(OperatingConditions(wind_speed=8.0, rpm=9.1311, pitch_deg=0.0, gravity=False,
                                                dynamic_stall=False, n_azimuths=24))
    return ae, ae.steady_state()


def test_steady_state_consistent_with_bem(rated_qs):
    ae, ss = rated_qs
    assert ss.residual < 1e-10
    # the deflected rotor changes the loads only slightly against the rigid-rotor BEM
    assert ss.thrust == pytest.approx(ae.bem.thrust, rel=0.01)
    assert ss.power == pytest.approx(ae.bem.power, rel=0.01)
    assert ss.power == pytest.approx(ss.torque * ae.conditions.rotor_speed)
    assert 1.5 < np.mean(ss.tip_flapwise) < 6.0        # downwind tip deflection, m


def test_aeroelastic_damping_pattern(rated_qs):
    ae, ss = rated_qs
    res = analyze(ae.linear_system(ss), method="coleman", labelling=Labelling(labeler=openfast_labeler))
    zeta = {m.label: m.damping_ratio for m in res.modes}
    for label in ("1st flap BW", "1st flap FW"):
        assert zeta[label] > 0.3                         # flap: highly damped
    for label in ("1st edge BW", "1st edge FW", "1st tower SS"):
        assert 0.0 < zeta[label] < 0.05                  # edge and tower SS: lightly damped


def test_linearisation_insensitive_to_perturbation_size(rated_qs):
    ae, ss = rated_qs
    a = ae.jacobian(ss.states)
    for scale in (0.1, 10.0):
        assert np.abs(ae.jacobian(ss.states, scale) - a).max() < 1e-5 * np.abs(a).max()


def test_shear_periodic_steady_state_and_floquet_anisotropic():
    ae = AeroelasticTurbine(OperatingConditions(wind_speed=11.0, rpm=11.8731, shear_exponent=0.55,
                                                dynamic_stall=False, gravity=False, n_azimuths=24))
    ss = ae.steady_state()
    assert ss.residual < 1e-10
    # blade 1 sees more wind at the top (psi = pi) than at the bottom: flap deflection varies 1P
    flap = ss.tip_flapwise
    assert flap[len(flap) // 2] > flap[0] + 0.1
    res = analyze(ae.linear_system(ss), method="floquet")
    assert not res.isotropic


def test_dynamic_stall_states_tagged_per_blade():
    ae = AeroelasticTurbine(OperatingConditions(wind_speed=8.0, rpm=9.1311, n_azimuths=12))
    system = ae.linear_system()
    first_order = [s for s in system.states if s.order is None]
    assert len(first_order) == ae.n_f > 0
    assert {s.coordinate.blade for s in first_order} == {1, 2, 3}


@pytest.mark.parametrize("kw, match", [
    ({"wind_speed": -1.0}, r"wind_speed must be in \[0, 50\] m/s"),
    ({"pitch_deg": 95.0}, r"pitch must be in \[-10, 90\] deg"),
    ({"ice_mass": -3.0}, r"ice_mass must be >= 0"),
    ({"n_azimuths": 10}, r"n_azimuths must be a multiple of 3"),
])
def test_bad_conditions(kw, match):
    with pytest.raises(InputError, match=match):
        OperatingConditions(**kw)
