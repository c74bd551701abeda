"""The IEA Wind 15-MW turbine built in from its OpenFAST deck: the deck's published numbers, its
standstill frequencies against published values, decks by path with and without a schedule.

Published values (Gaertner et al., "Definition of the IEA Wind 15-Megawatt Offshore Reference Wind
Turbine", NREL/TP-5000-75698, 2020): 1st flap 0.555 Hz, 1st edge 0.642 Hz (isolated blade, Table
2.1, from the BeamDyn/HAWC2 cross sections); 1st tower bending 0.17 Hz on the monopile (from the
mudline, Fig. 4-1; 0.181 Hz FA / 0.180 Hz SS in WISDEM,
github.com/IEAWindSystems/IEA-15-240-RWT/issues/247). The ElastoDyn blade file (WISDEM/PreComp
properties, github.com/IEAWindSystems/IEA-15-240-RWT/issues/193) gives, with an independent
Euler-Bernoulli beam, 0.540 Hz flap and 0.732 Hz edge
(github.com/IEAWindSystems/IEA-15-240-RWT/issues/278): the model reads that file, so those are its
reference. The tower is clamped at its base 15 m above the sea level
(no monopile), which makes it stiffer than the published monopile tower.
"""
import math
import shutil

import numpy as np
import pytest

from engine.core.validation import InputError
from engine.io import PACKAGE_DATA
from engine.models.turbine.catalog import turbine_deck
from engine.models.turbine.model import TurbineModel

FST = PACKAGE_DATA / "iea15mw" / "IEA-15-240-RWT-Monopile" / "IEA-15-240-RWT-Monopile.fst"


@pytest.fixture(scope="module")
def deck():
    return turbine_deck("iea15mw")


def test_deck_has_the_published_configuration(deck):
    t = deck.definition
    assert t.n_blades == 3
    assert t.tip_radius == 120.97 and t.hub_radius == 3.97
    assert math.degrees(t.precone) == pytest.approx(-4.0) and math.degrees(t.shaft_tilt) == pytest.approx(-6.0)
    assert t.gearbox_ratio == 1.0                       # direct drive
    assert t.tower_base_height == 15.0 and t.tower_height == 144.386
    assert t.hub_height == pytest.approx(150.0, abs=0.01)   # 144.386 + 4.349 + 12.098 sin 6 deg
    assert t.hub_mass == 69131 and t.nacelle_mass == 644857 and t.yaw_bearing_mass == 28249
    assert t.generator_inertia == 1836784 and t.drivetrain_stiffness == 69737644900.0
    # blade mass from the ElastoDyn distributed mass: 68.5 t (68.507 t in ElastoDyn, issue 193)
    assert t.blade_mass == pytest.approx(68507, rel=2e-3)
    assert t.rotor_mass == pytest.approx(3 * t.blade_mass + 69131)
    assert t.blades[0].flap_damping_ratio == (0.0048, 0.0048)      # BldFlDmp1 spelling
    assert deck.rated_rpm == pytest.approx(7.56, abs=1e-3)          # from the schedule
    assert deck.schedule.at(25.0).pitch_deg == pytest.approx(20.5531)
    assert deck.max_ice_mass == 70000.0 and deck.max_rotor_speed_rpm == 20.0
    assert any("clamped at its base height 15 m" in n for n in deck.notes)
    assert any("HydroDyn, SubDyn" in n for n in deck.notes)


def test_aerodynamic_rotor_of_the_deck():
    m = TurbineModel(turbine="iea15mw", wind_speed=10.0, gravity=False, tilt=False)
    r = m.aeroelastic.rotor
    assert r.air_density == 1.225                       # AirDens "default"
    assert r.reference_height == 150.0 and r.shear_exponent == 0.12
    # trapezoidal weights of all 50 nodes, root and tip included, sum to the 117 m blade (before:
    # the 48 interior nodes alone, less than the blade by half the end intervals)
    assert r.n_sections == 50 and r.width.sum() == pytest.approx(r.radius[-1] - r.radius[0], rel=1e-12)
    assert r.radius[0] == r.hub_radius and r.radius[-1] == pytest.approx(r.tip_radius, abs=1e-3)
    assert r.width.sum() == pytest.approx(117.0, abs=1e-3)
    assert np.flatnonzero(r.fixed_induction).tolist() == [0, 49]
    assert r.drag_in_axial_induction and r.drag_in_tangential_induction
    assert [p.has_lift for p in r.polars[:3]] == [False, False, True]   # cylinders with C_L = 1e-4


