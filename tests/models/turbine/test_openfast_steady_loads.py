"""NREL 5-MW steady aerodynamic rotor loads against OpenFAST's steady operation (flexible blades and
tower, AeroDyn v15 BEM): RtAeroFxh (thrust along the shaft) and RtAeroMxh (torque) at the
scheduled rotor speed and pitch (data/nrel5mw_openfast_steady.csv, with its provenance).

Two corrections bring the model within 3 % above rated, where it was 4-6 % high in thrust:

1. Node-to-node integration (engine.models.turbine.aero.rotor): AeroDyn v15 integrates its nodal
   loads trapezoidally with zero load at the root and tip nodes; the model used the v13 element
   strips on the same nodes. At 16 m/s, 12.1 rpm, 11.89 deg: 405.03 kN -> 399.39 kN, 4307.1 kN m
   -> 4253.7 kN m (OpenFAST 383.88 kN, 4181.35 kN m).
2. The inflow of the reference run: its disk-averaged inflow along the shaft, RtVAvgxh, is
   15.849 m/s at 16 m/s, 0.56 % below the 16 cos(5 deg) = 15.939 m/s of any uniform horizontal
   wind on the 5-deg tilted rotor, and in the same ratio (0.9906) at every wind speed from 5 to
   25 m/s: the reference wind was sheared. A power-law exponent fitted to RtVAvgxh alone (not to
   the loads) is 0.13; the comparison is made at that shear. Uniform inflow leaves the model
   +4.0 % in thrust and +1.7 % in torque at 16 m/s (the table below).
"""
from pathlib import Path

import numpy as np
import pytest
from scipy.optimize import brentq

from engine.models.turbine.aero.geometry import rotor_frames
from engine.models.turbine.aero.inflow import free_wind
from engine.models.turbine.model import TurbineModel

DATA = Path(__file__).parent / "data" / "nrel5mw_openfast_steady.csv"
_LINES = [ln for ln in DATA.read_text().splitlines() if not ln.startswith("#")]
REFERENCE = np.genfromtxt(_LINES, delimiter=",", names=True)

#: model before (v13 strips) and after (node-to-node) at uniform inflow, thrust kN / torque kN m:
#: ws: (old thrust, old torque, new thrust, new torque)
UNIFORM_INFLOW = {
    12: (618.33, 4347.4, 608.60, 4284.5), 14: (475.49, 4325.2, 468.36, 4265.0),
    16: (405.03, 4307.1, 399.39, 4253.7), 18: (361.41, 4313.3, 356.86, 4269.2),
    20: (332.66, 4339.8, 328.92, 4306.4), 22: (311.40, 4363.8, 308.29, 4342.0),
}


def _row(ws):
    return REFERENCE[np.flatnonzero(REFERENCE["wind_speed_m_s"] == ws)[0]]


def disk_inflow(model: TurbineModel, wind_speed: float, shear: float, n_azimuths: int = 72) -> float:
    """AeroDyn's RtVAvgxh of the undeformed rotor: mean over azimuths, blades and all blade nodes
    (root and tip included) of the free wind along the shaft, m/s."""
    rot = model.aeroelastic.rotor
    nodes = np.concatenate([[rot.hub_radius], rot.radius, [rot.tip_radius]])
    psi = 2 * np.pi * np.arange(n_azimuths * rot.n_blades) / (n_azimuths * rot.n_blades)
    fr = rotor_frames(psi, rot.shaft_tilt, rot.precone)
    z = rot.hub_height + nodes[None, :] * fr.span[:, None, 2]
    wind = free_wind(z, wind_speed, shear, rot.reference_height)
    return float(np.mean(wind @ fr.shaft))


@pytest.fixture(scope="module")
def reference_shear():
    m = TurbineModel(wind_speed=16.0)
    ratio = REFERENCE["disk_inflow_m_s"] / REFERENCE["wind_speed_m_s"]
    rotating = REFERENCE["wind_speed_m_s"] >= 5
    # uniform wind cannot give the reference's disk inflow: it is cos(tilt) of the wind speed
    assert disk_inflow(m, 16.0, 0.0) == pytest.approx(16.0 * np.cos(np.deg2rad(5.0)), rel=1e-12)
    assert np.all(ratio[rotating] < 0.991) and np.ptp(ratio[rotating]) < 7e-4
    shear = brentq(lambda a: disk_inflow(m, 16.0, a) - _row(16.0)["disk_inflow_m_s"], 0.0, 0.5)
    # the same exponent reproduces the disk inflow at every rotating wind speed
    for ws in (5.0, 10.0, 20.0, 25.0):
        assert disk_inflow(m, ws, shear) == pytest.approx(_row(ws)["disk_inflow_m_s"], rel=5e-4)
    return shear


def test_reference_inflow_is_sheared(reference_shear):
    assert 0.12 < reference_shear < 0.14


@pytest.mark.parametrize("ws", [5.0, 8.0, 11.0,  # below rated
                                12.0, 14.0, 16.0, 18.0, 20.0, 22.0, 25.0])  # above rated
def test_loads_within_3_percent_of_openfast(ws, reference_shear):
    ref = _row(ws)
    s = TurbineModel(wind_speed=ws, rpm=float(ref["rotor_speed_rpm"]), pitch=float(ref["pitch_deg"]),
                     shear_exponent=round(reference_shear, 3)).steady()
    assert s.thrust / 1e3 == pytest.approx(ref["thrust_kN"], rel=0.03)
    assert s.torque / 1e3 == pytest.approx(ref["torque_kNm"], rel=0.03)


@pytest.mark.parametrize("ws", [16.0])
def test_uniform_inflow_values_old_and_new(ws):
    """Node-to-node integration at uniform inflow: the new values, 1.4 % (thrust) and 1.2 %
    (torque) below the old strip-rule ones, which stay in UNIFORM_INFLOW for the record."""
    old_t, old_q, new_t, new_q = UNIFORM_INFLOW[int(ws)]
    ref = _row(ws)
    s = TurbineModel(wind_speed=ws, rpm=float(ref["rotor_speed_rpm"]), pitch=float(ref["pitch_deg"])).steady()
    assert s.thrust / 1e3 == pytest.approx(new_t, rel=2e-3)
    assert s.torque / 1e3 == pytest.approx(new_q, rel=2e-3)
    assert new_t / old_t - 1 == pytest.approx(-0.014, abs=0.002)
    assert new_q / old_q - 1 == pytest.approx(-0.012, abs=0.002)
