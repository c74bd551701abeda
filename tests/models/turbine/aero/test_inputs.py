"""Loaders of the aerodynamic OpenFAST files: values of the shipped NREL 5-MW files and located
errors on corrupted copies."""
from pathlib import Path

import numpy as np
import pytest

from engine.models.turbine.aero.inputs import (load_aero_blade, load_aerodyn, load_airfoil,
                                        load_inflow_wind)
from engine.core.validation import InputError
from engine.models.turbine.aero.rotor import sections_from_blade

DATA = Path(__file__).resolve().parents[4] / "engine" / "data" / "nrel5mw"
BLADE = DATA / "NRELOffshrBsline5MW_AeroDyn_blade.dat"


def _corrupt(tmp_path, source, old, new, count=1):
    text = source.read_text()
    assert old in text, f"{old!r} not in {source.name}"
    target = tmp_path / source.name
    target.write_text(text.replace(old, new, count))
    return target


def test_blade_file_values():
    b = load_aero_blade(BLADE)
    assert b.n_nodes == 19  # NumBlNds; the extra row after the comment is not read
    assert b.span[0] == 0.0 and b.span[-1] == pytest.approx(61.4999)
    assert b.chord.max() == pytest.approx(4.652)
    assert b.twist_deg[0] == pytest.approx(13.308) and b.twist_deg[-1] == pytest.approx(0.106)
    assert list(b.airfoil_id) == [1, 1, 1, 2, 3, 4, 4, 5, 6, 6, 7, 7, 8, 8, 8, 8, 8, 8, 8]


def test_airfoil_values():
    a = load_airfoil(DATA / "Airfoils" / "DU25_A17.dat")
    assert a.name == "DU25_A17" and a.alpha_deg.size == 140
    assert a.alpha_deg[0] == -180.0 and a.alpha_deg[-1] == 180.0
    assert a.unsteady is not None
    assert a.unsteady.alpha0_deg == -3.2 and a.unsteady.c_nalpha == pytest.approx(6.4462)
    assert a.unsteady.values["UACutout"] == 45.0  # "DEFAULT"
    assert np.all(np.diff(a.alpha_deg) > 0)
    cyl = load_airfoil(DATA / "Airfoils" / "Cylinder1.dat")
    assert np.all(cyl.cl == 0) and np.all(cyl.cd == 0.5)


def test_aerodyn_and_inflow_values():
    s = load_aerodyn(DATA / "AeroDyn.dat")
    assert s.air_density == 1.225 and s.tip_loss and s.hub_loss and s.tangential_induction
    assert not s.drag_in_axial_induction and not s.drag_in_tangential_induction
    assert len(s.airfoil_files) == 8 and s.airfoil_files[2].endswith("DU40_A17.dat")
    w = load_inflow_wind(DATA / "InflowWind.dat")
    assert (w.wind_speed, w.reference_height, w.shear_exponent) == (8.0, 90.0, 0.0)


AIRFOIL = DATA / "Airfoils" / "DU25_A17.dat"
LOADERS = {"blade": load_aero_blade, "airfoil": load_airfoil, "aerodyn": load_aerodyn, "inflow": load_inflow_wind}


@pytest.mark.parametrize("loader, source, old, new, message", [
    ("blade", BLADE, "4.4580000E+00", "4.45x0E+00",
     r"NRELOffshrBsline5MW_AeroDyn_blade\.dat, line 13, field blade table row 7 column BlChord: expected a number"),
    ("blade", BLADE, "4.4580000E+00", "-4.458", r"line 13, field blade table row 7 column BlChord: must be > 0"),
    ("blade", BLADE, "19   NumBlNds", "25   NumBlNds", r"field blade table: table ends after 20 of 25 rows"),
    ("blade", BLADE, "19   NumBlNds", "x9   NumBlNds", r"line 4, field NumBlNds: expected an integer"),
    ("airfoil", AIRFOIL, "   -175.00    0.368", "   -175.00    0.3z8",
     r"DU25_A17\.dat, line 56, field polar table row 2 column Cl"),
    ("airfoil", AIRFOIL, "   -175.00", "   -185.00", r"polar table row 2 column Alpha: must increase"),
    ("airfoil", AIRFOIL, "6.4462   C_nalpha", "abc   C_nalpha",
     r"line 22, field C_nalpha: expected a number, got 'abc'"),
    ("airfoil", AIRFOIL, "True          InclUAdata", "Maybe          InclUAdata",
     r"field InclUAdata: expected True or False"),
    ("aerodyn", DATA / "AeroDyn.dat", '"default"     AirDens', "-1.0     AirDens",
     r"AeroDyn\.dat, line 17, field AirDens: must be a finite"),
    ("inflow", DATA / "InflowWind.dat", "0   PLExp", "zero   PLExp", r"InflowWind\.dat, line 16, field PLExp"),
    ("inflow", DATA / "InflowWind.dat", "90   RefHt ", "90   RefHeight ", r"field RefHt: parameter not found"),
])
def test_corrupt_files_name_file_line_and_field(tmp_path, loader, source, old, new, message):
    bad = _corrupt(tmp_path, source, old, new)
    with pytest.raises(InputError, match=message):
        LOADERS[loader](bad)


