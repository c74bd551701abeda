"""Model options generated from the model declarations (engine.cli.options): a parameter added
to a model is a CLI option that reaches the model, without touching the CLI."""
import json
from dataclasses import dataclass
from typing import ClassVar

import numpy as np
import pytest

from engine.cli import options
from engine.cli.analysis import parse
from engine.cli.main import main
from engine.methods.registry import analyze
from engine.models import FlapwiseModel
from engine.models.parameters import parameter
from engine.models.turbine.model import TurbineModel


def run(capsys, *argv):
    code = main(list(argv))
    out, err = capsys.readouterr()
    return code, out, err


@dataclass(frozen=True)
class DampedHubFlapwise(FlapwiseModel):
    """The flapwise model with a new parameter: extra flap-hinge damping added to c_b."""

    NAME: ClassVar[str] = "damped-hub"
    extra_hinge_damping: float = parameter(0.0, unit="N m s/rad", bounds=(0.0, 1e9), group="model",
                                           doc="Added flap hinge damping.")
    softer_first_blade: bool = parameter(False, group="anisotropy", doc="Blade 1 hinge stiffness times 0.9.")

    def mck(self, psi, rotor_speed):
        m, c, k = super().mck(psi, rotor_speed)
        for j in range(3):
            c[:, j, j] += self.extra_hinge_damping
        if self.softer_first_blade:
            k[:, 0, 0] -= 0.1 * self.G_b * self.blade_stiffness_factors[0]
        return m, c, k


@dataclass(frozen=True)
class TurbineWithNewParameter(TurbineModel):
    NAME: ClassVar[str] = "turbine-plus"
    nacelle_paint_mass: float = parameter(0.0, unit="kg", bounds=(0.0, 100.0), group="model",
                                          doc="A parameter the CLI has never heard of.")


@pytest.fixture
def registered(monkeypatch):
    monkeypatch.setitem(options.MODELS, "damped-hub", DampedHubFlapwise)
    monkeypatch.setitem(options.MODELS, "turbine-plus", TurbineWithNewParameter)
    monkeypatch.setitem(options.MODEL_EXTRAS, "turbine-plus", "engine.cli.turbine")


def test_new_parameters_reach_the_model(registered, capsys):
    argv = ["modes", "--model", "damped-hub", "--method", "coleman", "--rotor-speed", "1.2",
            "--extra-hinge-damping", "2e5", "--softer-first-blade", "--json"]
    code, out, err = run(capsys, *argv)
    assert code == 0, err
    doc = json.loads(out)
    ref = analyze(DampedHubFlapwise(rotor_speed=1.2, extra_hinge_damping=2e5, softer_first_blade=True).system(),
                  method="coleman")
    np.testing.assert_allclose([m["sigma"] for m in doc["modes"]], [m.sigma for m in ref.modes], rtol=1e-12)
    assert doc["isotropic"] is False       # the new bool breaks the symmetry
    # and the new damping changes the result: more damping than the plain model
    plain = analyze(FlapwiseModel(rotor_speed=1.2).system(), method="coleman")
    assert min(m["sigma"] for m in doc["modes"]) < min(m.sigma for m in plain.modes) - 1e-3


def test_new_parameter_is_validated_by_its_declaration(registered, capsys):
    code, out, err = run(capsys, "modes", "--model", "damped-hub", "--extra-hinge-damping", "-1", "--json")
    assert code == 2 and out == ""
    assert "extra_hinge_damping must be in [0, 1e+09] N m s/rad" in err


def test_new_turbine_parameter_is_an_option(registered, capsys):
    args = parse("python -m engine modes", "", ["--model", "turbine-plus", "--operating-point", "8",
                                                "--nacelle-paint-mass", "12.5", "--no-gravity"])
    model = options.model_from_args(args.model, args)
    assert isinstance(model, TurbineWithNewParameter)
    assert model.nacelle_paint_mass == 12.5 and model.gravity is False
    assert model.operating_rpm == pytest.approx(TurbineModel.operating_point(8.0).operating_rpm)
    code, out, _ = run(capsys, "modes", "--model", "turbine-plus", "--help")
    assert code == 0 and "--nacelle-paint-mass" in out and "A parameter the CLI has never heard of" in out


def test_help_lists_only_the_chosen_model(capsys):
    code, out, _ = run(capsys, "modes", "--model", "flapwise", "--help")
    assert code == 0
    assert "--blade-stiffness-factors" in out and "--j-b" in out and "--rpm" in out
    assert "--shear-exponent" not in out and "--gravity" not in out
    code, out, _ = run(capsys, "modes", "--model", "turbine", "--help")
    assert "--gravity, --no-gravity" in out and "--pitch-offsets" in out and "--operating-point" in out


def test_constants_are_options_standstill_hand_result(capsys):
    """At standstill without hinge damping the symmetric flap mode is sqrt(G_b / J_b) / (2 pi)."""
    code, out, err = run(capsys, "modes", "--model", "flapwise", "--method", "coleman", "--rotor-speed", "0",
                         "--c-b", "0", "--j-b", "2e6", "--json")
    assert code == 0, err
    s = next(m for m in json.loads(out)["modes"] if m["label"] == "1st flap collective")
    assert s["frequency_hz"] == pytest.approx(np.sqrt(8e7 / 2e6) / (2 * np.pi), rel=1e-12)


