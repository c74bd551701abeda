"""NREL 5-MW linearised modes at 8 m/s and 9 rpm against OpenFAST's own linearisation of the same
turbine (5MW_Land_Lin_Rotating, three azimuths, averaged multi-blade coordinates; ElastoDyn blade
flap 1 and 2 and edge 1 with the generator azimuth, no tower), per rotor mode: natural frequency
|lambda| / 2 pi and damping ratio.

The model has a flexible tower and drivetrain as well, so the agreement is not exact. Worst:
3.46 % in frequency (2nd flap BW) and, in damping, 4.2 % for the 1st flap modes, 3.3 % for the
1st edge, 7.7-9.2 % for the 2nd flap.

The blades are linearised about their steady deflection (about 3.2 m of flap at the tip): their
radial shortening couples flap and edge through the Coriolis force
(:meth:`engine.models.turbine.structure.TurbineStructure.deflection_coriolis`), as ElastoDyn's
kinematics (the axial reduction of the deflected blade) do. Without it (Coriolis about the
undeformed blades, before) the 1st edge dampings were 8.6 % (BW) and 11.7 % (FW) above
OpenFAST's; with it -3.3 % and -0.2 %; the flap modes move by less than 0.4 % in frequency and
0.5 points in damping.

Other candidates measured for the edge excess before that, none of them the cause: the blade
shapes (ElastoDyn's twisted polynomials, tests/oracles/elastodyn_blade_shapes.py: BW 7.8 %, FW
11.1 %), the tower (100 times stiffer: 12.4 % / 14.2 %), dynamic stall (quasi-steady: unchanged
to 0.01 %), the finite-difference steps (x 1000: unchanged), the averaged-MBC reduction (the
model's Coleman average within 0.05 points of its Floquet result), the tip node (AeroDyn's
frozen-wake linearisation loads it as the model does, BEMT.f90 ``computeFrozenWake``: induced
velocities ``-a V_x`` and ``a' V_y`` held, so the tip node's inflow angle follows the perturbed
V_x; its derivatives dropped, the edge excess falls by 4-5 points but the 1st flap S and 2nd
flap dampings come 5.6-8.9 % low).

The 2nd flap excess is the blade's assumed shapes: OpenFAST linearises ElastoDyn's polynomial
shapes turned by the structural twist, the model the coupled modes of its twisted beam, whose
2nd flap mode moves in plane the other way at the tip (-0.078 against +0.042 per unit flap).
With ElastoDyn's shapes the 2nd flap dampings are 2.8-4.5 % high (test below). The beam's modes
stay the model's: they are the modes of the blade's stiffness, ElastoDyn's shapes are fits.

History: with the root and tip nodes loaded as AeroDyn loads them (engine.models.turbine.aero.rotor,
the steady loads above rated within 2 % of OpenFAST's,
tests/models/turbine/test_openfast_steady_loads.py) the tip node, at the largest modal amplitude
and the full tip speed, added aerodynamic damping: 1st flap +5.2 ... +6.5 %, 2nd flap +10.5 %,
1st edge +4 %. Before (end nodes unloaded, sections turned by one finite rotation as ElastoDyn
turns them): worst 3.0 % in frequency (2nd flap BW) and 7.9 % in damping (1st flap S, 1st edge
FW 7.2 %); 3.1 % and 7.9 % with the former linearised turn of each section axis; 3.3 % and 9.3 %
(1st edge FW) with the former strip rule. With AeroDyn 15's section axes
(``section_axes="aerodyn"``: in-plane live sweep dropped) the 1st edge damping is higher (test
below), which is why the model's default axes are the exact section plane.
"""
import dataclasses

from pathlib import Path

import numpy as np
import pytest

from engine.models.openfast_lin.lin_set import load_lin_set
from engine.models.openfast_lin.mbc import mbc_average
from engine.methods.registry import analyze
from engine.models.turbine.aeroelastic import AeroelasticModel
from engine.models.turbine.linearization import linearize
from engine.models.turbine.model import TurbineModel, floquet_step_count
from engine.models.turbine.steady_state import solve_steady_state
from engine.models.turbine.structure import StructuralBasis, TurbineStructure
from oracles.elastodyn_blade_shapes import hermite_dofs

ROOT = Path(__file__).resolve().parents[3]
DATA = ROOT / "engine" / "data" / "openfast-lin" / "5MW_Land_Lin_Rotating"
BLADE = ROOT / "engine" / "data" / "nrel5mw" / "NRELOffshrBsline5MW_Blade.dat"
#: OpenFAST's modes in ascending frequency, named as the model names them
NAMES = ["1st flap BW", "1st flap S", "1st flap FW", "1st edge BW", "1st edge FW",
         "2nd flap BW", "2nd flap S", "2nd flap FW"]