def test_missing_file(tmp_path):
    with pytest.raises(InputError, match=r"cannot read file"):
        load_aerodyn(tmp_path / "missing.dat")


def test_rotor_missing_airfoil_and_bad_airfoil_id(tmp_path):
    from engine.models.turbine.aero.rotor import load_aero_rotor
    import shutil
    shutil.copytree(DATA / "Airfoils", tmp_path / "Airfoils")
    shutil.copy(BLADE, tmp_path / BLADE.name)
    _corrupt(tmp_path, DATA / "AeroDyn.dat", "DU21_A17.dat", "DU99_A17.dat")
    with pytest.raises(InputError, match=r"AeroDyn\.dat, field AFNames\(7\): airfoil file "
                                         r"'\.\./5MW_Baseline/Airfoils/DU99_A17\.dat' not found"):
        load_aero_rotor(tmp_path / "AeroDyn.dat")
    _corrupt(tmp_path, DATA / "AeroDyn.dat", "8   NumAFfiles", "8   NumAFfiles")
    _corrupt(tmp_path, BLADE, "1.4190000E+00        8", "1.4190000E+00        9")
    with pytest.raises(InputError, match=r"field blade table row 18 column BlAFID: must be in 1\.\.8"):
        load_aero_rotor(tmp_path / "AeroDyn.dat")
    rot = load_aero_rotor()
    # trapezoidal weights of all 19 nodes, root and tip included (AeroDyn v15's node-to-node
    # integration), summing to the 61.5 m blade. Before: the 17 interior nodes alone, summing to
    # 0.5 (61.6333 + 63 - 1.5 - 2.8667) = 60.13 m with the root and tip nodes taken as unloaded;
    # before that the v13 element strips, 2.7333, 4.1, 2.7333 m
    assert rot.n_sections == 19 and rot.width.sum() == pytest.approx(61.5, abs=2e-4)
    np.testing.assert_allclose(rot.width[[0, 1, 4, 6, 17, 18]], [0.68335, 2.05, 3.7583, 4.1, 2.05, 0.6833],
                               atol=2e-4)
    # AeroDyn's FixedInductions: the root node (hub loss) and the tip node (tip loss)
    assert np.flatnonzero(rot.fixed_induction).tolist() == [0, 18]
    assert rot.loss_tip_radius == pytest.approx(62.9999)


def test_quadrature_weights_of_the_blade_nodes(tmp_path):
    """Trapezoidal weights of all the nodes, root and tip included (their loads are not zero:
    AeroDyn's fixed inductions there); nodes that do not increase along the span are refused with
    the file, line and field."""
    b = load_aero_blade(BLADE)
    nodes, radius, weight = sections_from_blade(b, 1.5, 63.0)
    f = np.cos(np.pi * (radius - 1.5) / 61.5) + 2.0        # any load, nonzero at root and tip
    assert np.sum(f * weight) == pytest.approx(np.trapezoid(f, radius), rel=1e-12)
    assert nodes[0] == 0 and nodes[-1] == 18 and radius[0] == 1.5
    assert weight[0] == pytest.approx(0.5 * 1.3667) and weight[1] == pytest.approx(0.5 * (5.6 - 1.5))
    bad = _corrupt(tmp_path, BLADE, "1.0250000E+01 -1.0909141E-01", "6.0000000E+00 -1.0909141E-01")
    with pytest.raises(InputError, match=r"line 11, field blade table row 5 column BlSpn: must increase"):
        load_aero_blade(bad)
