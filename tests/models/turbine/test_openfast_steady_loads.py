"""NREL 5-MW steady aerodynamic rotor loads against OpenFAST's steady operation (flexible blades and
tower, AeroDyn v15 BEM): RtAeroFxh (thrust along the shaft) and RtAeroMxh (torque) at the
scheduled rotor speed and pitch (data/nrel5mw_openfast_steady.csv, with its provenance).

With the loaded root and tip nodes of item 5 the model is within 3 % of the reference at every
wind speed from 5 to 25 m/s: above rated thrust +0.8 ... +1.8 %, torque +0.6 ... +2.0 % (before:
+1.7 ... +4.9 % and +1.4 ... +5.3 %, the 3 % met only at 12-14 m/s); below rated +0.4 ... +2.1 %.
Items 1-4 are the record of what was checked before; their figures are those before item 5.

1. Node-to-node integration (engine.models.turbine.aero.rotor): AeroDyn v15 integrates its nodal
   loads trapezoidally; the model used the v13 element strips on the same nodes (this step took
   the root and tip nodes as unloaded, corrected in item 5). At 16 m/s, 12.1 rpm, 11.89 deg:
   405.03 kN -> 399.39 kN, 4307.1 kN m -> 4253.7 kN m (OpenFAST 383.88 kN, 4181.35 kN m).

2. The inflow of the reference run. Its disk-averaged inflow along the shaft, RtVAvgxh, is 0.9906
   of the hub-height wind at every rotating wind speed, below the cos(5 deg) = 0.9962 of a uniform
   wind on the tilted rotor. RtVAvgxh is not a mean of the free wind: AeroDyn (OpenFAST,
   modules/aerodyn/src/AeroDyn.f90, SetInputs and SetInputsForBEMT; AeroDyn_IO.f90,
   Calc_WriteOutput) averages, with equal weight per node over all blades and all nodes (root and
   tip included), the *disturbed* inflow, i.e. the InflowWind velocity plus the tower's potential
   flow when TwrPotent /= 0, and RtVAvgxh is its hub-x component. The decks the reference comes
   from (welib, data/NREL5MW: 5MW_Baseline/NREL5MW_IW.dat and data/NREL5MW_IW.dat, steady wind,
   PLexp 0.0; onshore_PowerCurve/WindStepPowerCurve.wnd, all shear columns 0; AeroDyn
   onshore/NREL5MW_AD.dat and onshore_PowerCurve/NREL5MW_AD.dat, TwrPotent 1, TwrShadow 0, with
   RtVAvgxh in their output lists; OpenFAST r-test glue-codes/fast/5MW_Land_DLL_WTurb AeroDyn15 file
   also TwrPotent 1) run uniform wind with the baseline tower potential flow. AeroDyn's
   potential-flow formula on the rigid rotor (tests/oracles/aerodyn_tower_influence.py) gives
   RtVAvgxh = 0.99104 V_H with no fitted parameter, within 0.1 % of the reference at every wind
   speed; a sheared wind without the tower would need a power-law exponent of 0.13, which no deck
   has. The nearly parked rotor at 3 m/s (0.43 rpm) tells the two apart: its RtVAvgxh, 0.99653 V_H,
   exceeds the cos(tilt) of any uniform wind; the tower's potential flow, which speeds the flow up
   beside the tower, reaches it at some rotor positions (up to 0.9973), a 0.13 shear at none (at
   most 0.9918). The generating script of the csv itself is not published, so this is an
   inference from the decks and the numbers, not a reading of the run's input.

   The model is therefore compared at uniform inflow (InflowWind PLexp 0). The tower's potential
   flow, which the model does not have, slows mostly the inboard nodes passing the tower top: it
   lowers the rigid-rotor thrust by 0.15-0.95 % and the torque by 0.17-0.84 % above rated
   (quantified below through steady_bem's extra_inflow), far less than the model's excess.

3. The excess before item 5 (figures before the finite rotation of item 4, which lowers the thrust by 0.1-0.35 %):
   above rated the model is high at the reference's inflow, in thrust by +2.1 %
   (12 m/s) rising to +5.0 % (19 m/s), in torque +1.6 % to +5.3 % (25 m/s); with the tower
   influence taken off, thrust is still +3.3 % (15 m/s) to +4.5 % (19 m/s). The 3 % bound is met
   only at 12 and 13 m/s; the cause is not in the inflow. (A shear of 0.13, fitted to RtVAvgxh,
   happens to bring thrust to +0.1...+2.2 % and torque to -1.3...+0.1 %; it is not the reference's
   inflow and is not used.) Two leads, measured:

   - The excess is that of a blade pitched too little: the model reaches the reference thrust
     with the pitch raised by +0.16...+0.24 deg at every wind speed from 12 to 25 m/s, the torque
     with +0.08...+0.15 deg from 14 m/s (test below). Above rated the loads change by about 17 %
     per degree of pitch, so the 3 % asks for the blade's angles to within about 0.2 deg. For
     scale: welib's other flexible-blade OpenFAST run of this turbine and controller
     (data/NREL5MW/NREL5MW_Oper_Onshore_Flexible_Discon.csv, a step-wind power curve with dynamic
     BEM and unsteady aerodynamics) reaches rated torque at 16 m/s at 11.52 deg, 0.37 deg below
     this reference's 11.89 deg.
   - Blade flexibility has the opposite sign in the model: at equal pitch the model's flexible
     rotor carries 0.1-0.7 % more thrust and torque than its rigid BEM, while welib's rigid and
     flexible OpenFAST power curves (NREL5MW_Oper_Onshore_Rigid_Discon.csv and ..._Flexible_Discon.csv,
     the same decks, their pitch difference removed with the model's pitch sensitivity) show
     flexibility lowering thrust by 1.9 % (12 m/s), 0.8 % (16 m/s), 0.1-0.4 % (20-25 m/s) and
     torque by 2.4 %, 1.1 %, 0.3-0.7 % (both runs at 12.1 rpm above rated, pitch 11.52 and
     11.63 deg at 16 m/s): the section kinematics of the deflected blade, checked in item 4
     (the second-order shortening of the bent blade, absent from the
     aerodynamic positions, was checked: at most -0.24 % at 10 m/s, under 0.05 % above 16 m/s).
   - A steady BEM at the reference's rotor speed and pitch is high above rated whoever writes it:
     welib's own steady BEM example on this csv (ebranlard/welib,
     welib/BEM/examples/Example_BEM_2.py, whose test pins 5677.2 kW at 24 m/s) gives 7.2 % more
     power than the reference's 5297 kW (RtAeroMxh x RotSpeed); the model is +4.8 % there. The gap
     is an effect of the OpenFAST run (flexible ElastoDyn blades, AeroDyn's unsteady-airfoil and
     skewed-wake models in steady operation) that a steady BEM of the rigid geometry lacks, not a
     fault of this BEM alone.

4. The section kinematics of the deflected blade, checked against ElastoDyn + AeroDyn 15
   (OpenFAST modules/elastodyn/src/ElastoDyn.f90: SetCoordSy turns each blade element by its
   bending slopes with SmllRotTrans, one finite rotation; ED_CalcOutput passes that frame as the
   BladeMotion orientation; modules/aerodyn/src/AeroDyn.f90, SetInputsForBEMT: the node
   orientation relative to the blade's no-pitch root frame as 1-2-3 Euler angles, the twist from
   the third, the inflow V_x, V_y and the loads (SetOutputsFromBEMT) in the frame that keeps the
   out-of-plane "curve" and drops the in-plane "live sweep"; rotor loads from the displaced
   positions). Two differences were found (engine.models.turbine.aero.geometry):

   - the model turned each section axis by the linearised rotation e + (G q) x e and
     re-orthogonalised the chord: at the steady slopes (up to 0.08 rad at the tip) the chord was
     off a rigid rotation at second order. Fixed: the section frame is turned by one finite
     rotation as ElastoDyn's (the default model): thrust -0.1 ... -0.35 %, MODEL_ABOVE_RATED
     (before: MODEL_ABOVE_RATED_LINEAR_TURN).
   - AeroDyn drops the in-plane live sweep but keeps the Euler twist, so with both slopes its
     inflow differs from the exact section plane by about the product of the in-plane and
     out-of-plane slopes (0.02 x 0.08 rad at the tip), amplified by the tip-speed ratio. This is
     AeroDyn's convention, not an error of the model's geometry, and it is the sign of the
     flexibility: with AeroDyn's axes (AeroConditions.section_axes = "aerodyn") the flexible rotor
     carries 1.4 % (12 m/s), 0.7 % (16 m/s) less thrust than the rigid one and 0.1 % (20 m/s),
     as in welib's OpenFAST rigid and flexible runs (1.9 %, 0.8 %, 0.1-0.4 %), where the exact
     section plane gives 0.1-0.5 % more. With AeroDyn's axes the model is within 3 % of the
     reference from 12 to 16 m/s (thrust +0.1 ... +2.6 %, torque +0.1 ... +0.4 %), and the
     torque to 21 m/s; thrust stays 3.3-4.6 % high from 17 m/s, where the rigid BEM already is
     (+4.3 % at 20 m/s). It was not made the model's default because it raised the 1st edge FW
     damping at 8 m/s to 10.9 % above OpenFAST's linearisation (15.3 % with the loaded end nodes),
     past the 10 % kept there (tests/models/turbine/test_openfast_linearization.py); with the
     Coriolis coupling of the deflected blades that is 2.6 % (default axes -0.2 %).

5. The cause: the root and tip nodes carry load in AeroDyn (engine.models.turbine.aero.rotor,
   tests/oracles/aerodyn_end_nodes.py). Where the tip (hub) loss constant is zero, the last node
   and the node at the blade root, AeroDyn fixes the inductions at a = 1, a' = 0 (BEMT.f90,
   FixedInductions) and computes the node's loads like every node's: phi = 0, angle of attack
   -(twist + pitch), relative speed V_y, C_x = C_l, C_y = -C_d. The model took the two end nodes as
   unloaded. At zero pitch the tip node's C_l is +0.43 (NACA64 at -0.1 deg): +0.5 ... +0.7 % of
   thrust below rated. Above rated its angle of attack is -(0.1 deg + pitch), -12 deg at 16 m/s,
   -23 deg at 25 m/s, on the negative-lift, high-drag side of the polar, at the full tip speed:
   -10.2 kN and -9.6 kN m at 16 m/s, -11.9 kN and -82 kN m at 20 m/s, -10.1 kN and -184 kN m at
   25 m/s, i.e. -2.7 %, -3.8 %, -3.5 % of the thrust and -0.2 %, -2.0 %, -4.4 % of the torque,
   growing with the pitch as the excess did. The rigid BEM with the end nodes loaded is within
   2.0 % of the reference at every rotating wind speed (5-25 m/s) in thrust and torque; it is also
   the BEM's own limit (as r approaches the tip, F -> 0 drives phi -> 0 and a -> 1), so the nodal
   load is continuous, not zero, at the tip.

   The pitch offset of item 3 shrinks to +0.19 deg (12 m/s), +0.07 deg (16 m/s), +0.03 deg
   (22 m/s); with AeroDyn's section axes (item 4) the model is within 0.9 % in thrust and 0.6 % in
   torque from 12 to 25 m/s, and its flexible rotor carries 1.5 % (12 m/s), 0.6 % (16 m/s), 0.0 %
   (20 m/s) less thrust than the rigid one, OpenFAST's sign; with the exact section plane (the
   default) 0.1 %, 0.5 %, 0.4 % more.

   The linearised modes at 8 m/s / 9 rpm (tests/models/turbine/test_openfast_linearization.py)
   moved with the loaded tip node: within 3.44 % of OpenFAST's in frequency (2nd flap BW; 3.0 %
   before) and 1.9-3.7 % in 1st flap damping (7.9 % before); the 2nd flap and 1st edge dampings
   rose to 7.6-11.7 % above OpenFAST's (1st edge FW 11.7 %, 7.2 % before). The end nodes are
   AeroDyn's and the BEM's, so the model keeps them; the 1st edge excess was the missing Coriolis
   coupling of the deflected blades (now -3.3 % and -0.2 %), the 2nd flap's (7.7-9.2 %) is the
   blades' assumed shapes (ElastoDyn's polynomials against the beam's modes).

   Rigid against rigid (tests/models/turbine/test_openfast_rigid_power_curve.py): welib's rigid
   OpenFAST power curve runs unsteady airfoils, whose steady state is not the static polar for
   this deck's DU21 and DU25; with it the rigid BEM meets that run within 1 % in thrust and 1.8 %
   in torque at every wind speed, while this reference behaves as a static-polar run.
"""
import dataclasses
from pathlib import Path

