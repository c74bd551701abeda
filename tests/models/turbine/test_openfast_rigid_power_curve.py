"""The NREL 5-MW's rigid-rotor BEM against OpenFAST's rigid-rotor power curve with unsteady airfoil
aerodynamics (data/nrel5mw_openfast_rigid_ua.csv: welib's step-wind run, rigid ElastoDyn blades
and tower, AeroDyn AFAeroMod 2, TwrPotent 1), the rigid-against-rigid comparison that separates the
BEM from the structure.

At that run's own wind, rotor speed and pitch the model's steady BEM (static polars, end nodes
loaded, tower potential flow added through tests/oracles/aerodyn_tower_influence.py) is 3.7-6.1 %
high in thrust and 3.2-7.3 % in torque from 5 to 23 m/s, below rated too (+1.4 % and -0.8 % in
thrust at 24 and 25 m/s). The run is not a static-polar run: AeroDyn solves the induction with the
static polars but takes the loads from the unsteady-airfoil model (BEMT.f90, BEMT_CalcOutput),
whose steady state (tests/oracles/aerodyn_ua_steady.py) is not the static polar for the DU21 and
DU25 airfoils of this deck, their C_nalpha being below their tables' slope
(github.com/OpenFAST/r-test/issues/20). With the loads from that steady state the BEM is within
1 % in thrust and 1.8 % in torque of the run at every wind speed from 5 to 25 m/s (-0.33 ... -0.96 %
and -0.49 ... -1.79 %).

So welib's rigid and flexible power curves are UA runs, while the reference of
test_openfast_steady_loads.py agrees with the static-polar BEM within 2 % at every wind speed,
where the UA steady state would put it 2.2-5 % low in thrust and 2.5-8 % in torque below rated
(test below): that reference behaves as a static-polar run (its deck is not published). The UA
steady state's lower lift is consistent with the 0.37 deg less pitch of welib's flexible run at
rated torque (11.52 against 11.89 deg at 16 m/s). The comparison of flexibility between welib's
two runs (test_openfast_steady_loads.py, docstring items 3-5) is between two UA runs and holds as
a difference.
"""
from pathlib import Path

import numpy as np
import pytest

from engine.models.turbine.aero import load_aero_rotor, steady_bem
from engine.models.turbine.aero.inputs import load_airfoil
from engine.models.turbine.definition import DATA_DIR, load_turbine
from oracles import aerodyn_tower_influence as tower_oracle
from oracles import aerodyn_ua_steady as ua

DATA = Path(__file__).parent / "data" / "nrel5mw_openfast_rigid_ua.csv"
RIGID = np.genfromtxt([ln for ln in DATA.read_text().splitlines() if not ln.startswith("#")],
                      delimiter=",", names=True)
STEADY = Path(__file__).parent / "data" / "nrel5mw_openfast_steady.csv"
REFERENCE = np.genfromtxt([ln for ln in STEADY.read_text().splitlines() if not ln.startswith("#")],
                          delimiter=",", names=True)
AIRFOILS = ["Cylinder1", "Cylinder2", "DU40_A17", "DU35_A17", "DU30_A17", "DU25_A17", "DU21_A17",
            "NACA64_A17"]


@pytest.fixture(scope="module")
def setup():
    turbine = load_turbine()
    rotor = load_aero_rotor()
    apex = (turbine.overhang * np.cos(turbine.shaft_tilt), 0.0, turbine.hub_height)
    tower = tower_oracle.read_tower_table(DATA_DIR / "AeroDyn.dat")
    tables = [load_airfoil(DATA_DIR / "Airfoils" / f"{n}.dat") for n in AIRFOILS]
    return rotor, apex, tower, tables


def _ua_loads(rotor, tables, bem):
    """Rotor thrust and torque (N, N m) from the BEM's inflow (phi, W, alpha: induction from the
    static polars, as AeroDyn solves it) with the coefficients of the UA steady state (static on
    the cylinders, where AeroDyn turns UA off: no C_nalpha)."""
    cl, cd = bem.cl.copy(), bem.cd.copy()
    ad, w = np.degrees(bem.angle_of_attack), bem.relative_speed
    for k, t in enumerate(tables):
        cols = rotor.airfoil_index == k
        u = t.unsteady
        if not np.any(cols) or u is None or u.c_nalpha <= 0:
            continue
        cl[:, cols], cd[:, cols] = ua.ua_steady_coefficients(
            ad[:, cols], w[:, cols], t.alpha_deg, t.cl, t.cd, alpha0_deg=u.alpha0_deg,
            c_nalpha=u.c_nalpha, cd0=u.cd0)
    q = 0.5 * rotor.air_density * w ** 2 * rotor.chord
    phi = bem.inflow_angle
    fn = q * (cl * np.cos(phi) + cd * np.sin(phi))
    ft = q * (cl * np.sin(phi) - cd * np.cos(phi))
    cp = np.cos(rotor.precone)
    thrust = rotor.n_blades * np.mean(np.sum(fn * cp * rotor.width, axis=1))
    torque = rotor.n_blades * np.mean(np.sum(ft * rotor.radius * cp * rotor.width, axis=1))
    return thrust, torque


