"""Measured-signal CSV reader (engine/sysid/signals_csv.py)."""
import numpy as np
import pytest

from engine.sysid import ColumnMapping, identify, read_signals_csv, write_signals_csv
from engine.core.validation import InputError
from sysid_cases import linear_edgewise

HEADER = "time,az,b1,b2,b3,tw\n"


def _write(tmp_path, rows, header=HEADER, name="s.csv"):
    p = tmp_path / name
    p.write_text(header + "".join(",".join(str(x) for x in r) + "\n" for r in rows))
    return p


def _rows(n=20, dt=0.1, omega=1.0):
    t = dt * np.arange(n)
    return [[ti, np.rad2deg(omega * ti) % 360, np.sin(ti), np.cos(ti), 0.5, 0.1 * ti] for ti in t]


def test_round_trip_of_a_simulated_record_identifies_the_same_modes(tmp_path):
    rec = linear_edgewise().free_decay(0.5)
    p = tmp_path / "edgewise.csv"
    write_signals_csv(p, rec)
    mapping = ColumnMapping(blades=("theta_1", "theta_2", "theta_3"), tower=("tower",), azimuth="azimuth")
    back = read_signals_csv(p, mapping)
    np.testing.assert_allclose(back.values, rec.values, rtol=0, atol=0)
    assert back.rotor_speed == pytest.approx(1.0, rel=1e-9)
    np.testing.assert_allclose(
        identify(back, "pfa-cpp", 8).frequencies_hz, identify(rec, "pfa-cpp", 8).frequencies_hz, rtol=1e-9)


def test_azimuth_in_degrees_unwrapped_and_constant_speed_alternatives(tmp_path):
    p = _write(tmp_path, _rows(omega=1.5))
    deg = read_signals_csv(p, ColumnMapping(blades=("b1", "b2", "b3"), tower=("tw",), azimuth="az",
                                            azimuth_unit="deg"))
    np.testing.assert_allclose(deg.psi, 1.5 * deg.time, atol=1e-9)
    assert deg.rotor_speed == pytest.approx(1.5)
    assert deg.names == ("b1", "b2", "b3", "tw") and deg.blade_names == ("b1", "b2", "b3")
    const = read_signals_csv(p, ColumnMapping(blades=("b1", "b2", "b3"), rotor_speed=1.5, initial_azimuth=0.2))
    np.testing.assert_allclose(const.psi, 0.2 + 1.5 * const.time)
    assert const.names == ("b1", "b2", "b3")


def test_rotor_speed_column_is_integrated(tmp_path):
    t = 0.1 * np.arange(30)
    rows = [[ti, 2.0 + 0.1 * ti, np.sin(ti), 0, 0] for ti in t]
    p = _write(tmp_path, rows, header="time,w,b1,b2,b3\n")
    rec = read_signals_csv(p, ColumnMapping(blades=("b1", "b2", "b3"), rotor_speed_column="w"))
    np.testing.assert_allclose(rec.psi, 2.0 * t + 0.05 * t ** 2, atol=1e-12)   # exact for linear speed


def test_missing_column_names_it_and_lists_the_available_ones(tmp_path):
    p = _write(tmp_path, _rows())
    with pytest.raises(InputError, match=r"column 'blade3' not found .*columns are time, az, b1, b2, b3, tw"):
        read_signals_csv(p, ColumnMapping(blades=("b1", "b2", "blade3"), rotor_speed=1.0))
    with pytest.raises(InputError, match="column 't' not found"):
        read_signals_csv(p, ColumnMapping(blades=("b1", "b2", "b3"), time="t", rotor_speed=1.0))


def test_non_uniform_sampling_is_rejected_with_the_row(tmp_path):
    rows = _rows()
    rows[7][0] += 0.03
    p = _write(tmp_path, rows)
    with pytest.raises(InputError, match="not uniformly sampled.*data row 8"):
        read_signals_csv(p, ColumnMapping(blades=("b1", "b2", "b3"), rotor_speed=1.0))


def test_rounded_times_are_accepted_and_regularised(tmp_path):
    rows = _rows(dt=1 / 64)
    for r in rows:
        r[0] = round(r[0], 7)
    rec = read_signals_csv(_write(tmp_path, rows), ColumnMapping(blades=("b1", "b2", "b3"), rotor_speed=1.0))
    np.testing.assert_allclose(np.diff(rec.time), 1 / 64, rtol=1e-5)


def test_nan_and_non_numeric_and_empty_cells_are_rejected(tmp_path):
    rows = _rows()
    rows[4][3] = "nan"
    p = _write(tmp_path, rows, name="nan.csv")
    with pytest.raises(InputError, match="column 'b2', data row 5: value 'nan' is not finite"):
        read_signals_csv(p, ColumnMapping(blades=("b1", "b2", "b3"), rotor_speed=1.0))
    rows = _rows(); rows[2][2] = "abc"
    with pytest.raises(InputError, match="column 'b1', data row 3: 'abc' is not a number"):
        read_signals_csv(_write(tmp_path, rows, name="abc.csv"),
                         ColumnMapping(blades=("b1", "b2", "b3"), rotor_speed=1.0))
    rows = _rows(); rows[2][5] = ""
    with pytest.raises(InputError, match="column 'tw' is empty in data row 3"):
        read_signals_csv(_write(tmp_path, rows, name="e.csv"),
                         ColumnMapping(blades=("b1", "b2", "b3"), tower=("tw",), rotor_speed=1.0))


def test_mapping_errors(tmp_path):
    with pytest.raises(InputError, match="exactly one of azimuth column, rotor speed column or rotor speed"):
        ColumnMapping(blades=("a", "b", "c"))
    with pytest.raises(InputError, match="one column per blade"):
        ColumnMapping(blades=("a", "b"), rotor_speed=1.0)
    with pytest.raises(InputError, match="mapped twice"):
        ColumnMapping(blades=("a", "b", "c"), tower=("a",), rotor_speed=1.0)
    with pytest.raises(InputError, match="cannot read CSV file"):
        read_signals_csv(tmp_path / "none.csv", ColumnMapping(blades=("a", "b", "c"), rotor_speed=1.0))