import numpy as np
import pytest
from scipy.optimize import brentq

from engine.models.turbine.aero import integrate_rotor_loads, load_aero_rotor, steady_bem
from engine.models.turbine.aeroelastic import AeroelasticModel
from engine.models.turbine.aero.inputs import load_aero_blade, load_airfoil
from engine.models.turbine.definition import DATA_DIR, load_turbine
from engine.models.turbine.model import TurbineModel
from engine.models.turbine.steady_state import solve_steady_state
from oracles import aerodyn_end_nodes as end_nodes
from oracles import aerodyn_tower_influence as tower_oracle

DATA = Path(__file__).parent / "data" / "nrel5mw_openfast_steady.csv"
_LINES = [ln for ln in DATA.read_text().splitlines() if not ln.startswith("#")]
REFERENCE = np.genfromtxt(_LINES, delimiter=",", names=True)

BELOW_RATED = [5.0, 8.0, 11.0]
ABOVE_RATED = [12.0, 13.0, 14.0, 15.0, 16.0, 17.0, 18.0, 19.0, 20.0, 21.0, 22.0, 23.0, 24.0, 25.0]

#: model before (v13 strips) and after (node-to-node) at uniform inflow, thrust kN / torque kN m:
#: ws: (old thrust, old torque, new thrust, new torque)
UNIFORM_INFLOW = {
    12: (618.33, 4347.4, 608.60, 4284.5), 14: (475.49, 4325.2, 468.36, 4265.0),
    16: (405.03, 4307.1, 399.39, 4253.7), 18: (361.41, 4313.3, 356.86, 4269.2),
    20: (332.66, 4339.8, 328.92, 4306.4), 22: (311.40, 4363.8, 308.29, 4342.0),
}

