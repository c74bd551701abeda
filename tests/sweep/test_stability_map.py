"""Stability maps (engine.sweep.stability_map): the grid against independent single-point
analyses, MAC tracking along both axes, the least-damped mode, the turbine's schedule along a
wind-speed axis, and bad input."""
import csv
from pathlib import Path

import numpy as np
import pytest

from engine.core.units import rpm_to_rad_s
from engine.core.validation import InputError
from engine.methods.registry import analyze
from engine.models import FlapwiseModel
from engine.sweep.campbell import model_campbell
from engine.sweep.runner import SweepCancelled
from engine.sweep.stability_map import MapAxis, map_plan, stability_map

SPEEDS = np.linspace(0.3, 3.0, 10)     # rad/s: FW and S flap cross near 0.65 rad/s
FACTORS = np.linspace(0.85, 1.15, 6)   # stiffness factor of blade 1 (blades 2, 3 at 0.95)
BASE = FlapwiseModel(blade_stiffness_factors=(1.0, 0.95, 0.95))
FLAPWISE_LABELS = {"1st BW flap", "1st FW flap", "1st S flap", "1st tilt", "1st yaw"}


@pytest.fixture(scope="module")
def flap_map():
    return stability_map(BASE, MapAxis("rotor_speed", SPEEDS, "rad/s"),
                         MapAxis("blade_stiffness_factors_1", FACTORS), keep_results=True)


def point_at(ix, iy):
    """The independent single-point analysis of grid point (ix, iy)."""
    model = FlapwiseModel(rotor_speed=SPEEDS[ix], blade_stiffness_factors=(FACTORS[iy], 0.95, 0.95))
    return analyze(model.system(), method="floquet", labelling=model.labelling()
                   if callable(getattr(model, "labelling", None)) else None)


@pytest.mark.parametrize("ix, iy", [(0, 0), (9, 5), (4, 2), (7, 0)])
def test_grid_points_equal_single_point_analyses(flap_map, ix, iy):
    ref = point_at(ix, iy)
    assert len(ref.modes) == 5
    for t in range(len(flap_map.labels)):  # each track's value is the point's analysis' mode, exactly
        k = flap_map.mode_index[t, iy, ix]
        assert flap_map.eigenvalues[t, iy, ix] == pytest.approx(ref.modes[k].eigenvalue, rel=1e-12, abs=0)
    np.testing.assert_allclose(np.sort_complex(flap_map.eigenvalues[:, iy, ix]),
                               np.sort_complex(np.array([m.eigenvalue for m in ref.modes])), rtol=1e-12)
    assert flap_map.rotor_speeds[iy, ix] == SPEEDS[ix]


def test_axes_and_shapes(flap_map):
    assert flap_map.shape == (6, 10)
    assert flap_map.eigenvalues.shape == flap_map.mode_index.shape == flap_map.mac.shape == (5, 6, 10)
    np.testing.assert_array_equal(flap_map.x.values, SPEEDS)
    np.testing.assert_array_equal(flap_map.y.values, FACTORS)
    np.testing.assert_array_equal(flap_map.rotor_speeds, np.tile(SPEEDS, (6, 1)))
    assert len(flap_map.results) == 6 and all(len(row) == 10 for row in flap_map.results)


def test_every_track_is_one_mode_everywhere(flap_map):
    """Five modes at every point, five tracks, each with a mode at every point and one label."""
    assert sorted(flap_map.labels) == sorted(FLAPWISE_LABELS)
    assert np.all(flap_map.mode_index >= 0)
    for iy in range(6):
        for ix in range(10):
            assert sorted(flap_map.mode_index[:, iy, ix]) == list(range(5))
    for t, label in enumerate(flap_map.labels):  # the track's label is the one of most of its points
        names = [flap_map.results[iy][ix].modes[flap_map.mode_index[t, iy, ix]].label
                 for iy in range(6) for ix in range(10)]
        assert names.count(label) > 30


