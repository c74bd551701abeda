"""Axes of a sweep or a stability map (ModelBase.map_axes) and one blade's entry of a per-blade
parameter as an axis (ModelBase.at)."""
import pytest

from engine.core.validation import InputError
from engine.models import FlapwiseModel
from engine.models.turbine.model import TurbineModel


def test_map_axes_of_the_models():
    names = [a.name for a in FlapwiseModel.map_axes()]
    assert names[:4] == ["rotor_speed", "blade_stiffness_factors_1", "blade_stiffness_factors_2",
                         "blade_stiffness_factors_3"]
    assert names.count("rotor_speed") == 1 and "J_b" in names
    turbine = {a.name: a for a in TurbineModel.map_axes()}
    for name in ("rotor_speed", "wind_speed", "rpm", "pitch", "shear_exponent", "yaw_error", "ice_mass",
                 "pitch_offsets_3", "blade_stiffness_factors_1"):
        assert name in turbine
    for name in ("gravity", "aero", "n_tower_modes", "n_intervals", "blade_stiffness_factors"):
        assert name not in turbine  # configuration, not a continuous axis
    assert turbine["rotor_speed"].unit == "rad/s" and turbine["ice_mass"].unit == "kg"
    assert turbine["pitch_offsets_2"].unit == "deg" and "blade 2" in turbine["pitch_offsets_2"].title


def test_one_blade_component_as_an_axis():
    m = FlapwiseModel(blade_stiffness_factors=(1.0, 0.95, 0.9))
    assert m.at("blade_stiffness_factors_2", 1.2).blade_stiffness_factors == (1.0, 1.2, 0.9)
    both = m.at("blade_stiffness_factors_1", 0.8).at("blade_stiffness_factors_3", 1.1)
    assert both.blade_stiffness_factors == (0.8, 0.95, 1.1)
    with pytest.raises(InputError, match=r"blade_stiffness_factors\[3\] must be in \[0.01, 100\]"):
        m.at("blade_stiffness_factors_3", 200.0)
    with pytest.raises(InputError, match=r"blade_stiffness_factors_0: blade number must be in \[1, 3\]"):
        m.at("blade_stiffness_factors_0", 1.0)
    with pytest.raises(InputError, match="has no parameter 'stiffness_2'"):
        m.at("stiffness_2", 1.0)


def test_an_axis_knows_its_parameter_blade_and_names():
    turbine = TurbineModel
    speed = turbine.map_axis("rotor-speed")
    assert (speed.name, speed.parameter, speed.blade, speed.option) == ("rotor_speed", "rpm", None, "rotor-speed")
    assert speed.caption() == "Rotor speed (rad/s)" and speed.caption("rpm") == "Rotor speed (rpm)"
    pitch = turbine.map_axis("pitch_offsets_3")
    assert (pitch.parameter, pitch.blade, pitch.option) == ("pitch_offsets", 3, "pitch-offsets-3")
    assert pitch.caption().endswith("blade 3 (deg)")
    factor = FlapwiseModel.map_axis("Blade-Stiffness-Factors-1")
    assert factor.caption() == factor.title[:1].upper() + factor.title[1:]   # dimensionless: no unit
    for a in turbine.map_axes():
        assert turbine.map_axis(a.option) == a == turbine.map_axis(a.name)
        assert a.blade is None or a.name == f"{a.parameter}_{a.blade}"
    with pytest.raises(InputError, match=r"unknown axis 'gravity' for model 'turbine'; choose one of rotor-speed, "):
        turbine.map_axis("gravity")


def test_schedule_form_unsets_the_optional_parameters():
    m = TurbineModel(wind_speed=11.0, rpm=10.0, pitch=2.0, shear_exponent=0.2)
    s = m.schedule_form()
    assert (s.rpm, s.pitch, s.wind_speed, s.shear_exponent) == (None, None, 11.0, 0.2)
    assert FlapwiseModel().schedule_form() == FlapwiseModel()   # nothing optional


def test_axes_with_capitals_resolve_by_name_and_cli_form():
    """The edgewise model's J_t and S_b: by their own names and their CLI forms (j-t)."""
    from engine.models import EdgewiseModel
    assert EdgewiseModel.map_axis("J_t").name == "J_t"
    assert EdgewiseModel.map_axis("j-t").name == "J_t"
    assert EdgewiseModel.map_axis("S_b").parameter == "S_b"