#: the model at the reference's (uniform) inflow above rated: thrust kN, torque kN m, root and tip
#: nodes loaded (docstring, 5), sections turned by one finite rotation (docstring, 4)
MODEL_ABOVE_RATED = {
    12: (606.89, 4263.4), 13: (517.05, 4254.6), 14: (461.44, 4248.9), 15: (420.57, 4243.3),
    16: (388.66, 4237.2), 17: (362.49, 4229.7), 18: (343.89, 4227.2), 19: (328.77, 4224.1),
    20: (316.56, 4218.5), 21: (306.19, 4214.0), 22: (296.98, 4211.8), 23: (289.02, 4209.7),
    24: (282.06, 4207.6), 25: (275.87, 4204.2),
}
#: before, the root and tip nodes taken as unloaded (thrust +1.7 ... +4.9 %, torque +1.4 ... +5.3 %)
MODEL_ABOVE_RATED_UNLOADED_ENDS = {
    12: (606.46, 4268.3), 13: (520.39, 4260.2), 14: (467.41, 4255.3), 15: (428.94, 4251.5),
    16: (398.88, 4247.4), 17: (374.49, 4242.5), 18: (356.54, 4264.8), 19: (341.58, 4286.0),
    20: (328.74, 4303.7), 21: (317.68, 4321.1), 22: (308.18, 4340.2), 23: (299.94, 4359.5),
    24: (292.73, 4378.4), 25: (286.32, 4395.6),
}
#: before that, each section axis turned by the linearised rotation e + (G q) x e
MODEL_ABOVE_RATED_LINEAR_TURN = {
    12: (608.60, 4284.5), 13: (521.75, 4272.4), 14: (468.36, 4265.0), 15: (429.64, 4259.2),
    16: (399.39, 4253.7), 17: (374.88, 4247.6), 18: (356.86, 4269.2), 19: (341.83, 4289.7),
    20: (328.92, 4306.4), 21: (317.81, 4323.2), 22: (308.29, 4342.0), 23: (300.03, 4361.1),
    24: (292.80, 4379.6), 25: (286.38, 4396.6),
}
#: with AeroDyn 15's section axes (section_axes="aerodyn"), root and tip nodes loaded
MODEL_AERODYN_AXES = {
    12: (597.20, 4192.4), 13: (508.88, 4184.7), 14: (454.74, 4184.1), 15: (415.23, 4186.1),
    16: (384.46, 4188.2), 17: (359.29, 4188.9), 18: (341.41, 4192.3), 19: (326.90, 4195.9),
    20: (315.23, 4197.0), 21: (305.24, 4198.2), 22: (296.34, 4200.7), 23: (288.62, 4202.6),
    24: (281.83, 4203.6), 25: (275.74, 4201.8),
}
#: before, with AeroDyn's axes and the root and tip nodes unloaded (within 3 % to 16 m/s only)
MODEL_AERODYN_AXES_UNLOADED_ENDS = {
    12: (597.03, 4197.5), 13: (512.15, 4187.6), 14: (460.38, 4185.4), 15: (423.03, 4186.7),
    16: (393.97, 4188.9), 17: (370.47, 4190.8), 18: (353.20, 4218.5), 19: (338.90, 4246.2),
    20: (326.71, 4271.8), 21: (316.19, 4296.5), 22: (307.09, 4321.4), 23: (299.18, 4345.8),
    24: (292.25, 4369.5), 25: (286.05, 4390.5),
}

