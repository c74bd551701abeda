"""One check in the engine, the same limit and message in the CLI and the dashboard.

Each bound of the frequency response and of the stability map is checked once, in the engine;
the CLI prints its message (``error: ...``, exit 2) and the dashboard shows it (``Invalid input:
...``). These tests give both interfaces the same bad input and compare the messages."""
import pytest

from app.response_jobs import ResponseJob
from app.response_state import ResponseState
from app.state import AppState
from engine.cli.main import main
from engine.methods.forced_response import MAX_HARMONICS
from engine.methods.frequency_response import MAX_FREQUENCIES
from engine.models.flapwise import FlapwiseModel

PREFIX = "Invalid input: "


def cli_error(capsys, *argv) -> str:
    code = main(list(argv))
    out, err = capsys.readouterr()
    assert code == 2 and out == "" and err.count("\n") == 1, err
    assert err.startswith("error: ")
    return err[len("error: "):].strip()


def app_response_error(f_min, f_max, n_points, n_harmonics=None) -> str:
    outcome = ResponseJob(FlapwiseModel(), ("tilt",), ("tilt",), f_min, f_max, n_points, n_harmonics)()
    assert outcome.result is None and outcome.error.startswith(PREFIX), outcome.error
    return outcome.error[len(PREFIX):]


def response_cli(capsys, frequencies, *extra) -> str:
    return cli_error(capsys, "response", "--model", "flapwise", "--input", "tilt", "--output", "tilt",
                     f"--frequencies={frequencies}", *extra, "--json")


@pytest.mark.parametrize("lo, hi, n, message", [
    (0.2, 2.0, MAX_FREQUENCIES + 1, f"frequencies: give 1 to {MAX_FREQUENCIES} excitation frequencies, got "
                                    f"{MAX_FREQUENCIES + 1}"),
    (0.2, 2.0, 0, f"frequencies: give 1 to {MAX_FREQUENCIES} excitation frequencies, got 0"),
    (-1.0, 2.0, 10, "frequencies must be finite and in [0, 10000] Hz, got -1 to 2 Hz"),
    (0.0, 1e308, 10, "frequencies must be finite and in [0, 10000] Hz, got 0 to 1e+308 Hz"),
    (2.0, 1.0, 10, "frequencies: the range needs from < to (from = to for a single frequency), got 2 to 1 Hz"),
    (1.0, 1.0, 10, "frequencies: the range needs from < to (from = to for a single frequency), got 1 to 1 Hz"),
])
def test_frequency_range_same_limit_and_message(capsys, lo, hi, n, message):
    assert response_cli(capsys, f"{lo:g}:{hi:g}:{n}") == message
    assert app_response_error(lo, hi, n) == message


def test_the_page_offers_the_engine_frequency_count_and_harmonics_bounds():
    s = ResponseState(AppState(model="flapwise", autorun=False))
    assert s.param.n_points.bounds == (1, MAX_FREQUENCIES)
    assert s.param.n_harmonics.bounds == (0, MAX_HARMONICS)
    s.f_min, s.f_max = 2.0, 1.0
    s.request()
    assert s.error == PREFIX + "frequencies: the range needs from < to (from = to for a single frequency), " \
                               "got 2 to 1 Hz"


def test_harmonics_same_limit_and_message(capsys):
    message = f"harmonics must be an integer in [0, {MAX_HARMONICS}], got {MAX_HARMONICS + 1}"
    assert response_cli(capsys, "0.2:2:10", "--harmonics", str(MAX_HARMONICS + 1)) == message
    assert app_response_error(0.2, 2.0, 10, MAX_HARMONICS + 1) == message


def test_the_page_harmonics_reach_the_engine():
    s = ResponseState(AppState(model="flapwise", autorun=False))
    s.n_harmonics = 3
    s.request()
    assert s.error == "" and s.result.n_harmonics == 3
    assert list(s.result.harmonics) == [-3, -2, -1, 0, 1, 2, 3]
    s.n_harmonics = None
    s.request()
    assert s.result.n_harmonics == 12   # the engine's default


# ---- stability maps ---------------------------------------------------------------------------
def app_map_error(x, y, model=None) -> str:
    from app.map_jobs import MapJob
    outcome = MapJob(model or FlapwiseModel(), "floquet", x, y)()
    assert outcome.map is None and outcome.error.startswith(PREFIX), outcome.error
    return outcome.error[len(PREFIX):]


def map_cli(capsys, x, y, *extra) -> str:
    return cli_error(capsys, "map", "--model", "flapwise", "--x", x, "--y", y, *extra, "--json")


@pytest.mark.parametrize("cli, page, message", [
    (("rotor-speed=1:2:3", "rotor-speed=1:2:2"), (("rotor_speed", 6.0, 24.0, 3), ("rotor_speed", 6.0, 24.0, 2)),
     "the map axes must differ, got 'rotor-speed' twice"),
    (("blade-stiffness-factors-1=1.1:0.9:3", "rotor-speed=1:2:2"),
     (("blade_stiffness_factors_1", 1.1, 0.9, 3), ("rotor_speed", 6.0, 24.0, 2)),
     "map axis blade-stiffness-factors-1: the range needs from < to (from = to for a single value), got 1.1 to 0.9"),
    (("blade-stiffness-factors-1=0.9:1.1:1001", "rotor-speed=1:2:2"),
     (("blade_stiffness_factors_1", 0.9, 1.1, 1001), ("rotor_speed", 6.0, 24.0, 2)),
     "map axis blade-stiffness-factors-1: give 1 to 1000 values, got 1001"),
    (("blade-stiffness-factors-1=0.9:1.1:3", "rotor-speed=0:2:2"),
     (("blade_stiffness_factors_1", 0.9, 1.1, 3), ("rotor_speed", 0.0, 24.0, 2)),
     "method 'floquet' needs a turning rotor (a rotor period): every map point needs a rotor speed > 0 rad/s, got 0"),
])
def test_map_axes_same_limit_and_message(capsys, cli, page, message):
    assert map_cli(capsys, *cli) == message
    assert app_map_error(*page) == message