def test_ua_steady_state_is_the_static_polar_only_where_the_coefficients_are_consistent(setup):
    _, _, _, tables = setup
    naca, du25 = tables[7], tables[5]
    alpha = np.arange(-3.0, 2.5, 0.5)
    args = lambda t: dict(alpha0_deg=t.unsteady.alpha0_deg, c_nalpha=t.unsteady.c_nalpha,  # noqa: E731
                          cd0=t.unsteady.cd0)
    cl, cd = ua.ua_steady_coefficients(alpha, np.full(alpha.shape, 60.0), naca.alpha_deg, naca.cl,
                                       naca.cd, **args(naca))
    # (the chordwise-force limit f_c <= 1.44 moves C_l by under 3e-5 from 0.5 deg)
    np.testing.assert_allclose(cl, np.interp(alpha, naca.alpha_deg, naca.cl), atol=1e-4)
    # DU25: C_nalpha 6.45 1/rad below the table's slope: lift 0.08-0.14 low from 0 to 4 deg
    alpha = np.arange(0.0, 4.5, 1.0)
    cl, _ = ua.ua_steady_coefficients(alpha, np.full(alpha.shape, 40.0), du25.alpha_deg, du25.cl,
                                      du25.cd, **args(du25))
    low = np.interp(alpha, du25.alpha_deg, du25.cl) - cl
    assert np.all((low > 0.07) & (low < 0.14))


@pytest.mark.parametrize("row", range(RIGID.size))
def test_rigid_bem_against_openfasts_rigid_run_with_unsteady_airfoils(setup, row):
    rotor, apex, tower, tables = setup
    r = RIGID[row]
    ws = float(r["wind_speed_m_s"])
    psi = 2 * np.pi * np.arange(36) / 36
    pts = tower_oracle.rotor_points(psi, rotor.radius, apex, rotor.shaft_tilt, rotor.precone)
    bem = steady_bem(rotor, ws, float(r["rotor_speed_rpm"]), float(r["pitch_deg"]), shear_exponent=0.0,
                     azimuths=psi, extra_inflow=tower_oracle.tower_disturbance(pts, ws, tower))
    static_t, static_q = bem.thrust / 1e3 / r["thrust_kN"] - 1, bem.torque / 1e3 / r["torque_kNm"] - 1
    if ws <= 23:
        assert 0.036 < static_t < 0.062 and 0.031 < static_q < 0.074
    thrust, torque = _ua_loads(rotor, tables, bem)
    assert -0.010 < thrust / 1e3 / r["thrust_kN"] - 1 < -0.003
    assert -0.018 < torque / 1e3 / r["torque_kNm"] - 1 < -0.004


@pytest.mark.parametrize("ws", [5.0, 8.0, 11.0])
def test_the_flexible_reference_behaves_as_a_static_polar_run(setup, ws):
    """Below rated, the reference of test_openfast_steady_loads.py against the same rigid BEM
    (tower potential flow included): within 2 % with the static polars, 2.2-5 % low in thrust and
    2.5-8 % in torque with the UA steady state."""
    rotor, apex, tower, tables = setup
    r = REFERENCE[np.flatnonzero(REFERENCE["wind_speed_m_s"] == ws)[0]]
    psi = 2 * np.pi * np.arange(36) / 36
    pts = tower_oracle.rotor_points(psi, rotor.radius, apex, rotor.shaft_tilt, rotor.precone)
    bem = steady_bem(rotor, ws, float(r["rotor_speed_rpm"]), float(r["pitch_deg"]), shear_exponent=0.0,
                     azimuths=psi, extra_inflow=tower_oracle.tower_disturbance(pts, ws, tower))
    assert bem.thrust / 1e3 == pytest.approx(r["thrust_kN"], rel=0.02)
    assert bem.torque / 1e3 == pytest.approx(r["torque_kNm"], rel=0.02)
    thrust, torque = _ua_loads(rotor, tables, bem)
    assert -0.051 < thrust / 1e3 / r["thrust_kN"] - 1 < -0.02
    assert -0.082 < torque / 1e3 / r["torque_kNm"] - 1 < -0.024