ROTATING = [w for w in REFERENCE["wind_speed_m_s"] if w >= 5]


def _row(ws):
    return REFERENCE[np.flatnonzero(REFERENCE["wind_speed_m_s"] == ws)[0]]


def _steady(ws, **kw):
    ref = _row(ws)
    return TurbineModel(wind_speed=ws, rpm=float(ref["rotor_speed_rpm"]), pitch=float(ref["pitch_deg"]),
                        **kw).steady()


def _aerodyn_axes_loads(ws):
    """Thrust and torque (kN, kN m) of the steady state with AeroDyn 15's section axes."""
    ref = _row(ws)
    m = TurbineModel(wind_speed=ws, rpm=float(ref["rotor_speed_rpm"]), pitch=float(ref["pitch_deg"]))
    base = m.aeroelastic
    am = AeroelasticModel(base.structure, base.rotor, dataclasses.replace(base.conditions, section_axes="aerodyn"))
    st = solve_steady_state(am, m.is_isotropic, n_intervals=m.n_intervals)
    t = am.aero_terms(st.azimuths, st.states)
    loads = [integrate_rotor_loads(am.rotor, t.section_force[i], t.section_position[i], np.zeros(3),
                                   am.kinematics.shaft) for i in range(st.azimuths.size)]
    return np.mean([x.thrust for x in loads]) / 1e3, np.mean([x.torque for x in loads]) / 1e3, am.bem


