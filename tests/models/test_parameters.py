"""The model specification (engine/models/parameters.py): Parameter.check messages and normalisation,
per-blade validation, the isotropic reference, ``at`` along a sweep axis, and relevance that names a
boolean parameter or a property of the model (the turbine's wind speed)."""
import math

import pytest

from engine.core.validation import InputError
from engine.models import FlapwiseModel
from engine.models.parameters import Parameter, parameter, parameters_of
from engine.models.turbine.model import TurbineModel


def _decl(model_class, name) -> Parameter:
    return next(p for p in parameters_of(model_class) if p.name == name)


@pytest.mark.parametrize("decl, value, message", [
    (Parameter("a", 1.0, "float", unit="m/s", bounds=(0.0, 50.0)), 60.0, "a must be in [0, 50] m/s, got 60.0"),
    (Parameter("a", 1.0, "float", unit="-", bounds=(0.0, 1.0)), -0.5, "a must be in [0, 1], got -0.5"),
    (Parameter("a", 1.0, "float", unit="kg", positive=True), 0.0, "a must be > 0 kg, got 0.0"),
    (Parameter("a", 1.0, "float"), "x", "a must be a number, got 'x'"),
    (Parameter("a", 1.0, "float"), float("nan"), "a must be a finite number, got nan"),
    (Parameter("a", 1.0, "float"), True, "a must be a number, got True"),
    (Parameter("n", 2, "int", bounds=(1, 4)), 2.5, "n must be an integer, got 2.5"),
    (Parameter("n", 2, "int", bounds=(1, 4)), 5, "n must be in [1, 4], got 5.0"),
    (Parameter("b", True, "bool"), 2, "b must be true or false, got 2"),
    (Parameter("f", (1.0, 1.0, 1.0), "per_blade", bounds=(0.1, 10.0)), (1.0, 1.0),
     "f needs 3 values (one per blade), got 2"),
    (Parameter("f", (1.0, 1.0, 1.0), "per_blade", bounds=(0.1, 10.0)), 1.0,
     "f needs 3 values (one per blade), got 1.0"),
    (Parameter("f", (1.0, 1.0, 1.0), "per_blade", bounds=(0.1, 10.0)), (1.0, 20.0, 1.0),
     "f[2] must be in [0.1, 10], got 20.0"),
])
def test_check_messages_name_parameter_and_range(decl, value, message):
    with pytest.raises(InputError) as err:
        decl.check(value)
    assert str(err.value) == message


def test_check_normalises_values():
    assert Parameter("n", 2, "int", bounds=(1, 4)).check(3.0) == 3
    assert isinstance(Parameter("n", 2, "int").check(3.0), int)
    assert Parameter("b", True, "bool").check(0) is False
    assert Parameter("x", None, "optional_float").check(None) is None
    assert Parameter("x", None, "optional_float").check("2.5") == 2.5
    assert Parameter("f", (1.0,) * 4, "per_blade").check([1, 2, 3, 4], n_blades=4) == (1.0, 2.0, 3.0, 4.0)
    # positive: the lower bound is not attained, the upper is
    p = Parameter("k", 1.0, "float", bounds=(0.0, 2.0), positive=True)
    assert p.check(2.0) == 2.0
    with pytest.raises(InputError, match="k must be > 0"):
        p.check(0.0)


def test_declarations_flags_and_titles():
    p = _decl(TurbineModel, "shear_exponent")
    assert p.flag == "--shear-exponent" and p.title == "Wind shear exponent" and p.isotropic == 0.0
    assert _decl(TurbineModel, "wind_speed").title == "Wind speed (m/s)"
    assert _decl(FlapwiseModel, "J_b").flag == "--j-b"
    with pytest.raises(InputError, match="parameter kind must be one of"):
        parameter(1.0, kind="complex")


def test_models_validate_per_blade_values():
    with pytest.raises(InputError, match=r"blade_stiffness_factors\[3\] must be > 0, got 0.0"):
        FlapwiseModel(blade_stiffness_factors=(1.0, 1.0, 0.0))
    with pytest.raises(InputError, match=r"pitch_offsets needs 3 values \(one per blade\), got 4"):
        TurbineModel(pitch_offsets=(0.0, 0.0, 0.0, 1.0))
    m = FlapwiseModel(blade_stiffness_factors=[1.1, 0.95, 0.95])
    assert m.blade_stiffness_factors == (1.1, 0.95, 0.95)  # list normalised to a tuple


def test_isotropic_reference_sets_only_relevant_anisotropy():
    assert FlapwiseModel().isotropic_reference() is None and FlapwiseModel().is_isotropic
    ref = FlapwiseModel(blade_stiffness_factors=(1.1, 0.95, 0.95)).isotropic_reference()
    assert ref.blade_stiffness_factors == pytest.approx((1.0, 1.0, 1.0), abs=1e-15)  # the mean
    t = TurbineModel(shear_exponent=0.2, ice_mass=500.0, pitch_offsets=(1.0, -0.5, -0.5))
    ref = t.isotropic_reference()
    assert (ref.shear_exponent, ref.ice_mass, ref.gravity, ref.tilt) == (0.0, 0.0, False, False)
    assert ref.pitch_offsets == (0.0, 0.0, 0.0) and ref.wind_speed == t.wind_speed
    # structure only: the shear means nothing, so the reference does not change it
    s = TurbineModel(aero=False, rpm=10.0, pitch=0.0, shear_exponent=0.3, gravity=False, tilt=False)
    assert s.isotropic_reference() is None


def test_at_sets_rotor_speed_in_the_declared_unit():
    f = FlapwiseModel().at("rotor_speed", 2.0)  # rad/s declared: unchanged
    assert f.rotor_speed == 2.0
    t = TurbineModel().at("rotor_speed", math.pi)  # declared in rpm: pi rad/s = 30 rpm
    assert t.rpm == pytest.approx(30.0, rel=1e-15)
    assert TurbineModel().at("wind_speed", 8.0).wind_speed == 8.0
    with pytest.raises(InputError, match="model 'turbine' has no parameter 'spin'; parameters: wind_speed"):
        TurbineModel().at("spin", 1.0)


def test_relevance_names_a_parameter_or_a_property():
    shear, wind = _decl(TurbineModel, "shear_exponent"), _decl(TurbineModel, "wind_speed")
    assert shear.relevant_when == "aero" and wind.relevant_when == "uses_wind_speed"
    assert TurbineModel().relevant(shear) and TurbineModel().relevant(wind)
    structure = TurbineModel(aero=False, rpm=0.0, pitch=0.0)
    assert not structure.relevant(shear) and not structure.relevant(wind)
    # structure only with the rpm or the pitch from the schedule: the wind speed sets it
    assert TurbineModel(aero=False, rpm=0.0).relevant(wind)
    assert TurbineModel(aero=False, pitch=0.0).relevant(wind)
    assert TurbineModel(aero=False, pitch=0.0, wind_speed=20.0).operating_rpm == pytest.approx(12.1, abs=0.05)
    assert "uses_wind_speed" in TurbineModel.CONDITIONS
    # a parameter without relevant_when is always relevant
    assert structure.relevant(_decl(TurbineModel, "ice_mass"))
