"""Dashboard controls generated from the engine's parameter declarations (app/settings.py): every
declared parameter is a setting that reaches the model, per-blade tuples and optional values map as
declared, and a parameter added to a model class appears as a control without any app change."""
from dataclasses import dataclass

import numpy as np
import pytest

from app import models as app_models
from app.models import MODELS, AppModel
from engine.core.units import RAD_S_PER_RPM as RPM
from app.settings import SCHEDULED_SUFFIX, settings_class
from app.state import AppState
from engine.core.validation import InputError
from engine.methods.registry import analyze
from engine.models import FlapwiseModel
from engine.models.parameters import parameter, parameters_of
from engine.models.turbine.model import TurbineModel


def test_every_declared_parameter_is_a_setting():
    for entry in MODELS.values():
        if entry.model_class is None:
            continue
        names = set(entry.settings_class.setting_names())
        for p in parameters_of(entry.model_class):
            if p.name in entry.fixed or p.kind == "text":
                assert p.name not in names   # fixed, or a file path (command line and API only)
            elif p.kind == "per_blade":
                assert {f"{p.name}_{j}" for j in (1, 2, 3)} <= names
            elif p.kind == "optional_float":
                assert {p.name, p.name + SCHEDULED_SUFFIX} <= names
            elif p.role == "rotor_speed" and p.unit == "rad/s":
                assert f"{p.name}_rpm" in names
            else:
                assert p.name in names, (entry.key, p.name)
    # pitch offsets of the turbine are reachable
    turbine = set(MODELS["turbine"].settings_class.setting_names())
    assert {"pitch_offsets_1", "pitch_offsets_2", "pitch_offsets_3"} <= turbine


def test_settings_reach_the_turbine_model():
    obj = MODELS["turbine"].settings_class()
    obj.param.update(wind_speed=15.0, pitch_offsets_2=0.5, blade_stiffness_factors_3=0.9, gravity=True,
                     pitch_scheduled=False, pitch=3.0, n_tower_modes=1, dynamic_stall=False)
    m = obj.model()
    assert isinstance(m, TurbineModel)
    assert m.wind_speed == 15.0 and m.rpm is None and m.pitch == 3.0
    assert m.pitch_offsets == (0.0, 0.5, 0.0) and m.blade_stiffness_factors == (1.0, 1.0, 0.9)
    assert m.gravity is True and m.n_tower_modes == 1 and m.dynamic_stall is False
    # bounds, step, unit and doc come from the declaration
    p = obj.param["ice_mass"]
    assert p.bounds == (0.0, 20000.0) and p.step == 10.0 and p.label == "Ice mass on blade 1 (kg)"
    assert "blade 1" in p.doc
    # the page starts isotropic (presets), the engine's own default has gravity and tilt
    assert TurbineModel.__dataclass_fields__["gravity"].default is True
    assert MODELS["turbine"].settings_class().model().is_isotropic
    # the structure-only form: aero fixed off
    s = MODELS["turbine-structure"].settings_class()
    assert s.model().aero is False and s.model().rpm == 12.0


def test_rotor_speed_in_rpm_and_engine_errors():
    obj = MODELS["flapwise"].settings_class(rotor_speed_rpm=12.0)
    assert obj.model().rotor_speed == pytest.approx(12.0 * RPM)
    assert obj.param["rotor_speed_rpm"].softbounds == (0.0, 30.0)  # slider range: the sweep's
    obj.blade_stiffness_factors_2 = 0.5
    assert obj.model().blade_stiffness_factors == (1.0, 0.5, 1.0)
    # a value the param bounds allow but the engine refuses: the engine's message
    t = MODELS["turbine"].settings_class(wind_speed=40.0)
    with pytest.raises(InputError, match="operating point"):
        t.model()