@pytest.fixture(scope="module")
def geometry():
    """AeroDyn blade nodes (root and tip included, m from the apex), rotor apex, tower table."""
    turbine = load_turbine()
    nodes = turbine.hub_radius + load_aero_blade(DATA_DIR / "NRELOffshrBsline5MW_AeroDyn_blade.dat").span
    apex = (turbine.overhang * np.cos(turbine.shaft_tilt), 0.0, turbine.hub_height)
    return turbine, nodes, apex, tower_oracle.read_tower_table(DATA_DIR / "AeroDyn.dat")


def test_reference_disk_inflow_is_uniform_wind_with_tower_potential_flow(geometry):
    turbine, nodes, apex, tower = geometry
    ws = REFERENCE["wind_speed_m_s"]
    rotating = ws >= 5                                 # at 3 and 4 m/s the rotor barely turns
    ratio = REFERENCE["disk_inflow_m_s"][rotating] / ws[rotating]
    no_tower = tower_oracle.disk_averaged_inflow(1.0, nodes, apex, turbine.shaft_tilt, turbine.precone, None)
    with_tower = tower_oracle.disk_averaged_inflow(1.0, nodes, apex, turbine.shaft_tilt, turbine.precone, tower)
    # a uniform wind alone gives cos(tilt), 0.5 % above the reference at every wind speed
    assert no_tower == pytest.approx(np.cos(turbine.shaft_tilt), rel=1e-12)
    assert np.all(no_tower > ratio * 1.005)
    # the tower's potential flow (TwrPotent = 1) gives the reference's average with nothing fitted
    assert with_tower == pytest.approx(0.99104, abs=2e-5)
    np.testing.assert_allclose(ratio, with_tower, rtol=1e-3)


def test_nearly_parked_rotor_rules_out_a_sheared_wind(geometry):
    """Both a 0.13 shear without the tower and the tower with uniform wind give the rotating
    reference's 0.9906; at 3 m/s, where the rotor barely turns, only the tower reaches its value."""
    turbine, nodes, apex, tower = geometry
    frame = (nodes, apex, turbine.shaft_tilt, turbine.precone)
    ws = REFERENCE["wind_speed_m_s"]
    rotating = REFERENCE["disk_inflow_m_s"][ws >= 5] / ws[ws >= 5]
    sheared = tower_oracle.disk_averaged_inflow(1.0, *frame, None, shear_exponent=0.13)
    assert sheared == pytest.approx(np.mean(rotating), rel=5e-4)
    parked = _row(3.0)["disk_inflow_m_s"] / 3.0
    psi = np.radians(np.arange(0.0, 120.0, 0.5))
    shear_only = [tower_oracle.disk_inflow_at(p, 1.0, *frame, None, shear_exponent=0.13) for p in psi]
    with_tower = [tower_oracle.disk_inflow_at(p, 1.0, *frame, tower) for p in psi]
    assert max(shear_only) < 0.992 < np.cos(turbine.shaft_tilt) < parked < max(with_tower)


def test_potential_flow_formula():
    """AeroDyn's baseline: u = -1/xbar^2 straight upwind, +1/ybar^2 beside the tower; zero influence
    more than one radius above the tower top, tapered within it."""
    u, v = tower_oracle.potential_flow(2.0, 0.0)
    assert (u, v) == (-0.25, 0.0)
    assert tower_oracle.potential_flow(0.0, 2.0)[0] == 0.25
    tower = tower_oracle.TowerTable(np.array([0.0, 10.0]), np.array([2.0, 2.0]))
    pts = np.array([[-2.0, 0.0, 5.0], [-2.0, 0.0, 11.5], [-2.0, 0.0, 10.5]])
    dv = tower_oracle.tower_disturbance(pts, 10.0, tower)
    assert dv[0, 0] == pytest.approx(-2.5) and dv[1, 0] == 0.0
    assert dv[2, 0] == pytest.approx(-10.0 * np.cos(np.pi / 4) ** 2 / 4)


