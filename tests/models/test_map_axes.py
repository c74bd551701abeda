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
