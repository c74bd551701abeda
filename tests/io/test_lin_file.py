"""OpenFAST .lin parser and linearisation sets: sample files, formats, and bad input."""
from pathlib import Path

import numpy as np
import pytest

from engine.io.lin_file import parse_lin_text, read_lin_file
from engine.models.openfast_lin.lin_set import lin_set_from_files, load_lin_set
from engine.core.validation import InputError

DATA = Path(__file__).resolve().parents[2] / "engine" / "data" / "openfast-lin"
MAIN = [DATA / "5MW_Land_Lin_Rotating" / f"Main.{i}.lin" for i in (1, 12, 24)]
WS03 = [DATA / "ws00_ws03" / f"ws03.0.{i}.lin" for i in (1, 13, 34)]


def test_rotating_set_header_and_states():
    f = read_lin_file(MAIN[1])
    assert (f.n_states, f.n_inputs, f.n_outputs) == (20, 0, 0)
    assert f.rotor_speed == pytest.approx(0.9425)
    assert f.azimuth == pytest.approx(1.9224)
    assert f.wind_speed == pytest.approx(8.0)
    assert f.has_derivative_order
    assert f.A.shape == (20, 20) and f.B is None
    assert f.states.rotating[:3] == (False, True, True)
    assert f.states.derivative_order == (2,) * 20
    assert f.A[0, 10] == 1.0 and f.A[11, 11] == -4.625 and f.A[11, 0] == -1.828
    assert "generator DOF" in f.states.descriptions[0]


def test_set_layout_blades_and_orders():
    s = load_lin_set(MAIN)
    lay = s.layout
    assert (lay.n_dof2, lay.n_dof1, lay.n_blades) == (10, 0, 3)
    np.testing.assert_array_equal(lay.triplets2, [[1, 2, 3], [4, 5, 6], [7, 8, 9]])
    names = lay.state_names
    assert names[:4] == ["gen_azimuth", "flap1_b1", "flap1_b2", "flap1_b3"]
    assert names[10:12] == ["gen_azimuth_dot", "flap1_b1_dot"]
    st = lay.states[2]
    assert (st.coordinate.local, st.coordinate.blade, st.order) == ("flap1", 2, 0)
    assert lay.states[0].coordinate.blade is None
    assert {s.order for s in lay.states[10:]} == {1}
    # kinematic rows of ElastoDyn: d q / dt = q-dot
    np.testing.assert_array_equal(s.state_matrices[:, :10, :], np.broadcast_to(
        np.hstack([np.zeros((10, 10)), np.eye(10)]), (3, 10, 20)))
    np.testing.assert_allclose(s.azimuths, [0.0092, 1.9224, 4.0147])


def test_three_azimuth_set_sorted_and_consistent():
    s = load_lin_set(list(reversed(WS03)))
    np.testing.assert_allclose(s.azimuths, [0.0067, 2.0948, 5.7600])
    assert s.paths[0].endswith("ws03.0.1.lin")
    assert s.rotor_speed == pytest.approx(0.7301) and s.wind_speed == pytest.approx(3.0)
    assert s.layout.n_dof2 == 15 and s.layout.n_blades == 3
    assert s.layout.state_names[:6] == ["tower_fa1", "tower_ss1", "tower_fa2", "tower_ss2", "yaw", "drivetrain"]
    # toolbox convention: rotor speed = header + drivetrain-twist rate
    speeds = s.toolbox_rotor_speeds()
    om, omd = speeds.omega, speeds.omega_dot
    assert om[0] == pytest.approx(0.7301 + 1.555673634357E-006, abs=1e-12)
    assert omd[0] == pytest.approx(1.177954400191E-004)


def test_directory_gives_all_lin_files():
    s = load_lin_set(DATA / "5MW_Land_Lin_Rotating")
    assert s.n_files == 3


def test_current_and_old_format_agree():
    new, old = read_lin_file(DATA / "Standstill.1.lin"), read_lin_file(DATA / "Standstill_old.1.lin")
    assert new.has_derivative_order and not old.has_derivative_order
    assert np.isnan(old.wind_speed)
    assert (new.B.shape, new.C.shape, new.D.shape) == ((28, 6), (108, 28), (108, 6))
    assert (old.C.shape, old.D.shape) == ((91, 28), (91, 6))
    assert new.inputs.descriptions[0] == "ED Blade 1 pitch command, rad"
    assert new.inputs.rotating[:4] == (True, True, True, False)
    assert old.states.derivative_order == (None,) * 28
    ln, lo = lin_set_from_files([new]).layout, lin_set_from_files([old]).layout
    assert ln.state_names == lo.state_names  # orders inferred from descriptions in the old format
    np.testing.assert_array_equal(ln.order, lo.order)
    # the two files come from different versions of the NM80 model: same kinematic rows only
    np.testing.assert_array_equal(old.A[:14], new.A[:14])


@pytest.mark.parametrize("name", ["Standstill.1.lin", "Standstill_ForID_ED.1.lin", "Standstill_old.1.lin",
                                  "ws00_ws03/ws00.0.1.lin"])
def test_standstill_files_parse(name):
    s = load_lin_set(DATA / name)
    assert s.n_files == 1 and s.layout.n_blades == 3 and not s.warnings
    assert s.rotor_speed < 1e-3


def _text(path):
    return Path(path).read_text()