@pytest.mark.parametrize("ws", BELOW_RATED)
def test_loads_below_rated_within_3_percent_of_openfast(ws):
    ref, s = _row(ws), _steady(ws)
    assert s.thrust / 1e3 == pytest.approx(ref["thrust_kN"], rel=0.03)
    assert s.torque / 1e3 == pytest.approx(ref["torque_kNm"], rel=0.03)


@pytest.mark.parametrize("ws", ABOVE_RATED)
def test_loads_above_rated_at_the_reference_inflow(ws):
    """The model's values at uniform inflow and their deviation from OpenFAST: thrust +0.8 ...
    +1.8 %, torque +0.6 ... +2.0 % (before, the root and tip nodes unloaded: +1.7 ... +4.9 % and
    +1.4 ... +5.3 %); the loaded end nodes change the thrust by +0.1 % (12 m/s) to -3.7 % (20 m/s)
    and the torque by -0.1 % to -4.4 % (25 m/s)."""
    ref, s = _row(ws), _steady(ws)
    thrust, torque = MODEL_ABOVE_RATED[int(ws)]
    assert s.thrust / 1e3 == pytest.approx(thrust, rel=2e-3)
    assert s.torque / 1e3 == pytest.approx(torque, rel=2e-3)
    assert 0.008 < thrust / ref["thrust_kN"] - 1 < 0.018
    assert 0.006 < torque / ref["torque_kNm"] - 1 < 0.020
    old_t, old_q = MODEL_ABOVE_RATED_UNLOADED_ENDS[int(ws)]
    assert 0.017 < old_t / ref["thrust_kN"] - 1 < 0.05 and 0.014 < old_q / ref["torque_kNm"] - 1 < 0.053
    assert -0.038 < thrust / old_t - 1 < 0.001 and -0.044 < torque / old_q - 1 < -0.001
    # the finite rotation of the sections (docstring, 4), before the end nodes
    lin_t, lin_q = MODEL_ABOVE_RATED_LINEAR_TURN[int(ws)]
    assert -0.0040 < old_t / lin_t - 1 < -0.0001 and -0.0040 < old_q / lin_q - 1 < 0.0


@pytest.mark.parametrize("ws", ABOVE_RATED)
def test_loads_above_rated_within_3_percent_of_openfast(ws):
    ref, s = _row(ws), _steady(ws)
    assert s.thrust / 1e3 == pytest.approx(ref["thrust_kN"], rel=0.03)
    assert s.torque / 1e3 == pytest.approx(ref["torque_kNm"], rel=0.03)


def _end_node_oracle(node, ws, rpm, pitch, psi):
    turbine = load_turbine()
    blade = load_aero_blade(DATA_DIR / "NRELOffshrBsline5MW_AeroDyn_blade.dat")
    table = {"root": "Cylinder1.dat", "tip": "NACA64_A17.dat"}[node]
    af = load_airfoil(DATA_DIR / "Airfoils" / table)
    return end_nodes.end_node_loads(node, ws, rpm, pitch, span=blade.span, twist_deg=blade.twist_deg,
                                    chord=blade.chord, airfoil_alpha_deg=af.alpha_deg, airfoil_cl=af.cl,
                                    airfoil_cd=af.cd, hub_radius=turbine.hub_radius,
                                    precone=turbine.precone, shaft_tilt=turbine.shaft_tilt, azimuths=psi)


@pytest.mark.parametrize("ws, thrust_kN, torque_kNm", [
    (8.0, 2.77, -2.1), (12.0, 0.33, -4.9), (16.0, -10.23, -9.6), (20.0, -11.88, -81.6), (25.0, -10.06, -183.6)])