def test_standstill_frequencies_against_published(deck):
    m = TurbineModel(turbine="iea15mw", aero=False, rpm=0.0, pitch=0.0, gravity=False, tilt=False)
    b = m.structure.basis
    flap1, edge1, flap2 = b.blade_frequencies_hz
    # the ElastoDyn blade file with an independent Euler-Bernoulli beam: 0.540 / 0.732 Hz
    assert flap1 == pytest.approx(0.540, rel=0.01) and edge1 == pytest.approx(0.732, rel=0.01)
    # the report's values (other cross sections): flap within 3 %, edge 13 % higher
    assert flap1 == pytest.approx(0.555, rel=0.03) and 0.64 < edge1 < 0.74
    assert 1.55 < flap2 < 1.66
    fa1, ss1 = b.tower_modes["fa"].frequencies_hz[0], b.tower_modes["ss"].frequencies_hz[0]
    # clamped at 15 m without the monopile: stiffer than the published 0.17-0.18 Hz on the monopile
    assert 0.18 < fa1 < 0.26 and 0.18 < ss1 < 0.26 and abs(fa1 - ss1) < 0.01
    # the coupled standstill rotor: the same families of modes
    freq = {mo.label: mo.frequency_hz for mo in m.modes("coleman").modes}
    assert freq["1st tower FA"] == pytest.approx(fa1, rel=0.02)
    assert freq["1st flap collective"] == pytest.approx(flap1, rel=0.04)


def test_deck_by_path_needs_rpm_and_pitch_without_a_schedule(tmp_path):
    shutil.copytree(PACKAGE_DATA / "iea15mw", tmp_path / "iea")
    fst = str(tmp_path / "iea" / "IEA-15-240-RWT-Monopile" / "IEA-15-240-RWT-Monopile.fst")
    with pytest.raises(InputError, match="has no operating schedule: set the rotor speed and the pitch"):
        TurbineModel(turbine=fst, wind_speed=10.0)
    with pytest.raises(InputError, match="has no operating schedule"):
        TurbineModel.operating_point(10.0, turbine=fst)
    m = TurbineModel(turbine=fst, aero=False, rpm=5.0, pitch=0.0)
    ref = TurbineModel(turbine="iea15mw", aero=False, rpm=5.0, pitch=0.0)
    assert np.array_equal(m.structure.basis.blade_frequencies_hz, ref.structure.basis.blade_frequencies_hz)
    csv = tmp_path / "ops.csv"
    csv.write_text("wind_speed_m_s,rotor_speed_rpm,pitch_deg\n4,5,0\n12,7,4\n")
    s = TurbineModel(turbine=fst, schedule=str(csv), wind_speed=8.0, aero=False)
    assert s.operating_rpm == 6.0 and s.operating_pitch == 2.0


def test_unknown_turbine_and_ice_beyond_the_blade_mass():
    with pytest.raises(InputError, match="unknown turbine 'vestas'"):
        TurbineModel(turbine="vestas", wind_speed=10.0)
    with pytest.raises(InputError, match="turbine deck '/nowhere/x.fst': file not found"):
        TurbineModel(turbine="/nowhere/x.fst", wind_speed=10.0)
    with pytest.raises(InputError, match=r"ice_mass must be in \[0, 20000\] kg for turbine 'nrel5mw'"):
        TurbineModel(ice_mass=30000.0)
    assert TurbineModel(turbine="iea15mw", ice_mass=30000.0, aero=False, rpm=5.0, pitch=0.0).ice_mass == 30000.0


