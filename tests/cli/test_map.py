"""``python -m engine map``: the JSON document (axes, tracked grids, least-damped mode), its values
against the ``modes`` command at grid points, the turbine's schedule along a wind-speed axis,
parallel workers, and one-line errors with exit code 2."""
import json
import subprocess
import sys

import numpy as np
import pytest

from engine.cli.main import main

FLAP = ["map", "--model", "flapwise", "--method", "floquet", "--x", "rotor-speed=0.5:2:4",
        "--y", "blade-stiffness-factors-1=0.9:1.1:3", "--blade-stiffness-factors", "1", "0.95", "0.95", "--json"]


def run(capsys, *argv):
    code = main(list(argv))
    out, err = capsys.readouterr()
    return code, out, err


@pytest.fixture(scope="module")
def flap_doc():
    out = subprocess.run([sys.executable, "-m", "engine", *FLAP], capture_output=True, text=True, check=True).stdout
    return json.loads(out)


def test_map_json_contract(flap_doc):
    doc = flap_doc
    assert doc["model"] == "flapwise" and doc["method"] == "floquet" and doc["shape"] == [3, 4]
    assert doc["x"] == {"name": "rotor-speed", "parameter": "rotor_speed", "unit": "rad/s",
                        "values": [0.5, 1.0, 1.5, 2.0]}
    assert doc["y"]["name"] == "blade-stiffness-factors-1" and doc["y"]["parameter"] == "blade_stiffness_factors_1"
    assert doc["y"]["values"] == pytest.approx([0.9, 1.0, 1.1], abs=1e-15)
    assert doc["rotor_speeds"] == [[0.5, 1.0, 1.5, 2.0]] * 3 and doc["operating"] == {}
    assert sorted(m["label"] for m in doc["modes"]) == ["1st BW flap", "1st FW flap", "1st S flap", "1st tilt",
                                                        "1st yaw"]
    for m in doc["modes"]:
        for key in ("frequency_hz", "sigma", "damping_ratio"):
            assert np.array(m[key], dtype=float).shape == (3, 4)
    least = doc["least_damped"]
    zeta = np.array([m["damping_ratio"] for m in doc["modes"]], dtype=float)
    np.testing.assert_array_equal(least["damping_ratio"], zeta.min(axis=0))
    np.testing.assert_array_equal(least["mode"], zeta.argmin(axis=0))
    assert least["label"] == [[doc["modes"][k]["label"] for k in row] for row in least["mode"]]


@pytest.mark.parametrize("ix, iy", [(0, 0), (3, 2), (2, 1)])
def test_grid_points_equal_the_modes_command(capsys, flap_doc, ix, iy):
    speed, f1 = flap_doc["x"]["values"][ix], flap_doc["y"]["values"][iy]
    code, out, err = run(capsys, "modes", "--model", "flapwise", "--method", "floquet", "--rotor-speed", repr(speed),
                         "--blade-stiffness-factors", repr(f1), "0.95", "0.95", "--json")
    assert code == 0, err
    modes = json.loads(out)["modes"]
    got = sorted((m["frequency_hz"][iy][ix], m["damping_ratio"][iy][ix], m["sigma"][iy][ix]) for m in flap_doc["modes"])
    want = sorted((m["frequency_hz"], m["damping_ratio"], m["sigma"]) for m in modes)
    np.testing.assert_allclose(got, want, rtol=1e-12, atol=0)
    assert flap_doc["least_damped"]["damping_ratio"][iy][ix] == pytest.approx(min(m["damping_ratio"] for m in modes),
                                                                              rel=1e-12)


def test_workers_give_the_serial_numbers(capsys, flap_doc):
    code, out, err = run(capsys, *FLAP, "--workers", "2")
    assert code == 0, err
    assert json.loads(out) == flap_doc


def test_turbine_wind_speed_axis_follows_the_schedule(capsys):
    code, out, err = run(capsys, "map", "--model", "turbine", "--x", "wind-speed=8:14:2", "--y", "ice-mass=0:500:2",
                         "--json")
    assert code == 0, err
    doc = json.loads(out)
    assert doc["shape"] == [2, 2] and doc["x"]["unit"] == "m/s" and doc["y"]["unit"] == "kg"
    # NREL 5-MW schedule (engine/data/nrel5mw/operating_points.csv): 8 m/s 9.1311 rpm 0 deg, 14 m/s 12.1 rpm 8.4402 deg
    assert doc["operating"]["rpm"] == {"unit": "rpm", "values": [[9.1311, 12.1], [9.1311, 12.1]]}
    assert doc["operating"]["pitch"] == {"unit": "deg", "values": [[0.0, 8.4402], [0.0, 8.4402]]}
    np.testing.assert_allclose(doc["rotor_speeds"], np.array([[9.1311, 12.1]] * 2) * np.pi / 30, rtol=1e-12)
    # a grid point equals `modes` at that operating point
    code, out, err = run(capsys, "modes", "--model", "turbine", "--method", "floquet", "--operating-point", "14",
                         "--ice-mass", "500", "--json")
    assert code == 0, err
    want = sorted(m["frequency_hz"] for m in json.loads(out)["modes"])
    got = sorted(m["frequency_hz"][1][1] for m in doc["modes"] if m["frequency_hz"][1][1] is not None)
    np.testing.assert_allclose(got, want, rtol=1e-10)


AXES = "rotor-speed, blade-stiffness-factors-1, blade-stiffness-factors-2, blade-stiffness-factors-3"