def test_root_and_tip_nodes_carry_aerodyns_fixed_induction_loads(ws, thrust_kN, torque_kNm):
    """The end nodes (a = 1, a' = 0: phi = 0, alpha = -(twist + pitch), W = V_y) in the rigid BEM
    against AeroDyn's equations (tests/oracles/aerodyn_end_nodes.py), and their share of the rotor
    loads: the BEM with the end-node weights set to zero (the model before) minus the BEM with them
    is the oracle's contribution of the two nodes (cylinder root: drag only, at 1.9 m/s)."""
    ref = _row(ws)
    rotor = load_aero_rotor()
    psi = 2 * np.pi * np.arange(72) / 72
    args = (ws, float(ref["rotor_speed_rpm"]), float(ref["pitch_deg"]))
    bem = steady_bem(rotor, *args, shear_exponent=0.0, azimuths=psi)
    tip, root = (_end_node_oracle(n, *args, psi) for n in ("tip", "root"))
    assert np.flatnonzero(rotor.fixed_induction).tolist() == [0, rotor.n_sections - 1]
    assert np.all(bem.axial_induction[:, [0, -1]] == 1.0) and np.all(bem.tangential_induction[:, [0, -1]] == 0.0)
    assert np.degrees(bem.angle_of_attack[:, -1]) == pytest.approx(tip.angle_of_attack_deg, abs=1e-9)
    scale = np.max(np.abs(tip.normal_force))
    # AeroDyn interpolates the table linearly, the model with a PCHIP: equal on table angles
    np.testing.assert_allclose(bem.normal_force[:, -1], tip.normal_force, atol=0.03 * scale)
    np.testing.assert_allclose(bem.tangential_force[:, -1], tip.tangential_force,
                               atol=0.01 * np.max(np.abs(tip.tangential_force)))
    unloaded = dataclasses.replace(rotor, width=np.where(rotor.fixed_induction, 0.0, rotor.width))
    before = steady_bem(unloaded, *args, shear_exponent=0.0, azimuths=psi)
    d_thrust, d_torque = bem.thrust - before.thrust, bem.torque - before.torque
    assert d_thrust == pytest.approx(tip.thrust + root.thrust, abs=0.03 * abs(tip.thrust) + 20.0)
    assert d_torque == pytest.approx(tip.torque + root.torque, rel=0.003)
    assert (d_thrust / 1e3, d_torque / 1e3) == pytest.approx((thrust_kN, torque_kNm), abs=0.05)
    assert abs(root.thrust) < 1.0 and abs(root.torque) < 50.0


def test_rigid_bem_within_2_percent_at_every_rotating_wind_speed():
    """The rigid-rotor BEM with the end nodes loaded against the reference, 5-25 m/s: within
    2.0 % in thrust and torque (before: -1.1 ... +4.6 % and +0.2 ... +5.2 %)."""
    rotor = load_aero_rotor()
    unloaded = dataclasses.replace(rotor, width=np.where(rotor.fixed_induction, 0.0, rotor.width))
    worst_new, worst_old = 0.0, 0.0
    for ws in ROTATING:
        ref = _row(ws)
        args = (ws, float(ref["rotor_speed_rpm"]), float(ref["pitch_deg"]))
        for r, worst in ((rotor, "new"), (unloaded, "old")):
            b = steady_bem(r, *args, shear_exponent=0.0, n_azimuths=12)
            dev = max(abs(b.thrust / 1e3 / ref["thrust_kN"] - 1), abs(b.torque / 1e3 / ref["torque_kNm"] - 1))
            if worst == "new":
                worst_new = max(worst_new, dev)
            else:
                worst_old = max(worst_old, dev)
    assert worst_new < 0.0205
    assert 0.05 < worst_old < 0.053


@pytest.mark.parametrize("ws, thrust_drop, torque_drop", [
    (12.0, 0.0015, 0.0017), (16.0, 0.0034, 0.0029), (20.0, 0.0060, 0.0049), (25.0, 0.0098, 0.0087)])
def test_tower_potential_flow_lowers_the_loads_by_under_one_percent(geometry, ws, thrust_drop, torque_drop):
    """Rigid-rotor BEM with and without the tower's potential flow at the sections (all the
    model's nodes): applied to the aeroelastic model's thrust, the model stays within 1.7 % of
    the reference (before the loaded end nodes: 3 % high from 16 m/s even with the tower)."""
    turbine, _, apex, tower = geometry
    rotor = load_aero_rotor()
    ref = _row(ws)
    psi = 2 * np.pi * np.arange(360) / 360
    args = (rotor, ws, float(ref["rotor_speed_rpm"]), float(ref["pitch_deg"]))
    pts = tower_oracle.rotor_points(psi, rotor.radius, apex, rotor.shaft_tilt, rotor.precone)
    free = steady_bem(*args, shear_exponent=0.0, azimuths=psi)
    disturbed = steady_bem(*args, shear_exponent=0.0, azimuths=psi,
                           extra_inflow=tower_oracle.tower_disturbance(pts, ws, tower))
    assert 1 - disturbed.thrust / free.thrust == pytest.approx(thrust_drop, abs=3e-4)
    assert 1 - disturbed.torque / free.torque == pytest.approx(torque_drop, abs=3e-4)
    model_thrust = MODEL_ABOVE_RATED[int(ws)][0] * (1 - thrust_drop)
    assert abs(model_thrust / ref["thrust_kN"] - 1) < 0.017
    old_thrust = MODEL_ABOVE_RATED_UNLOADED_ENDS[int(ws)][0] * (1 - thrust_drop)
    if ws >= 16:
        assert old_thrust / ref["thrust_kN"] - 1 > 0.03