def test_unknown_map_axis_same_message(capsys):
    page = app_map_error(("stiffness", 0.5, 2.0, 4), ("rotor_speed", 6.0, 24.0, 2))
    assert page.startswith("unknown axis 'stiffness' for model 'flapwise'; choose one of rotor-speed, "
                           "blade-stiffness-factors-1,")
    assert map_cli(capsys, "stiffness=0.5:2:4", "rotor-speed=1:2:2") == "--x: " + page


def test_map_size_same_check_with_the_page_bound(capsys):
    """The page's grid bound is smaller than the CLI's (a page map stays interactive); the check
    and its message are the engine's."""
    from app.map_jobs import MAP_MAX_POINTS
    from app.map_state import MapState
    from engine.sweep.stability_map import MAX_MAP_POINTS
    assert map_cli(capsys, "rotor-speed=0.5:2:50", "blade-stiffness-factors-2=0.9:1.1:21") == (
        f"a map has at most {MAX_MAP_POINTS} points (x count times y count), got 50 x 21 = 1050")
    state = MapState(AppState(model="flapwise", autorun=False))
    state.param.update(x_axis="rotor_speed", x_points=40, y_axis="blade_stiffness_factors_1", y_points=25)
    state.compute()
    assert state.error == PREFIX + f"a map has at most {MAP_MAX_POINTS} points (x count times y count), " \
                                   f"got 40 x 25 = 1000"
    assert app_map_error(("rotor_speed", 6.0, 24.0, 40), ("blade_stiffness_factors_1", 0.9, 1.1, 25)) == (
        f"a map has at most {MAP_MAX_POINTS} points (x count times y count), got 40 x 25 = 1000")


def test_turbine_axes_that_set_one_parameter_same_message(capsys):
    from engine.models.turbine.model import TurbineModel
    cli = cli_error(capsys, "map", "--model", "turbine", "--x", "rpm=5:10:3", "--y", "rotor-speed=0.5:1:3", "--json")
    assert cli == "the map axes 'rpm' and 'rotor-speed' both set the rotor speed"
    assert app_map_error(("rpm", 5.0, 10.0, 3), ("rotor_speed", 5.0, 10.0, 3), TurbineModel(wind_speed=11.0)) == cli


def test_axis_names_and_rotor_speed_unit_are_the_engine_s(capsys):
    """The CLI names an axis by the engine's ``option``, the page by the engine's caption, both
    parse per-blade entries through the engine (``parameter``, ``blade``); the page's rotor speed
    in rpm is converted by the engine to the CLI's rad/s."""
    import json

    import numpy as np

    from app.map_jobs import page_axis
    from app.map_state import axis_choices as page_choices
    from engine.cli.map import axis_choices as cli_choices
    from engine.core.units import rpm_to_rad_s
    axes = FlapwiseModel.map_axes()
    assert list(cli_choices(FlapwiseModel)) == [a.option for a in axes]
    blade = FlapwiseModel.map_axis("blade-stiffness-factors-2")
    assert (blade.name, blade.parameter, blade.blade) == ("blade_stiffness_factors_2", "blade_stiffness_factors", 2)
    assert FlapwiseModel.map_axis("blade_stiffness_factors_2") == blade
    choices = page_choices(FlapwiseModel)
    assert choices["Rotor speed (rpm)"] == "rotor_speed"
    assert choices[blade.caption()] == blade.name
    assert set(choices.values()) <= {a.name for a in axes}
    page = page_axis(FlapwiseModel(), "rotor_speed", 6.0, 24.0, 3)
    np.testing.assert_allclose(page.values, rpm_to_rad_s(np.array([6.0, 15.0, 24.0])), rtol=1e-15)
    lo, hi = rpm_to_rad_s(6.0), rpm_to_rad_s(24.0)
    code = main(["map", "--model", "flapwise", "--method", "coleman", "--x", f"rotor-speed={lo!r}:{hi!r}:3",
                 "--y", "blade-stiffness-factors-1=0.9:1.1:2", "--json"])
    doc = json.loads(capsys.readouterr()[0])
    assert code == 0 and doc["x"]["name"] == "rotor-speed" and doc["x"]["unit"] == page.unit == "rad/s"
    np.testing.assert_allclose(doc["x"]["values"], page.values, rtol=1e-12)


def test_input_names_one_check():
    """The system's and the model's input names go through one check (the model adds the
    turbine's point forces to the list it names)."""
    from engine.core.validation import InputError
    from engine.methods.frequency_response import frequency_response
    from engine.sysid.model_response import response_inputs
    model = FlapwiseModel()
    system = model.system()
    with pytest.raises(InputError) as by_system:
        frequency_response(system, ["mast"], ["tilt"], [1.0], modes=())
    with pytest.raises(InputError) as by_model:
        response_inputs(model, system, ["mast"])
    assert str(by_system.value) == str(by_model.value) == (
        "unknown input coordinate 'mast'; choose one of theta_1, theta_2, theta_3, tilt, yaw")
    for empty in ([], {}):
        with pytest.raises(InputError, match="give at least one input"):
            frequency_response(system, empty, ["tilt"], [1.0], modes=())
    with pytest.raises(InputError, match="give at least one input"):
        response_inputs(model, system, [])