@pytest.mark.parametrize("argv, message", [
    (["--x", "stiffness=0.5:2:4", "--y", "rotor-speed=1:2:2"],
     f"error: --x: unknown axis 'stiffness' for model 'flapwise'; choose one of {AXES}, j-b,"),
    (["--x", "rotor-speed=0.5:2:50", "--y", "blade-stiffness-factors-2=0.9:1.1:21"],
     "error: a map has at most 1000 points (x count times y count), got 50 x 21 = 1050"),
    (["--x", "rotor-speed=0.5:2:4"], "error: give the map axes with --x AXIS=START:STOP:COUNT and --y"),
    (["--x", "rotor-speed", "--y", "rotor-speed=1:2:2"], "error: --x must be AXIS=START:STOP:COUNT, got 'rotor-speed'"),
    (["--x", "rotor-speed=1:2", "--y", "c-b=1:2:2"], "error: --x rotor-speed must be START:STOP:COUNT"),
    (["--x", "rotor-speed=1:2:0", "--y", "c-b=1:2:2"], "error: map axis rotor-speed: give 1 to 1000 values, got 0"),
    (["--x", "rotor-speed=1:2:3", "--y", "rotor-speed=1:2:2"],
     "error: the map axes must differ, got 'rotor-speed' twice"),
    (["--x", "rotor-speed=0:2:3", "--y", "c-b=1:2:2"],
     "error: method 'floquet' needs a turning rotor (a rotor period): every map point needs a "
     "rotor speed > 0 rad/s, got 0"),
    (["--x", "rotor-speed=1:2:3", "--y", "c-b=1:2:2", "--rpm", "10"],
     "error: the map sets the rotor speed; do not give --rotor-speed/--rpm"),
    (["--x", "rotor-speed=1:2:3", "--y", "blade-stiffness-factors-3=1:200:2"],
     "error: blade_stiffness_factors[3] must be in [0.01, 100], got 200.0"),
    (["--x", "rotor-speed=1:2:3", "--y", "c-b=1:2:2", "--workers", "2", "--dask-scheduler", "tcp://127.0.0.1:1"],
     "error: give either --workers or --dask-scheduler"),
])
def test_bad_input_one_line_exit_2(capsys, argv, message):
    code, out, err = run(capsys, "map", "--model", "flapwise", *argv, "--json")
    assert code == 2 and out == ""
    assert err.startswith(message) and err.count("\n") == 1


@pytest.mark.parametrize("argv, message", [
    (["--x", "rpm=5:10:3", "--y", "rotor-speed=0.5:1:3"],
     "error: the map axes 'rpm' and 'rotor-speed' both set the rotor speed"),
    (["--x", "wind-speed=5:10:3", "--y", "shear-exponent=0:0.5:2", "--wind-speed", "8"],
     "error: the map sets wind speed; do not give --wind-speed"),
    (["--x", "shear-exponent=0:0.5:2", "--y", "yaw-error=0:10:2"], "error: --model turbine needs --wind-speed WS"),
    (["--x", "wind-speed=5:60:3", "--y", "shear-exponent=0:0.5:2"],
     "error: unknown operating point: wind speed 32.5 m/s is outside the schedule"),
    (["--x", "wind-speed=5:10:3", "--y", "gravity=0:1:2"], "error: --y: unknown axis 'gravity' for model 'turbine'"),
])
def test_turbine_bad_input(capsys, argv, message):
    code, out, err = run(capsys, "map", "--model", "turbine", *argv, "--json")
    assert code == 2 and out == ""
    assert err.startswith(message) and err.count("\n") == 1


def test_help_lists_the_axes_of_the_model(capsys):
    code, out, _ = run(capsys, "map", "--model", "turbine", "--help")
    assert code == 0
    text = " ".join(out.split())
    assert "wind-speed, rpm, pitch, shear-exponent, yaw-error, ice-mass, blade-stiffness-factors-1" in text
    code, out, _ = run(capsys, "--help")
    assert "map" in out and "stability map" in out


def test_a_flapwise_map_imports_neither_the_turbine_nor_the_gui_stack():
    code = ("import contextlib, io, sys\nfrom engine.cli.main import main\n"
            "with contextlib.redirect_stdout(io.StringIO()):\n"
            "    rc = main(['map', '--model', 'flapwise', '--x', 'rotor-speed=1:2:2', '--y', 'c-b=1e5:2e5:2',"
            " '--json'])\n"
            "print(rc, ' '.join(sorted(m for m in sys.modules if m.startswith(('engine.', 'panel', 'holoviews', "
            "'bokeh')))))")
    p = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)
    rc, _, loaded = p.stdout.strip().partition(" ")
    assert rc == "0", p.stderr
    loaded = loaded.split()
    assert "engine.sweep.stability_map" in loaded
    for prefix in ("engine.models.turbine", "engine.models.openfast_lin", "engine.sysid", "panel", "holoviews",
                   "bokeh"):
        assert not [m for m in loaded if m == prefix or m.startswith(prefix + ".")], prefix


@pytest.mark.cluster
def test_map_on_a_dask_scheduler_equals_serial(capsys, flap_doc):
    distributed = pytest.importorskip("distributed")
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                                  dashboard_address=None) as cluster:
        code, out, err = run(capsys, *FLAP, "--dask-scheduler", cluster.scheduler_address)
        assert code == 0, err
        with distributed.Client(cluster.scheduler_address, timeout=10) as client:  # the user's cluster stays up
            assert len(client.scheduler_info()["workers"]) == 2
    assert json.loads(out) == flap_doc
