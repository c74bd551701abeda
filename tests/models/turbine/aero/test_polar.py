"""Airfoil polar interpolation and the Oye dynamic-stall decomposition."""
from pathlib import Path

import numpy as np
import pytest

from engine.models.turbine.aero.inputs import load_airfoil
from engine.models.turbine.aero.polar import AirfoilPolar

AIRFOILS = Path(__file__).resolve().parents[4] / "engine" / "data" / "nrel5mw" / "Airfoils"
NAMES = ["DU21_A17", "DU25_A17", "DU30_A17", "DU35_A17", "DU40_A17", "NACA64_A17"]


@pytest.fixture(scope="module")
def polars():
    return {n: AirfoilPolar.from_table(load_airfoil(AIRFOILS / f"{n}.dat")) for n in NAMES + ["Cylinder1"]}


def test_interpolant_passes_through_table(polars):
    table = load_airfoil(AIRFOILS / "DU25_A17.dat")
    cl, cd, cm = polars["DU25_A17"].static(np.deg2rad(table.alpha_deg[1:-1]))
    np.testing.assert_allclose(cl, table.cl[1:-1], atol=1e-12)
    np.testing.assert_allclose(cd, table.cd[1:-1], atol=1e-12)
    np.testing.assert_allclose(cm, table.cm[1:-1], atol=1e-12)
    # periodic in alpha
    np.testing.assert_allclose(polars["DU25_A17"].static(0.1 + 2 * np.pi)[0],
                               polars["DU25_A17"].static(0.1)[0], atol=1e-12)


@pytest.mark.parametrize("name", NAMES)
def test_decomposition_reproduces_static_lift(polars, name):
    p = polars[name]
    alpha = np.deg2rad(np.linspace(-30, 60, 901))
    c = p.coefficients(alpha)
    assert np.all((c.f_static >= 0) & (c.f_static <= 1))
    # Oye: C_L,st = C_L,fa f_st + C_L,fs (1 - f_st) wherever the static lift is below the attached
    # line (f_st < 1); the tabulated separation function is interpolated on a 0.1 deg grid
    recon = c.cl_attached * c.f_static + c.cl_separated * (1 - c.f_static)
    # (within 1 deg of alpha0 the ratio C_L,st / C_L,fa is 0/0 and only approximated)
    below = (c.f_static < 0.999) & (np.abs(alpha - p.alpha0) > np.deg2rad(1.0))
    np.testing.assert_allclose(recon[below], c.cl[below], atol=2e-3)
    # the model's lift at f = f_st is the static lift exactly
    np.testing.assert_allclose(p.lift(alpha, c.f_static), c.cl, atol=1e-14)
    # deep stall is fully separated, zero lift at alpha0
    assert np.all(p.separation(np.deg2rad([45.0, 60.0]))[0] < 0.01)
    assert abs(p.static(p.alpha0)[0]) < 1e-10


def test_thin_airfoil_attached_at_small_angles(polars):
    for name in ("NACA64_A17", "DU21_A17", "DU25_A17"):
        f_st = polars[name].separation(np.deg2rad([-2.0, 0.0, 4.0]))[0]
        assert np.all(f_st > 0.99), name
        f_stall = polars[name].separation(np.deg2rad(15.0))[0]
        assert 0.05 < f_stall < 0.7, name


def test_lift_depends_linearly_on_f(polars):
    p = polars["NACA64_A17"]
    a = np.deg2rad(12.0)
    f_st, cl_fa, cl_fs = p.separation(a)
    assert p.lift(a, 1.0) - p.lift(a, 0.0) == pytest.approx(cl_fa - cl_fs, rel=1e-12)
    assert cl_fa - cl_fs > 0   # attached flow carries more lift


def test_derivatives_insensitive_to_step(polars):
    p = polars["DU30_A17"]
    for a in np.deg2rad([2.3, 7.7, 11.1]):
        d = [(p.static(a + h)[0] - p.static(a - h)[0]) / (2 * h) for h in (1e-7, 1e-6, 1e-5)]
        assert d[0] == pytest.approx(d[1], rel=1e-5) and d[2] == pytest.approx(d[1], rel=1e-4)


def test_cylinder_has_no_lift(polars):
    p = polars["Cylinder1"]
    assert not p.has_lift
    a = np.deg2rad([0.0, 20.0])
    np.testing.assert_allclose(p.lift(a, 0.3), 0.0)
    np.testing.assert_allclose(p.static(a)[1], 0.5)


def test_separation_rate_formula():
    # df/dt = 2 W / (tau_f c) (f_st - f)
    assert AirfoilPolar.separation_rate(0.2, 0.8, 50.0, 2.0, tau_f=5.0) == pytest.approx(2 * 50 / 10 * 0.6)