def test_rpm_and_rotor_speed_agree_for_each_unit(capsys):
    """Flapwise declares rad/s, the turbine rpm: both accept both flags."""
    _, a, _ = run(capsys, "modes", "--model", "flapwise", "--method", "coleman", "--rpm", "12", "--json")
    _, b, _ = run(capsys, "modes", "--model", "flapwise", "--method", "coleman", "--rotor-speed",
                  str(12 * np.pi / 30), "--json")
    assert json.loads(a)["rotor_speed"] == pytest.approx(json.loads(b)["rotor_speed"], rel=1e-15)
    args = parse("p", "", ["--model", "turbine", "--wind-speed", "11.4", "--rotor-speed", str(12.1 * np.pi / 30)])
    assert options.model_from_args("turbine", args).rpm == pytest.approx(12.1, rel=1e-14)


def test_turbine_structure_at_standstill_needs_no_wind_speed(capsys):
    """``--no-aero --rpm 0``: the wind speed means nothing and is not required."""
    code, out, err = run(capsys, "modes", "--model", "turbine", "--rpm", "0", "--no-aero", "--method", "coleman",
                         "--json")
    assert code == 0, err
    doc = json.loads(out)
    assert doc["rotor_speed"] == 0.0
    labels = [m["label"] for m in doc["modes"]]
    assert "1st tower FA" in labels and "1st tower SS" in labels


def test_turbine_structure_with_rpm_and_pitch_set(capsys):
    """``--no-aero --rpm 0 --pitch 0``: nothing comes from the schedule; the wind speed means nothing."""
    code, out, err = run(capsys, "modes", "--model", "turbine", "--no-aero", "--rpm", "0", "--pitch", "0",
                         "--method", "coleman", "--json")
    assert code == 0, err
    doc = json.loads(out)
    assert doc["rotor_speed"] == 0.0 and "1st tower FA" in [m["label"] for m in doc["modes"]]
    # the pitch from the schedule: the wind speed sets it, so it is accepted
    args = parse("m", "", ["--model", "turbine", "--no-aero", "--rpm", "0", "--wind-speed", "20"])
    assert options.model_from_args("turbine", args).operating_pitch > 10.0


@pytest.mark.parametrize("argv, fragment", [
    (["--model", "turbine", "--no-aero", "--rpm", "5", "--shear-exponent", "0.2"],
     "--shear-exponent has no effect with --no-aero"),
    (["--model", "turbine", "--no-aero", "--rpm", "0", "--pitch", "0", "--wind-speed", "8"],
     "--wind-speed has no effect without aerodynamics when rpm and pitch are both set"),
    (["--model", "turbine", "--no-aero"], "needs --wind-speed WS"),
    (["--model", "turbine", "--operating-point", "8", "--pitch", "2"], "--operating-point takes rpm and pitch"),
    (["--model", "turbine", "--wind-speed", "8", "--blade-stiffness-factors", "1", "1"], "needs 3 values"),
])
def test_turbine_option_errors(capsys, argv, fragment):
    code, out, err = run(capsys, "modes", *argv, "--method", "coleman", "--json")
    assert code == 2 and out == "" and fragment in err and err.count("\n") == 1


@pytest.mark.parametrize("argv, fragment", [
    (["modes", "--model", "flapwise", "--lin", "x.1.lin"], "give either --model or --lin/--lin-dir, not both"),
    (["campbell", "--model", "turbine", "--wind-speeds", "6:8:2", "--wind-speed", "7"],
     "--wind-speeds sweeps the wind speed"),
    (["campbell", "--model", "flapwise", "--rotor-speeds", "0.5:1:2", "--rpm", "3"], "the sweep sets the rotor speed"),
    (["campbell", "--model", "turbine", "--wind-speeds", "6:8:2", "--rpms", "6:8:2"], "exactly one of --wind-speeds"),
    (["campbell", "--model", "edgewise", "--wind-speeds", "6:8:2"], "unrecognized arguments: --wind-speeds"),
])
def test_sweep_and_source_errors(capsys, argv, fragment):
    code, out, err = run(capsys, *argv, "--method", "coleman", "--json")
    assert code == 2 and out == "" and fragment in err and err.count("\n") == 1


def test_wind_speed_sweep_at_fixed_rotor_speed(capsys):
    """A sweep axis fixes every other option: --wind-speeds with --rpm keeps the rotor speed."""
    code, out, err = run(capsys, "campbell", "--model", "turbine", "--wind-speeds", "8:10:2", "--rpm", "11",
                         "--no-gravity", "--no-tilt", "--method", "coleman", "--json")
    assert code == 0, err
    doc = json.loads(out)
    assert doc["wind_speeds"] == [8.0, 10.0]
    assert doc["rotor_speeds"] == pytest.approx([11 * np.pi / 30] * 2, rel=1e-14)


def test_registry_names_are_the_model_names():
    """``--model NAME`` is the class's NAME; every registered model has declared parameters."""
    from engine.models.parameters import parameters_of
    for name in options.MODELS:
        cls = options.model_class(name)
        assert cls.NAME == name and parameters_of(cls)