def test_broken_deck_errors_name_file_line_and_field(tmp_path):
    shutil.copytree(PACKAGE_DATA / "iea15mw", tmp_path / "iea")
    root = tmp_path / "iea"
    fst = str(root / "IEA-15-240-RWT-Monopile" / "IEA-15-240-RWT-Monopile.fst")
    ed = root / "IEA-15-240-RWT-Monopile" / "IEA-15-240-RWT-Monopile_ElastoDyn.dat"
    ed.write_text(ed.read_text().replace("120.97                 TipRad", "12O.97                 TipRad"))
    with pytest.raises(InputError, match=r"IEA-15-240-RWT-Monopile_ElastoDyn\.dat, line 45: field TipRad: "
                                         r"expected a number, got '12O\.97'"):
        TurbineModel(turbine=fst, aero=False, rpm=5.0, pitch=0.0)
    shutil.copy(PACKAGE_DATA / "iea15mw" / "IEA-15-240-RWT-Monopile" / ed.name, ed)
    polar = root / "IEA-15-240-RWT" / "Airfoils" / "IEA-15-240-RWT_AeroDyn15_Polar_20.dat"
    lines = polar.read_text().splitlines()
    row = next(i for i, x in enumerate(lines) if x.startswith("-1.77000000000000e+02"))
    lines[row] = lines[row].replace("8.70302961217015e-02", "nan", 1)
    polar.write_text("\n".join(lines) + "\n")
    with pytest.raises(InputError, match=rf"IEA-15-240-RWT_AeroDyn15_Polar_20\.dat, line {row + 1}, field polar "
                                         rf"table row 2 column Cl: must be finite"):
        TurbineModel(turbine=fst, rpm=7.0, pitch=0.0, wind_speed=10.0).aeroelastic


def _two_tables(path):
    """Rewrite an AirfoilInfo file with one table into one with two (the second at another
    Reynolds number, its lift doubled so that reading it would show)."""
    lines = path.read_text().splitlines()
    i_tabs = next(i for i, x in enumerate(lines) if "NumTabs" in x)
    i_table = next(i for i, x in enumerate(lines) if x.split()[1:2] == ["Re"])
    table = lines[i_table:]
    second = [x.replace("3.000000                 Re", "9.000000                 Re") for x in table]
    n_alf = next(i for i, x in enumerate(second) if "NumAlf" in x)
    for k in range(n_alf + 3, len(second)):
        parts = second[k].split()
        if len(parts) == 4:
            second[k] = f"{parts[0]} {2 * float(parts[1]):.6e} {parts[2]} {parts[3]}"
    lines[i_tabs] = lines[i_tabs].replace("1                        NumTabs", "2                        NumTabs")
    path.write_text("\n".join(lines[:i_table] + table + second) + "\n")


def test_airfoil_file_with_several_tables_uses_the_first(tmp_path):
    from engine.models.turbine.aero.inputs import load_airfoil
    shutil.copytree(PACKAGE_DATA / "iea15mw", tmp_path / "iea")
    root = tmp_path / "iea"
    polar = root / "IEA-15-240-RWT" / "Airfoils" / "IEA-15-240-RWT_AeroDyn15_Polar_20.dat"
    one = load_airfoil(polar)
    _two_tables(polar)
    two = load_airfoil(polar)
    assert one.n_tables == 1 and two.n_tables == 2
    assert two.reynolds_millions == 3.0 and np.array_equal(two.cl, one.cl) and two.alpha_deg.size == 200
    assert two.unsteady.c_nalpha == one.unsteady.c_nalpha == 7.778098
    no_ua = load_airfoil(root / "IEA-15-240-RWT" / "Airfoils" / "IEA-15-240-RWT_AeroDyn15_Polar_00.dat")
    assert no_ua.unsteady is None
    ad = root / "IEA-15-240-RWT-Monopile" / "IEA-15-240-RWT-Monopile_AeroDyn15.dat"
    ad.write_text(ad.read_text().replace("1                      AFTabMod", "2                      AFTabMod"))
    deck = turbine_deck(str(root / "IEA-15-240-RWT-Monopile" / "IEA-15-240-RWT-Monopile.fst"))
    assert any("AFTabMod = 2" in n and "first table" in n for n in deck.notes)


def test_a_model_pickles_its_fields_only():
    import pickle
    m = TurbineModel(turbine="iea15mw", aero=False, rpm=5.0, pitch=0.0)
    m.structure  # cached: the deck, the structure
    data = pickle.dumps(m)
    assert len(data) < 2000                       # not the turbine data (a worker loads its own)
    back = pickle.loads(data)
    assert back == m and "structure" not in back.__dict__
    assert back.deck is m.deck                    # the per-process cache