@pytest.mark.parametrize("ws, low, high", [(12.0, 0.15, 0.22), (16.0, 0.04, 0.10), (22.0, 0.01, 0.06)])
def test_pitch_offset_to_the_reference_thrust(ws, low, high):
    """The pitch at which the model gives the reference thrust: +0.19 deg (12 m/s), +0.07 deg
    (16 m/s), +0.03 deg (22 m/s) above the reference pitch (before the loaded end nodes
    +0.16 ... +0.24 deg at every wind speed)."""
    ref = _row(ws)

    def thrust_error(pitch):
        s = TurbineModel(wind_speed=ws, rpm=float(ref["rotor_speed_rpm"]), pitch=pitch).steady()
        return s.thrust / 1e3 - ref["thrust_kN"]

    p0 = float(ref["pitch_deg"])
    offset = brentq(thrust_error, p0 - 1.0, p0 + 1.0, xtol=2e-3) - p0
    assert low < offset < high


@pytest.mark.parametrize("ws", [16.0])
def test_uniform_inflow_values_old_and_new(ws):
    """Node-to-node integration at uniform inflow (the end nodes then unloaded): 1.4 % (thrust)
    and 1.2 % (torque) below the old strip-rule values; the finite rotation and the loaded end
    nodes followed (MODEL_ABOVE_RATED_UNLOADED_ENDS, MODEL_ABOVE_RATED)."""
    old_t, old_q, new_t, new_q = UNIFORM_INFLOW[int(ws)]
    assert new_t / old_t - 1 == pytest.approx(-0.014, abs=0.002)
    assert new_q / old_q - 1 == pytest.approx(-0.012, abs=0.002)
    assert MODEL_ABOVE_RATED_LINEAR_TURN[int(ws)] == (new_t, new_q)
    s = _steady(ws)
    assert (s.thrust / 1e3, s.torque / 1e3) == pytest.approx(MODEL_ABOVE_RATED[int(ws)], rel=2e-3)


@pytest.mark.parametrize("ws, flex_t, flex_q, exact_t", [
    (12.0, -0.0147, -0.0146, 0.0013), (16.0, -0.0055, -0.0063, 0.0054), (20.0, 0.0000, -0.0005, 0.0042)])
def test_aerodyn_section_axes_give_openfast_sign_of_flexibility(ws, flex_t, flex_q, exact_t):
    """With AeroDyn's section axes the flexible rotor carries less thrust and torque than the
    rigid BEM at the same pitch, as in welib's rigid and flexible OpenFAST runs of this turbine
    (1.9 % and 2.4 % at 12 m/s, 0.8 % and 1.1 % at 16 m/s, 0.1-0.4 % and 0.3-0.7 % from 20 m/s);
    the exact section plane (the default) gives 0.1-0.5 % more. (Before the loaded end nodes:
    -1.44, -0.72, -0.12 % in thrust with AeroDyn's axes, +0.12, +0.52, +0.50 % with the exact
    plane.)"""
    thrust, torque, bem = _aerodyn_axes_loads(ws)
    assert (thrust, torque) == pytest.approx(MODEL_AERODYN_AXES[int(ws)], rel=2e-3)
    got_t, got_q = thrust / (bem.thrust / 1e3) - 1, torque / (bem.torque / 1e3) - 1
    exact = MODEL_ABOVE_RATED[int(ws)][0] / (bem.thrust / 1e3) - 1
    assert got_t == pytest.approx(flex_t, abs=5e-4) and got_q == pytest.approx(flex_q, abs=5e-4)
    assert exact == pytest.approx(exact_t, abs=5e-4)


@pytest.mark.parametrize("ws", [12.0, 16.0, 17.0, 22.0, 25.0])
def test_aerodyn_section_axes_within_1_percent(ws):
    """With AeroDyn's axes and the loaded end nodes: thrust +0.02 ... +0.8 %, torque +0.07 ...
    +0.6 % from 12 to 25 m/s (before the end nodes: within 3 % only to 16 m/s, thrust 3.3-4.6 %
    high from 17 m/s)."""
    ref = _row(ws)
    thrust, torque, _ = _aerodyn_axes_loads(ws)
    assert (thrust, torque) == pytest.approx(MODEL_AERODYN_AXES[int(ws)], rel=2e-3)
    assert 0.0 < thrust / ref["thrust_kN"] - 1 < 0.009 and 0.0 < torque / ref["torque_kNm"] - 1 < 0.007
    old_t, old_q = MODEL_AERODYN_AXES_UNLOADED_ENDS[int(ws)]
    if ws >= 17:
        assert 0.03 < old_t / ref["thrust_kN"] - 1 < 0.047
