"""The dashboard side of the turbine choice: the selector generated from the declaration, slider
ranges following the turbine, the animation drawn in the turbine's proportions."""
import numpy as np

import app.settings as settings_module
from app.animation import BLADE_POINTS, TOWER_POINTS, mode_frames
from engine.models.turbine.model import TurbineModel


def test_the_model_menu_is_the_turbine_selector():
    """Each turbine is a model entry of its own, with the turbine fixed and its own slider ranges;
    no form offers a turbine field (nor a server path: the schedule)."""
    from app.models import DECK, MODELS
    keys = list(MODELS)
    assert keys.index("turbine") < keys.index("turbine-iea15mw") < keys.index(DECK)
    for key in ("turbine", "turbine-iea15mw", "turbine-structure"):
        names = MODELS[key].settings_class.setting_names()
        assert "turbine" not in names and "schedule" not in names
    assert not hasattr(settings_module, "SELECT_CONTROLS")
    nrel, iea = MODELS["turbine"].settings_class(), MODELS["turbine-iea15mw"].settings_class()
    assert nrel.param["ice_mass"].bounds == (0.0, 20000.0) and nrel.param["rpm"].bounds == (0.0, 30.0)
    assert iea.param["ice_mass"].bounds == (0.0, 70000.0) and iea.param["rpm"].bounds == (0.0, 20.0)
    assert nrel.model().turbine == "nrel5mw" and iea.model().turbine == "iea15mw"
    assert MODELS[DECK].settings_class is None and MODELS[DECK].deck and not MODELS[DECK].needs_source


def test_animation_in_the_turbine_s_proportions():
    model = TurbineModel(turbine="iea15mw", aero=False, rpm=5.0, pitch=0.0, gravity=False)
    result = model.modes("coleman")
    prop = model.drawing_proportions()
    assert prop["rotor_radius"] == 120.97 / (144.386 - 15.0)
    fr = mode_frames(result, 0, model.system(), n_frames=4, proportions=prop)
    hub_x = fr.rest_front_x[0, TOWER_POINTS + 1]
    hub_y = fr.rest_front_y[0, TOWER_POINTS + 1]
    tip = TOWER_POINTS + 2 + BLADE_POINTS - 1
    radius = np.hypot(fr.rest_front_x[0, tip] - hub_x, fr.rest_front_y[0, tip] - hub_y)
    assert abs(radius - prop["rotor_radius"]) < 1e-12
    assert hub_y == 1.0 + prop["shaft_height"]
    default = mode_frames(result, 0, model.system(), n_frames=4)
    assert default.rest_front_y[0, TOWER_POINTS + 1] == 1.04      # the generic picture unchanged


def test_iea15mw_entry_of_the_model_menu():
    from app.models import MODELS
    from app.state import AppState
    entry = MODELS["turbine-iea15mw"]
    assert entry.title == "IEA Wind 15-MW aeroelastic turbine" and MODELS["turbine"].title.startswith("NREL 5-MW")
    assert entry.axis("rotor_speed").default == (2.0, 9.0, 8)
    s = AppState(model="turbine-iea15mw", method="coleman", sweep_points=2, settings={"wind_speed": 10.0,
                                                                                     "dynamic_stall": False})
    m = s.engine_model()
    assert m.turbine == "iea15mw" and "turbine" not in s.current.setting_names()
    assert s.current.param["ice_mass"].bounds == (0.0, 70000.0)
    assert s.point_error == "" and s.sweep_error == ""
    ref = TurbineModel(turbine="iea15mw", wind_speed=10.0, gravity=False, tilt=False,
                       dynamic_stall=False).modes("coleman")
    shown = [mo.frequency_hz for mo in ref.modes if not mo.label.startswith("aero lag")]
    np.testing.assert_allclose(sorted(mo.frequency_hz for mo in s.result.modes if not mo.label.startswith("aero lag")),
                               sorted(shown), rtol=1e-12)
    assert "1st tower FA" in s.mode_labels


def test_dashboard_sliders_of_the_iea15mw():
    from app.state import AppState
    from app.views import Dashboard
    s = AppState(autorun=False)
    s.runner.submit = lambda *a, **k: None  # the layout only
    d = Dashboard(s)
    iea, nrel = d.model_controls["turbine-iea15mw"], d.model_controls["turbine"]
    assert (iea.widgets["ice_mass"].start, iea.widgets["ice_mass"].end) == (0.0, 70000.0)
    assert (nrel.widgets["ice_mass"].start, nrel.widgets["ice_mass"].end) == (0.0, 20000.0)
    assert iea.widgets["rpm"].end == 20.0 and nrel.widgets["rpm"].end == 30.0
    s.model = "turbine-iea15mw"
    assert d.controls_box.objects == [iea.layout]


def test_dashboard_draws_the_turbine_in_its_proportions():
    from app.state import AppState
    from app.views import Dashboard
    s = AppState(model="turbine-iea15mw", autorun=False)
    d = Dashboard(s)
    assert d._drawing_proportions() == TurbineModel(turbine="iea15mw").drawing_proportions()
    s.model = "flapwise"
    assert d._drawing_proportions() is None          # a model without proportions: the generic picture