def _write(tmp_path, text, name="bad.lin"):
    p = tmp_path / name
    p.write_text(text)
    return p


def test_truncated_file(tmp_path):
    lines = _text(MAIN[0]).splitlines()
    cut = lines[: lines.index("A: 20 x 20") + 8]
    with pytest.raises(InputError, match=r"bad\.lin: file ends after line \d+ while reading row 8 of 20 of matrix A"):
        read_lin_file(_write(tmp_path, "\n".join(cut)))
    with pytest.raises(InputError, match=r"no state matrix 'A: 20 x 20'"):
        read_lin_file(_write(tmp_path, "\n".join(lines[:lines.index("A: 20 x 20") - 1])))


def test_wrong_sizes(tmp_path):
    text = _text(MAIN[0])
    lines = text.splitlines()
    i = lines.index("A: 20 x 20")
    short = lines.copy()
    short[i + 3] = " ".join(short[i + 3].split()[:-1])
    with pytest.raises(InputError, match=rf"bad\.lin, line {i + 4}: row 3 of matrix A has 19 values, expected 20"):
        read_lin_file(_write(tmp_path, "\n".join(short)))
    with pytest.raises(InputError, match=r"line 42: 'Order of continuous states:' has only 20 rows, but the "
                                         r"header says 21"):
        read_lin_file(_write(tmp_path, text.replace("Number of continuous states:        20",
                                                    "Number of continuous states:        21")))
    with pytest.raises(InputError, match=r"matrix A is 20 x 19, but the header .* requires 20 x 20"):
        narrow = lines[:i] + ["A: 20 x 19"] + [" ".join(r.split()[:-1]) for r in lines[i + 1:i + 21]]
        read_lin_file(_write(tmp_path, "\n".join(narrow)))


def test_text_in_numbers(tmp_path):
    lines = _text(MAIN[0]).splitlines()
    i = lines.index("A: 20 x 20")
    bad = lines.copy()
    toks = bad[i + 12].split()
    toks[4] = "1.0X-03"
    bad[i + 12] = "  ".join(toks)
    with pytest.raises(InputError, match=rf"line {i + 13}: matrix A, row 12, column 5: '1.0X-03' is not a number"):
        read_lin_file(_write(tmp_path, "\n".join(bad)))
    nan = lines.copy()
    nan[i + 1] = nan[i + 1].replace("0.000E+00", "NaN", 1)
    with pytest.raises(InputError, match=r"non-finite value 'NaN'"):
        read_lin_file(_write(tmp_path, "\n".join(nan)))
    hdr = _text(MAIN[0]).replace("Rotor Speed:                         0.9425", "Rotor Speed:  fast")
    with pytest.raises(InputError, match=r"line 9: 'Rotor Speed' must be a number, got 'fast'"):
        read_lin_file(_write(tmp_path, hdr))


def test_fortran_overflow_and_exponent(tmp_path):
    lines = _text(MAIN[0]).splitlines()
    i = lines.index("A: 20 x 20")
    star = lines.copy()
    toks = star[i + 12].split()
    toks[0], toks[1] = "**********", "1.5+100"
    star[i + 12] = "  ".join(toks)
    p = _write(tmp_path, "\n".join(star))
    with pytest.raises(InputError, match=r"matrix A, row 12, column 1: Fortran overflow field"):
        read_lin_file(p)
    f = read_lin_file(p, overflow_value=0.0)
    assert f.A[11, 0] == 0.0 and f.A[11, 1] == 1.5e100


def test_not_a_lin_file(tmp_path):
    with pytest.raises(InputError, match="not an OpenFAST linearisation file"):
        read_lin_file(_write(tmp_path, "hello\nworld\n"))
    p = tmp_path / "bin.lin"
    p.write_bytes(b"\xff\xfe\x00\x01" * 10)
    with pytest.raises(InputError, match="not a text file"):
        read_lin_file(p)
    with pytest.raises(InputError, match="cannot read linearisation file"):
        read_lin_file(tmp_path / "missing.lin")
    with pytest.raises(InputError, match="row 3 of 'Order of continuous states:' has index 4"):
        text = _text(MAIN[0]).replace("\n          3    3.361E+00", "\n          4    3.361E+00", 1)
        parse_lin_text(text, "x.lin")


def test_sets_that_disagree_are_refused(tmp_path):
    other_speed = _write(tmp_path, _text(MAIN[1]).replace("0.9425 rad/s", "1.0000 rad/s", 1), "speed.lin")
    with pytest.raises(InputError, match=r"speed\.lin has rotor speed 1 rad/s but .*Main\.1\.lin has 0\.9425"):
        load_lin_set([MAIN[0], other_speed])
    renamed = _text(MAIN[1]).replace("flapwise bending-mode DOF of blade 2", "flapwise X of blade 2", 1)
    other_states = _write(tmp_path, renamed, "states.lin")
    with pytest.raises(InputError, match=r"differ in their state descriptions \(state 3"):
        load_lin_set([MAIN[0], other_states])
    with pytest.raises(InputError, match="have 20 continuous states|has 30 continuous states"):
        load_lin_set([MAIN[0], WS03[0]])
    with pytest.raises(InputError, match="have the same azimuth"):
        load_lin_set([MAIN[0], MAIN[0]])
    with pytest.raises(InputError, match="no .lin files"):
        load_lin_set([])
