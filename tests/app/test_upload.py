"""Uploaded OpenFAST .lin files in the dashboard state, without a browser: parsing in memory,
grouping into operating points, OpenFAST's MBC average and Floquet equal the engine's, per-session
isolation, clear errors for bad files."""
from pathlib import Path

import numpy as np
import pytest

from app.jobs import compute_upload_sweep
from app.model_openfast import MAX_UPLOAD_FILE_BYTES, SINGLE_SET_NOTE, parse_uploads
from app.state import AppState
from engine.models.openfast_lin import lin_modes, load_lin_set
from engine.core.validation import InputError

LIN = Path(__file__).resolve().parents[2] / "engine" / "data" / "openfast-lin" / "ws00_ws03"
WS03 = [LIN / f"ws03.0.{k}.lin" for k in (1, 13, 34)]


def _files(paths):
    return [(p.name, p.read_bytes()) for p in paths]


@pytest.fixture(scope="module")
def session():
    s = AppState(model="flapwise", sweep_points=3, autorun=False)
    assert s.set_upload(_files(WS03)), s.upload_error
    return s


@pytest.mark.filterwarnings("ignore:azimuths.*too uneven")
def test_upload_shows_openfast_modes(session):
    s = session
    assert s.model == "openfast" and s.method == "mbc-average" and s.point_error == ""
    ref = lin_modes(load_lin_set([str(p) for p in WS03]), "mbc-average")
    np.testing.assert_allclose(s.result.frequencies_hz, ref.frequencies_hz, rtol=1e-12)
    assert [m.label for m in s.result.modes] == [m.label for m in ref.modes]
    assert "1st tower SS" in s.mode_labels
    assert s.details["files"] == "ws03.0.1.lin, ws03.0.13.lin, ws03.0.34.lin"
    # one operating point: no Campbell diagram, a note instead of an error
    assert s.sweep_note == SINGLE_SET_NOTE and s.sweep_error == "" and s.campbell is None
    s.method = "floquet"
    ref_f = lin_modes(load_lin_set([str(p) for p in WS03]), "floquet")
    np.testing.assert_allclose(s.result.frequencies_hz, ref_f.frequencies_hz, rtol=1e-9)
    assert any("too uneven" in v for k, v in s.details.items() if k.startswith("note"))  # 3 uneven azimuths
    s.method = "mbc-average"


def test_upload_is_per_session(session):
    other = AppState(model="openfast", autorun=False)
    other.request_point()
    other.request_sweep()
    assert other.upload is None and "no OpenFAST linearisation files uploaded" in other.point_error
    assert other.sweep_error == "" and other.campbell is None  # one message, not two
    assert session.result is not None and session.point_error == ""


def test_two_operating_points_give_a_campbell_diagram():
    up = parse_uploads(_files(WS03 + [LIN / "ws00.0.1.lin"]))
    assert up.names == ("ws00.0", "ws03.0") and up.parameter == "wind_speed"
    out = compute_upload_sweep(up, "mbc-average")
    assert out.error == "" and out.campbell.parameter == "wind_speed"
    np.testing.assert_allclose(out.campbell.values, [0.0, 3.0])
    s = AppState(autorun=False)
    s.set_upload(_files(WS03 + [LIN / "ws00.0.1.lin"]))
    assert s.campbell is not None and len(s.upload.point_titles()) == 2
    s.upload_point = 1
    assert s.point.wind_speed == pytest.approx(3.0) and s.position == pytest.approx(3.0)


def test_bad_files_are_refused_with_clear_messages():
    good = WS03[0].read_text()
    lines = good.splitlines()
    k = next(i for i, line in enumerate(lines) if line.startswith("A:")) + 2
    lines[k] = lines[k].replace(lines[k].split()[0], "abc", 1)
    with pytest.raises(InputError, match=r"bad\.1\.lin, line \d+: .*'abc' is not a number"):
        parse_uploads([("bad.1.lin", "\n".join(lines).encode())])
    with pytest.raises(InputError, match=r"cut\.1\.lin"):
        parse_uploads([("cut.1.lin", good[: len(good) // 2].encode())])
    with pytest.raises(InputError, match="not a text file"):
        parse_uploads([("bin.1.lin", b"\xff\xfe\x00binary")])
    with pytest.raises(InputError, match="upload limit"):
        parse_uploads([("big.1.lin", b" " * (MAX_UPLOAD_FILE_BYTES + 1))])
    with pytest.raises(InputError, match=r"not a \.lin file"):
        parse_uploads([("notes.txt", b"hello")])
    s = AppState(model="flapwise", autorun=False)
    assert not s.set_upload([("bad.1.lin", "\n".join(lines).encode())])
    assert "bad.1.lin, line" in s.upload_error and s.model == "flapwise" and s.upload is None