def test_frequency_grids_are_continuous_where_modes_are_separated(flap_map):
    """Between neighbouring points (along x and along y), a track's frequency moves by less than
    half its separation from every other mode at the point (a swapped pair would jump by the
    whole separation)."""
    f = flap_map.frequency_hz
    checked = 0
    for t in range(f.shape[0]):
        others = np.delete(f, t, axis=0)
        gap = np.min(np.abs(others - f[t]), axis=0)  # (ny, nx)
        for df, g in ((np.abs(np.diff(f[t], axis=1)), np.minimum(gap[:, 1:], gap[:, :-1])),
                      (np.abs(np.diff(f[t], axis=0)), np.minimum(gap[1:, :], gap[:-1, :]))):
            sep = g > 0.15  # a grid step moves a mode by up to 0.06 Hz here
            assert np.all(df[sep] < 0.5 * g[sep])
            checked += sep.sum()
    assert checked > 150
    # the check can fail: swapping two tracks in one row breaks it
    fs = f.copy()
    fs[[0, 2], 3, :] = fs[[2, 0], 3, :]
    g = np.min(np.abs(np.delete(fs, 0, axis=0) - fs[0]), axis=0)
    jump = np.abs(np.diff(fs[0], axis=0))
    assert np.any(jump > 0.5 * np.minimum(g[1:], g[:-1]))


def test_modes_keep_their_identity_through_a_crossing_along_y():
    """With the rotor speed along y the FW and S flap modes cross between rows (each row's
    modes come in another frequency order); the map's tracks equal the transposed map's and
    the Campbell sweep of each column."""
    speeds = SPEEDS[:6]
    along_y = stability_map(BASE, MapAxis("blade_stiffness_factors_1", FACTORS[:3]),
                            MapAxis("rotor_speed", speeds, "rad/s"))
    along_x = stability_map(BASE, MapAxis("rotor_speed", speeds, "rad/s"),
                            MapAxis("blade_stiffness_factors_1", FACTORS[:3]))
    assert sorted(along_y.labels) == sorted(along_x.labels) == sorted(FLAPWISE_LABELS)
    fw, s = along_y.labels.index("1st FW flap"), along_y.labels.index("1st S flap")
    assert along_y.frequency_hz[fw, 0, 0] < along_y.frequency_hz[s, 0, 0]    # below the crossing
    assert along_y.frequency_hz[fw, -1, 0] > along_y.frequency_hz[s, -1, 0]  # above it
    for t, label in enumerate(along_y.labels):
        u = along_x.labels.index(label)
        np.testing.assert_allclose(along_y.eigenvalues[t], along_x.eigenvalues[u].T, rtol=1e-12)
    for i, f1 in enumerate(FACTORS[:3]):
        column = model_campbell(FlapwiseModel(blade_stiffness_factors=(f1, 0.95, 0.95)), speeds, "rotor_speed")
        for t, label in enumerate(column.labels):
            np.testing.assert_allclose(along_y.eigenvalues[along_y.labels.index(label), :, i],
                                       column.eigenvalues[t], rtol=1e-12)


def test_least_damped_is_the_minimum_over_the_modes(flap_map):
    least = flap_map.least_damped
    for iy in range(6):
        for ix in range(10):
            res = flap_map.results[iy][ix]
            zetas = [m.damping_ratio for m in res.modes]
            k = int(np.argmin(zetas))
            assert least.damping_ratio[iy, ix] == pytest.approx(min(zetas), rel=1e-12)
            assert least.label[iy][ix] == res.modes[k].label
            assert flap_map.mode_index[least.track[iy, ix], iy, ix] == k
            assert least.frequency_hz[iy, ix] == pytest.approx(res.modes[k].frequency_hz, rel=1e-12)
    assert least.damping_ratio.min() > 0  # the flapwise rotor is stable here


def test_progress_points_and_cancel():
    done, seen = [], []
    stability_map(BASE, MapAxis("rotor_speed", [1.0, 2.0], "rad/s"), MapAxis("blade_stiffness_factors_2", [0.9, 1.0]),
                  progress=lambda i, n: done.append((i, n)), on_point=lambda i, r: seen.append((i, r.rotor_speed)))
    assert done[-1] == (4, 4)
    assert seen == [(0, 1.0), (1, 2.0), (2, 1.0), (3, 2.0)]  # row-major: y outer, x inner
    with pytest.raises(SweepCancelled):
        stability_map(BASE, MapAxis("rotor_speed", [1.0, 2.0]), MapAxis("blade_stiffness_factors_2", [0.9, 1.0]),
                      should_stop=lambda: True)


