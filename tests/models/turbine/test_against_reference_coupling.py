"""Cross-check of the aeroelastic model against the independent reference coupling
(tests/oracles/reference_aeroelastic.py, kept with the tests as an independent implementation: exact
Jacobians of massless points at the sections, brute-force state differences), same structure and
aerodynamics library."""
import numpy as np
import pytest

from engine.methods.registry import analyze
from engine.models.turbine.model import TurbineModel, label_aerodynamic_modes

from oracles import reference_aeroelastic as ref


@pytest.fixture(scope="module")
def pair():
    kw = dict(wind_speed=11.4, rpm=12.1, gravity=True, shear_exponent=0.2)
    mine = TurbineModel(pitch=0.0, n_intervals=36, **kw)
    other = ref.AeroelasticTurbine(ref.OperatingConditions(pitch_deg=0.0, n_azimuths=36, **kw))
    return mine, other, other.steady_state()


def test_steady_loads_and_deflection_agree(pair):
    mine, _, st = pair
    s = mine.steady()
    assert s.thrust == pytest.approx(st.thrust, rel=0.01)
    assert s.power == pytest.approx(st.power, rel=0.01)
    assert s.tip_flap_deflection == pytest.approx(np.mean(st.tip_flapwise), rel=0.03)


def test_aeroelastic_modes_agree(pair):
    mine, other, st = pair
    a = label_aerodynamic_modes(analyze(mine.system(), method="coleman"))
    b = label_aerodynamic_modes(analyze(other.linear_system(st), method="coleman"))
    da, db = {m.label: m for m in a.modes}, {m.label: m for m in b.modes}
    for lab in ("1st tower SS", "1st edge BW", "1st edge FW", "drivetrain", "2nd flap BW"):
        assert da[lab].frequency_hz == pytest.approx(db[lab].frequency_hz, rel=0.02), lab
        assert da[lab].damping_ratio == pytest.approx(db[lab].damping_ratio, rel=0.15), lab
    # the heavily damped 1st flap modes differ most (measured 4.2 % FW, 8.4 % BW in frequency; 3.5 %
    # and 6.7 % before the loaded tip node, the section with the largest slopes): the reference
    # turns the section frames with tower-top and drivetrain rotation only, not with blade slopes
    for lab, rel in (("1st flap BW", 0.09), ("1st flap FW", 0.05)):
        assert da[lab].frequency_hz == pytest.approx(db[lab].frequency_hz, rel=rel), lab