#: model (natural frequency Hz, damping ratio): node-to-node integration with the root and tip nodes
#: loaded, sections turned by one finite rotation (engine.models.turbine.aeroelastic), Coriolis
#: coupling of the deflected blades
MODEL = {"1st flap BW": (0.5898, 0.6481), "1st flap S": (0.7312, 0.5172), "1st flap FW": (0.8419, 0.4584),
         "1st edge BW": (0.9519, 0.0158), "1st edge FW": (1.2555, 0.0123), "2nd flap BW": (1.7737, 0.1698),
         "2nd flap S": (1.9877, 0.1538), "2nd flap FW": (2.0712, 0.1458)}
#: before, Coriolis about the undeformed blades
MODEL_UNDEFORMED_CORIOLIS = {"1st flap BW": (0.5882, 0.6461), "1st flap S": (0.7314, 0.5154),
                             "1st flap FW": (0.8408, 0.4564), "1st edge BW": (0.9538, 0.0177),
                             "1st edge FW": (1.2576, 0.0138), "2nd flap BW": (1.7742, 0.1700),
                             "2nd flap S": (1.9872, 0.1537), "2nd flap FW": (2.0711, 0.1459)}
#: before, the root and tip nodes unloaded. The strip rule gave 0.5842/0.6403, 0.7285/0.5076,
#: 0.8379/0.4509, 0.9548/0.0175, 1.2586/0.0136, 1.7763/0.1643, 1.9893/0.1486, 2.0733/0.1410;
#: MODEL_LINEAR_TURN the node-to-node rule with the linearised turn of each axis.
MODEL_UNLOADED_ENDS = {"1st flap BW": (0.5818, 0.6140), "1st flap S": (0.7292, 0.4838),
                       "1st flap FW": (0.8399, 0.4297), "1st edge BW": (0.9541, 0.0170),
                       "1st edge FW": (1.2578, 0.0133), "2nd flap BW": (1.7815, 0.1538),
                       "2nd flap S": (1.9951, 0.1390), "2nd flap FW": (2.0790, 0.1320)}
MODEL_LINEAR_TURN = {"1st flap BW": (0.5798, 0.6157), "1st flap S": (0.7271, 0.4840),
                     "1st flap FW": (0.8378, 0.4306), "1st edge BW": (0.9546, 0.0168),
                     "1st edge FW": (1.2584, 0.0130), "2nd flap BW": (1.7808, 0.1534),
                     "2nd flap S": (1.9943, 0.1388), "2nd flap FW": (2.0783, 0.1318)}


@pytest.fixture(scope="module")
def openfast():
    r = mbc_average(load_lin_set([DATA / f"Main.{i}.lin" for i in (1, 12, 24)]))
    order = np.argsort(r.natural_frequencies_hz)[:len(NAMES)]
    return {n: (r.natural_frequencies_hz[k], r.damping_ratios[k]) for n, k in zip(NAMES, order)}


def _modes(aeroelastic: AeroelasticModel, m: TurbineModel) -> dict:
    system = linearize(aeroelastic, solve_steady_state(aeroelastic, m.is_isotropic, n_intervals=m.n_intervals),
                       name="turbine")
    res = analyze(system, method="floquet", labelling=m.labelling(), n_steps=floquet_step_count(system),
                  closed_form=True)
    return {x.label: (abs(x.eigenvalue) / (2 * np.pi), x.damping_ratio) for x in res.modes if x.label in NAMES}


@pytest.fixture(scope="module")
def model():
    res = TurbineModel(wind_speed=8.0, rpm=9.0, pitch=0.0).modes()
    return {m.label: (abs(m.eigenvalue) / (2 * np.pi), m.damping_ratio) for m in res.modes if m.label in NAMES}


def test_model_values(model):
    for name, (f, zeta) in MODEL.items():
        assert model[name][0] == pytest.approx(f, abs=2e-4), name
        assert model[name][1] == pytest.approx(zeta, abs=2e-4), name
        # the Coriolis coupling of the deflected blades: the edge dampings down by 0.0015-0.0019,
        # the rest within 0.3 % in frequency and 0.002 in damping
        f_0, zeta_0 = MODEL_UNDEFORMED_CORIOLIS[name]
        assert abs(f / f_0 - 1) < 0.003, name
        if "edge" in name:
            assert -0.0020 < zeta - zeta_0 < -0.0014, name
        else:
            assert abs(zeta - zeta_0) < 0.0021, name
        # the loaded end nodes: frequencies -0.4 ... +1.1 %, dampings up by 0.0005-0.032
        f_ends, zeta_ends = MODEL_UNLOADED_ENDS[name]
        assert abs(f_0 / f_ends - 1) < 0.012 and 0.0004 < zeta_0 - zeta_ends < 0.033, name
        # the finite rotation of the sections: the flap modes up to 0.35 % in frequency
        f_old, zeta_old = MODEL_LINEAR_TURN[name]
        assert abs(f_ends / f_old - 1) < 0.004 and abs(zeta_ends - zeta_old) < 0.002, name


