"""``--turbine``: the built-in IEA 15-MW and decks by path on the command line, numbers exactly those
of the engine API."""
import json
import shutil

import numpy as np
import pytest

from engine.cli.main import main
from engine.core.units import rpm_to_rad_s
from engine.io import PACKAGE_DATA
from engine.models.turbine.model import TurbineModel
from engine.sweep.campbell import model_campbell

STRUCTURE = dict(aero=False, gravity=False, pitch=0.0)


def run(capsys, *argv):
    code = main(list(argv))
    out, err = capsys.readouterr()
    return code, out, err


def test_modes_of_the_iea15mw_are_the_engine_api_s(capsys):
    code, out, err = run(capsys, "modes", "--model", "turbine", "--turbine", "iea15mw", "--no-aero", "--no-gravity",
                         "--rpm", "5", "--pitch", "0", "--method", "coleman", "--json")
    assert code == 0
    assert "note: the tower is clamped at its base height 15 m" in err and "HydroDyn, SubDyn" in err
    doc = json.loads(out)
    api = TurbineModel(turbine="iea15mw", rpm=5.0, **STRUCTURE).modes("coleman")
    assert [m["label"] for m in doc["modes"]] == [m.label for m in api.modes]
    assert [m["frequency_hz"] for m in doc["modes"]] == [m.frequency_hz for m in api.modes]
    assert [m["damping_ratio"] for m in doc["modes"]] == [m.damping_ratio for m in api.modes]
    freq = {m["label"]: m["frequency_hz"] for m in doc["modes"]}
    assert 0.18 < freq["1st tower FA"] < 0.26 and 0.5 < freq["1st flap S"] < 0.62


def test_campbell_of_the_iea15mw_is_the_engine_api_s(capsys):
    code, out, err = run(capsys, "campbell", "--model", "turbine", "--turbine", "iea15mw", "--no-aero",
                         "--no-gravity", "--pitch", "0", "--rpms", "3:7.5:3", "--method", "coleman",
                         "--json")
    assert code == 0 and "note:" in err
    doc = json.loads(out)
    template = TurbineModel(turbine="iea15mw", rpm=3.0, **STRUCTURE)
    sweep = model_campbell(template, rpm_to_rad_s(np.linspace(3, 7.5, 3)), "rotor_speed", "coleman")
    assert doc["rotor_speeds"] == list(sweep.rotor_speeds)
    assert [m["label"] for m in doc["modes"]] == list(sweep.labels)
    for t, m in enumerate(doc["modes"]):
        assert m["frequency_hz"] == list(sweep.frequency_hz[t])
        assert m["damping_ratio"] == list(sweep.damping_ratio[t])
    tower = doc["modes"][[m["label"] for m in doc["modes"]].index("1st tower FA")]["frequency_hz"]
    assert all(0.18 < f < 0.26 for f in tower)


def test_steady_of_the_iea15mw_at_10_m_s(capsys):
    code, out, _ = run(capsys, "steady", "--model", "turbine", "--turbine", "iea15mw", "--operating-point", "10",
                       "--no-gravity", "--no-tilt", "--json")
    assert code == 0
    doc = json.loads(out)
    api = TurbineModel.operating_point(10.0, turbine="iea15mw", gravity=False, tilt=False).steady()
    assert doc["rpm"] == api.rpm == pytest.approx(7.10198) and doc["thrust"] == api.thrust
    assert doc["power"] == api.power
    # below rated: aerodynamic power coefficient about 0.5 (0.489 published, rigid rotor)
    area = np.pi * (120.97 * np.cos(np.radians(4.0))) ** 2
    assert api.power / (0.5 * 1.225 * area * 10.0 ** 3) == pytest.approx(0.50, abs=0.02)


def test_deck_by_path_without_schedule_asks_for_rpm_and_pitch(capsys, tmp_path):
    shutil.copytree(PACKAGE_DATA / "iea15mw", tmp_path / "iea")
    fst = str(tmp_path / "iea" / "IEA-15-240-RWT-Monopile" / "IEA-15-240-RWT-Monopile.fst")
    code, out, err = run(capsys, "modes", "--model", "turbine", "--turbine", fst, "--wind-speed", "9", "--json")
    assert code == 2 and out == ""
    assert err.startswith("error: turbine ") and "has no operating schedule: set the rotor speed and the pitch" in err
    csv = tmp_path / "ops.csv"
    csv.write_text("wind_speed_m_s,rotor_speed_rpm,pitch_deg\n4,5,0\n12,7,4\n")
    code, out, err = run(capsys, "modes", "--model", "turbine", "--turbine", fst, "--schedule", str(csv),
                         "--operating-point", "8", "--no-aero", "--method", "coleman", "--json")
    assert code == 0, err
    assert json.loads(out)["rotor_speed"] == pytest.approx(6.0 * np.pi / 30)


def test_bad_turbine_is_one_line_exit_2(capsys):
    code, out, err = run(capsys, "modes", "--model", "turbine", "--turbine", "nowhere.fst", "--wind-speed", "9",
                         "--json")
    assert code == 2 and out == "" and err == "error: turbine deck 'nowhere.fst': file not found\n"