def test_relevance_hides_parameters_without_effect():
    obj = MODELS["turbine"].settings_class()
    shear = next(c for c in obj.controls() if c.name == "shear_exponent")
    assert obj.relevant(shear)
    obj.aero = False
    assert not obj.relevant(shear)


def test_structure_only_turbine_hides_wind_speed_when_rpm_and_pitch_are_set():
    """The wind speed's relevance depends on three values (aero, rpm and pitch scheduled or not):
    the engine model of the settings decides."""
    obj = MODELS["turbine-structure"].settings_class()
    wind = next(c for c in obj.controls() if c.name == "wind_speed")
    # the page's structure-only turbine: rpm and pitch set by hand, so no wind speed
    assert not obj.rpm_scheduled and not obj.pitch_scheduled
    assert not obj.relevant(wind) and not obj.relevance()["wind_speed"]
    assert obj.relevance()["ice_mass"] and obj.relevance()["rpm"]
    obj.pitch_scheduled = True
    assert obj.relevant(wind) and obj.relevance()["wind_speed"]  # the schedule's pitch at that wind
    obj.param.update(pitch_scheduled=False, rpm_scheduled=True)
    assert obj.relevant(wind)
    obj.rpm_scheduled = False
    assert not obj.relevant(wind)
    # with aerodynamics it always matters
    t = MODELS["turbine"].settings_class(rpm_scheduled=False, pitch_scheduled=False)
    assert t.relevant(next(c for c in t.controls() if c.name == "wind_speed"))
    # a model that cannot be built: every control stays visible
    bad = MODELS["turbine"].settings_class(wind_speed=40.0, aero=False)
    shear = next(c for c in bad.controls() if c.name == "shear_exponent")
    assert bad.relevant(shear) and all(bad.relevance().values())


@dataclass(frozen=True)
class ExtendedFlapwise(FlapwiseModel):
    """The flapwise model with one more declared parameter: added nacelle tilt inertia."""

    added_tilt_inertia: float = parameter(0.0, unit="kg m^2", bounds=(0.0, 1e8), step=1e5, group="anisotropy",
                                          label="Added tilt inertia", doc="Extra inertia about the tilt axis.")

    def mck(self, psi, rotor_speed):
        m, c, k = super().mck(psi, rotor_speed)
        m[:, 3, 3] += self.added_tilt_inertia
        return m, c, k


@pytest.fixture
def extended_model(monkeypatch):
    entry = AppModel("flapwise", ExtendedFlapwise, geometry=MODELS["flapwise"].geometry)
    monkeypatch.setitem(app_models.MODELS, "flapwise", entry)
    import app.state
    monkeypatch.setitem(app.state.MODELS, "flapwise", entry)
    return entry


def test_new_model_parameter_appears_as_control_and_reaches_the_model(extended_model):
    s = AppState(model="flapwise", sweep_points=3, settings={"rotor_speed_rpm": 12.0})
    assert "added_tilt_inertia" in s.current.setting_names()
    f0 = s.result.frequencies_hz.copy()
    s.current.added_tilt_inertia = 4e6
    ref = analyze(ExtendedFlapwise(rotor_speed=12.0 * RPM, added_tilt_inertia=4e6).system(), method="floquet")
    np.testing.assert_allclose(s.result.frequencies_hz, ref.frequencies_hz, rtol=1e-12)
    assert not np.allclose(s.result.frequencies_hz, f0)
    # and a widget on the page, with the declaration's title and range
    from app.views import ModelControls
    controls = ModelControls(s.current)
    w = controls.widgets["added_tilt_inertia"]
    assert w.name == "Added tilt inertia (kg m^2)" and (w.start, w.end, w.step) == (0.0, 1e8, 1e5)


def test_generated_class_is_a_plain_parameterized():
    cls = settings_class(FlapwiseModel, fixed={"J_b": 5e6})
    obj = cls()
    assert "J_b" not in cls.setting_names() and obj.model().J_b == 5e6
    assert obj.model() == FlapwiseModel(J_b=5e6)