def test_rotor_modes_agree_with_openfast_linearisation(model, openfast):
    assert openfast["1st flap BW"][1] > 0.6 and openfast["1st edge BW"][1] < 0.02   # the mapping
    for name in NAMES:
        f, zeta = model[name]
        f_of, zeta_of = openfast[name]
        assert f == pytest.approx(f_of, rel=0.035), name
        assert zeta == pytest.approx(zeta_of, rel=0.10), name


def test_first_edge_dampings_within_4_percent_with_the_deflected_blades_coriolis(model, openfast):
    """1st edge: -3.3 % (BW) and -0.2 % (FW) of OpenFAST's damping; with the Coriolis of the
    undeformed blades +8.6 % and +11.7 % (FW past the 10 % bound)."""
    for name, want, before in (("1st edge BW", -0.033, 0.086), ("1st edge FW", -0.002, 0.117)):
        assert model[name][1] / openfast[name][1] - 1 == pytest.approx(want, abs=0.005), name
        assert MODEL_UNDEFORMED_CORIOLIS[name][1] / openfast[name][1] - 1 == pytest.approx(before, abs=0.005), name


def test_aerodyn_section_axes_raise_the_edge_damping(openfast):
    """AeroDyn 15's section axes (live sweep dropped; with the loaded end nodes the steady loads
    above rated within 0.9 % of OpenFAST's, tests/models/turbine/test_openfast_steady_loads.py)
    raise the model's 1st edge damping: FW 2.6 % above OpenFAST's (default axes -0.2 %), BW
    -0.6 % (-3.3 %); with the Coriolis of the undeformed blades FW 15.3 % (11.7 %), BW 12.0 %
    (8.6 %)."""
    m = TurbineModel(wind_speed=8.0, rpm=9.0, pitch=0.0)
    am = m.aeroelastic
    axes = dataclasses.replace(am.conditions, section_axes="aerodyn")
    got = _modes(AeroelasticModel(am.structure, am.rotor, axes), m)
    assert got["1st edge FW"][1] / openfast["1st edge FW"][1] - 1 == pytest.approx(0.026, abs=0.005)
    assert got["1st edge BW"][1] / openfast["1st edge BW"][1] - 1 == pytest.approx(-0.006, abs=0.005)
    for name in NAMES:                                   # frequencies stay within 3.5 %
        assert got[name][0] == pytest.approx(openfast[name][0], rel=0.035), name


#: the model with ElastoDyn's blade shapes (oracles.elastodyn_blade_shapes) instead of the beam's modes
MODEL_ELASTODYN_SHAPES = {"1st flap BW": (0.5935, 0.6422), "1st flap S": (0.7361, 0.5124),
                          "1st flap FW": (0.8466, 0.4545), "1st edge BW": (0.9580, 0.0157),
                          "1st edge FW": (1.2615, 0.0123), "2nd flap BW": (1.8073, 0.1622),
                          "2nd flap S": (2.0271, 0.1469), "2nd flap FW": (2.1062, 0.1397)}


def test_elastodyn_blade_shapes_explain_the_second_flap_damping(model, openfast):
    """With ElastoDyn's assumed blade shapes (polynomials of the blade file turned by the structural
    twist, what OpenFAST's linearisation uses) in place of the beam's coupled modes, the 2nd flap
    dampings come within 2.8-4.5 % of OpenFAST's (beam modes 7.7-9.2 %): their in-plane tip part
    is +0.042 against the beam mode's -0.078 (tests/oracles/test_elastodyn_blade_shapes.py). The
    1st flap dampings within 3.3 %, the 1st edge -3.8 % (BW) and -0.5 % (FW); with the Coriolis
    of the undeformed blades the edge stayed 7.8 % and 11.1 % high with these shapes."""
    m = TurbineModel(wind_speed=8.0, rpm=9.0, pitch=0.0)
    am = m.aeroelastic
    turbine = am.structure.turbine
    basis = StructuralBasis(turbine, blade_shapes=hermite_dofs(BLADE, am.structure.basis.blade_beam.mesh.nodes))
    got = _modes(AeroelasticModel(TurbineStructure(turbine, am.structure.params, basis), am.rotor, am.conditions), m)
    for name, (f, zeta) in MODEL_ELASTODYN_SHAPES.items():
        assert got[name][0] == pytest.approx(f, abs=2e-4), name
        assert got[name][1] == pytest.approx(zeta, abs=2e-4), name
        assert got[name][0] == pytest.approx(openfast[name][0], rel=0.035), name
    for name in ("2nd flap BW", "2nd flap S", "2nd flap FW"):
        assert abs(got[name][1] / openfast[name][1] - 1) < 0.05, name
        assert model[name][1] / openfast[name][1] - 1 > 0.075, name          # the beam's modes
    for name in NAMES[:3]:
        assert abs(got[name][1] / openfast[name][1] - 1) < 0.035, name
    assert got["1st edge FW"][1] / openfast["1st edge FW"][1] - 1 == pytest.approx(-0.005, abs=0.005)
    assert got["1st edge BW"][1] / openfast["1st edge BW"][1] - 1 == pytest.approx(-0.038, abs=0.005)