def _schedule(ws):
    """rpm and pitch at wind speed ``ws`` interpolated from the data file (independent of the engine's reader)."""
    path = Path(__file__).resolve().parents[2] / "engine" / "data" / "nrel5mw" / "operating_points.csv"
    rows = [r for r in csv.DictReader(line for line in path.read_text().splitlines() if not line.startswith("#"))]
    w = np.array([float(r["wind_speed_m_s"]) for r in rows])
    return (np.interp(ws, w, [float(r["rotor_speed_rpm"]) for r in rows]),
            np.interp(ws, w, [float(r["pitch_deg"]) for r in rows]))


def test_turbine_wind_speed_axis_follows_the_schedule():
    from engine.models.turbine.model import TurbineModel
    winds, shears = np.array([7.0, 16.0]), np.array([0.0, 0.2])
    template = TurbineModel(wind_speed=11.4)  # rpm and pitch unset: from the schedule
    x, y = MapAxis("wind_speed", winds, "m/s"), MapAxis("shear_exponent", shears)
    plan = map_plan(template, x, y)
    result = stability_map(template, x, y, keep_results=True)
    for ix, ws in enumerate(winds):
        rpm, pitch = _schedule(ws)
        for iy in range(2):
            m = plan.model_at(ix, iy)
            assert m.wind_speed == ws and m.shear_exponent == shears[iy]
            assert m.operating_rpm == pytest.approx(rpm, rel=1e-12)
            assert m.operating_pitch == pytest.approx(pitch, rel=1e-12, abs=1e-12)
            assert result.rotor_speeds[iy, ix] == pytest.approx(rpm_to_rad_s(rpm), rel=1e-12)
    assert _schedule(16.0)[1] > 5  # above rated: pitched
    # one grid point against the independent single-point analysis at the scheduled operating point
    ref = TurbineModel.operating_point(16.0, shear_exponent=0.2).modes("floquet")
    got = sorted((result.eigenvalues[t, 1, 1] for t in range(len(result.labels))
                  if result.mode_index[t, 1, 1] >= 0), key=lambda z: (z.imag, z.real))
    want = sorted((m.eigenvalue for m in ref.modes), key=lambda z: (z.imag, z.real))
    np.testing.assert_allclose(got, want, rtol=1e-10)
    least = result.least_damped
    assert least.damping_ratio[1, 1] == pytest.approx(min(m.damping_ratio for m in ref.modes), rel=1e-10)


def test_bad_input():
    x = MapAxis("rotor_speed", np.linspace(0.5, 2, 40))
    y = MapAxis("blade_stiffness_factors_1", np.linspace(0.9, 1.1, 30))
    with pytest.raises(InputError, match=r"at most 1000 points .* got 40 x 30 = 1200"):
        map_plan(BASE, x, y)
    with pytest.raises(InputError, match="the map axes must differ"):
        map_plan(BASE, x, x)
    with pytest.raises(InputError, match=r"has no parameter 'ice_mass'"):
        map_plan(BASE, x, MapAxis("ice_mass", [0.0]))
    with pytest.raises(InputError, match=r"blade_stiffness_factors\[1\] must be in \[0.01, 100\]"):
        map_plan(BASE, MapAxis("rotor_speed", [1.0]), MapAxis("blade_stiffness_factors_1", [0.5, 200.0]))
    with pytest.raises(InputError, match=r"blade number must be in \[1, 3\]"):
        map_plan(BASE, MapAxis("rotor_speed", [1.0]), MapAxis("blade_stiffness_factors_4", [1.0]))
    with pytest.raises(InputError, match=r"rotor_speed\[1\] must be a finite number"):
        MapAxis("rotor_speed", [1.0, np.nan])
    with pytest.raises(InputError, match="needs at least one value"):
        MapAxis("rotor_speed", [])


def test_a_map_beyond_the_time_budget_is_refused_after_its_first_point(monkeypatch):
    """The map's points run through the budgeted sweep: with a one-millisecond budget the map is
    refused (InputError naming the limit) after its first point, before any point is delivered."""
    import engine.sweep.campbell as campbell_module
    from engine.core.validation import InputError
    from engine.models import FlapwiseModel
    from engine.sweep.stability_map import MapAxis, stability_map
    monkeypatch.setattr(campbell_module, "MAX_SWEEP_SECONDS", 1e-9)
    done = []
    with pytest.raises(InputError, match="estimated at .* more than the limit"):
        stability_map(FlapwiseModel(), MapAxis("rotor_speed", np.linspace(0.5, 2.0, 4)),
                      MapAxis("blade_stiffness_factors_1", np.linspace(0.9, 1.1, 3)), "floquet",
                      on_point=lambda i, r: done.append(i))
    assert done == []
