"""Turbine definition loaded from the OpenFAST files; malformed input names file, line, field."""
import math
import shutil

import numpy as np
import pytest

from engine.models.turbine.definition import DATA_DIR, load_turbine
from engine.models.turbine.schedule import load_operating_schedule
from engine.core.validation import InputError


@pytest.fixture(scope="module")
def turbine():
    return load_turbine()


def test_nrel5mw_configuration(turbine):
    t = turbine
    assert t.n_blades == 3
    assert t.tip_radius == 63.0 and t.hub_radius == 1.5
    assert math.degrees(t.precone) == pytest.approx(-2.5)
    assert math.degrees(t.shaft_tilt) == pytest.approx(-5.0)
    assert t.overhang == pytest.approx(-5.0191)
    assert t.tower_height == pytest.approx(87.6)
    assert t.hub_height == pytest.approx(90.0, abs=1e-3)        # published hub height
    assert t.hub_mass == 56780 and t.hub_inertia == 115926
    assert t.nacelle_mass == 240000 and t.nacelle_cm == (1.9, 0.0, 1.75)
    assert t.gearbox_ratio == 97 and t.generator_inertia == pytest.approx(534.116)
    assert t.generator_inertia_lss == pytest.approx(534.116 * 97 ** 2)
    assert t.drivetrain_stiffness == pytest.approx(8.67637e8)
    assert t.drivetrain_damping == pytest.approx(6.215e6)
    assert t.rated_rotor_speed == pytest.approx(12.1 * math.pi / 30)


def test_blade_and_tower_distributions(turbine):
    b = turbine.blades[0]
    assert b.span_fraction.size == 49
    # structural twist is the 3rd column (13.308 deg at the root), not the pitch-axis column
    assert math.degrees(b.structural_twist[0]) == pytest.approx(13.308)
    assert b.mass_per_length[0] == pytest.approx(678.935 * 1.04536)   # AdjBlMs applied
    assert b.flap_stiffness[-1] == pytest.approx(1.7e5) and b.edge_stiffness[0] == pytest.approx(1.81136e10)
    assert b.flap_damping_ratio == pytest.approx((0.00477465, 0.00477465))
    # published blade mass 17,740 kg (ElastoDyn integrates node-wise; trapezoid within 1 %)
    assert b.total_mass(turbine.blade_length) == pytest.approx(17740, rel=0.01)
    tw = turbine.tower
    assert tw.height_fraction.size == 11 and tw.fa_damping_ratio == (0.01, 0.01)
    # published tower mass 347,460 kg
    tower_mass = np.trapezoid(tw.mass_per_length, tw.height_fraction * turbine.tower_length)
    assert tower_mass == pytest.approx(347460, rel=1e-4)


def _copy_data(tmp_path):
    d = tmp_path / "nrel"
    shutil.copytree(DATA_DIR, d)
    return d


def _replace_line(path, old, new):
    lines = path.read_text().splitlines()
    idx = next(i for i, l in enumerate(lines) if old in l)
    lines[idx] = lines[idx].replace(old, new)
    path.write_text("\n".join(lines) + "\n")
    return idx + 1


@pytest.mark.parametrize("name, old, new, message", [
    ("ElastoDyn.dat", "    -5.0191   OverHang", "    -5.0x91   OverHang",
     r"ElastoDyn.dat, line {line}: field OverHang: expected a number"),
    ("ElastoDyn.dat", "GBRatio ", "GBRatiX ", r"ElastoDyn.dat: required field 'GBRatio' not found"),
    ("NRELOffshrBsline5MW_Blade.dat", "4.0063800E+02", "4.00638abc02",
     r"Blade.dat, line {line}: field BMassDen \(row 9\)"),
    ("NRELOffshrBsline5MW_Onshore_ElastoDyn_Tower.dat", "  1.1582000E+11  1.1582000E+11", "",
     r"Tower.dat, line \d+: table .* expected 4 columns"),
])
def test_corrupt_files_name_file_line_field(tmp_path, name, old, new, message):
    d = _copy_data(tmp_path)
    line = _replace_line(d / name, old, new)
    with pytest.raises(InputError, match=message.replace("{line}", str(line))):
        load_turbine(d / "ElastoDyn.dat")


def test_missing_blade_file(tmp_path):
    d = _copy_data(tmp_path)
    (d / "NRELOffshrBsline5MW_Blade.dat").unlink()
    with pytest.raises(InputError, match=r"line \d+: field BldFile\(1\): file .* not found"):
        load_turbine(d / "ElastoDyn.dat")


def test_operating_schedule_interpolation_and_range():
    s = load_operating_schedule()
    op = s.at(12.0)
    assert op.rpm == pytest.approx(12.1003) and op.pitch_deg == pytest.approx(3.4514)
    mid = s.at(11.5)
    assert mid.rpm == pytest.approx(0.5 * (11.8731 + 12.1003))
    assert mid.pitch_deg == pytest.approx(0.5 * 3.4514)
    assert op.rotor_speed == pytest.approx(12.1003 * math.pi / 30)
    for bad in (2.0, 30.0, -1.0):
        with pytest.raises(InputError, match="unknown operating point"):
            s.at(bad)


def test_malformed_schedule(tmp_path):
    p = tmp_path / "ops.csv"
    p.write_text("wind_speed_m_s,rotor_speed_rpm,pitch_deg\n3,1,0\n4,x,0\n")
    with pytest.raises(InputError, match=r"ops.csv, line 3: field rotor_speed_rpm"):
        load_operating_schedule(p)


def test_a_binary_schedule_is_refused_naming_its_header_without_raw_control_characters(tmp_path):
    path = tmp_path / "bin.csv"
    path.write_bytes(b"\x1b[2J\x00\x07garbage,\x9b\xff\n1,2,3\n")
    with pytest.raises(InputError) as info:
        load_operating_schedule(path)
    message = str(info.value)
    assert message.startswith("bin.csv, line 1: header must be wind_speed_m_s,rotor_speed_rpm,pitch_deg, got '")
    assert not any(ord(c) < 32 or 127 <= ord(c) < 160 for c in message)
