"""Line labels placed without overlap (app.label_layout) and the plot data that uses it (app.plots):
gaps, bounds, least displacement, leaders, excitation-order labels, the schedule note."""
import numpy as np
import pytest

from app import plots
from app.label_layout import LABEL_GAP_PX, place_end_labels, spread
from app.track_notes import manual_point_note
from engine.sweep.campbell import CampbellResult


def test_spread_keeps_labels_that_fit():
    wanted = np.array([10.0, 50.0, 30.0])
    np.testing.assert_allclose(spread(wanted, 12.0, 0.0, 100.0), wanted)


def test_spread_moves_a_pile_apart_symmetrically():
    # three labels at one height: the middle one stays, the others move one gap away
    np.testing.assert_allclose(spread([40.0, 40.0, 40.0], 12.0, 0.0, 100.0), [28.0, 40.0, 52.0])
    # two labels 4 px apart move 4 px each, to 12 px apart around their mean
    np.testing.assert_allclose(spread([50.0, 54.0], 12.0, 0.0, 100.0), [46.0, 58.0])


def test_spread_keeps_order_and_bounds():
    rng = np.random.default_rng(3)
    wanted = rng.uniform(0, 40, 9)  # nine labels piled in the lower 40 px of a 200 px plot
    out = spread(wanted, 12.0, 6.0, 194.0)
    order = np.argsort(wanted, kind="stable")
    assert np.all(np.diff(out[order]) >= 12.0 - 1e-9)
    assert out.min() >= 6.0 - 1e-9 and out.max() <= 194.0 + 1e-9
    # least squares: no other feasible arrangement is closer (compare with shifting all by +-1 px)
    cost = np.sum((out - wanted) ** 2)
    for shift in (-1.0, 1.0):
        moved = np.clip(out + shift, 6.0, 194.0)
        if np.all(np.diff(moved[order]) >= 12.0 - 1e-9):
            assert np.sum((moved - wanted) ** 2) >= cost - 1e-9


def test_spread_shrinks_the_gap_when_labels_cannot_fit():
    out = spread(np.zeros(11), 12.0, 0.0, 50.0)
    np.testing.assert_allclose(np.sort(out), np.linspace(0.0, 50.0, 11))


def test_place_end_labels_in_pixels_with_leaders():
    # y range 0..2 on 200 px: 0.01 per px; labels at 1.00 and 1.02 (2 px apart) move apart to one
    # gap around their mean
    placed = place_end_labels([1.0, 1.02], (0.0, 2.0), 200.0)
    half = 0.01 * LABEL_GAP_PX / 2
    np.testing.assert_allclose(placed.y, [1.01 - half, 1.01 + half])
    assert placed.moved.tolist() == [True, True]
    # a label near the top stays half a gap (plus the kept band) inside the area
    top = place_end_labels([2.0], (0.0, 2.0), 200.0, top_margin_px=12.0)
    assert top.y[0] == pytest.approx(2.0 - 0.01 * (LABEL_GAP_PX / 2 + 12.0))


def _campbell(freqs, rpm):
    f = np.asarray(freqs, dtype=float)
    omega = 2 * np.pi * f
    eig = -0.02 * omega + 1j * omega
    speeds = np.asarray(rpm, dtype=float) * np.pi / 30
    return CampbellResult(method="floquet", model="test", parameter="rotor_speed", values=speeds,
                          rotor_speeds=speeds, labels=[f"mode {k}" for k in range(len(f))], eigenvalues=eig,
                          mac=np.ones(f.shape), mode_index=np.zeros(f.shape, dtype=int))


def _label_pixels(data, height_px):
    y0, y1 = data["y_range"]
    return (np.asarray(data["labels"]["y"]) - y0) / (y1 - y0) * height_px


def test_campbell_labels_of_close_modes_do_not_overlap():
    rpm = np.linspace(0, 12, 5)
    freqs = [[0.30, 0.30, 0.30, 0.30, 0.30], [0.31, 0.31, 0.31, 0.31, 0.305], [0.32] * 5, [1.5] * 5]
    cr = _campbell(freqs, rpm)
    loose = plots.campbell_data(cr, None, None)
    data = plots.campbell_data(cr, None, None, height_px=300)
    # without the pixel height the labels stay at the line ends (they overlap: under 12 px apart)
    assert np.min(np.diff(np.sort(_label_pixels(loose, 300)))) < LABEL_GAP_PX
    px = np.sort(_label_pixels(data, 300))
    assert np.min(np.diff(px)) >= LABEL_GAP_PX - 1e-6
    assert px.min() >= LABEL_GAP_PX / 2 - 1e-6 and px.max() <= 300 - LABEL_GAP_PX / 2 + 1e-6
    # every moved label has a leader from its line's end, in the line's colour
    texts = data["labels"]["text"]
    assert len(data["leaders"]["xs"]) >= 2
    for xs, ys, color in zip(data["leaders"]["xs"], data["leaders"]["ys"], data["leaders"]["color"]):
        k = data["labels"]["color"].index(color)
        assert ys[0] == pytest.approx(data["labels"]["y0"][k]) and ys[1] == pytest.approx(data["labels"]["y"][k])
        assert xs[0] == xs[1] == pytest.approx(12.0)
    # the excitation orders leaving through the right edge are placed with the modes, the others
    # (through the top) in their own band
    right = {t for t in texts if t.endswith("P")}
    top = set(data["ray_labels"]["text"])
    assert right | top == {"1P", "3P", "6P", "9P"} and not right & top
    assert all(y == pytest.approx(data["y_range"][1]) for y in data["ray_labels"]["y"])


def test_damping_labels_spread_and_upload_axis_title():
    rpm = np.linspace(0, 12, 4)
    cr = _campbell([[0.3] * 4, [0.3001] * 4, [0.3002] * 4], rpm)
    data = plots.damping_data(cr, None, None, height_px=230)
    assert np.min(np.diff(np.sort(_label_pixels(data, 230)))) >= LABEL_GAP_PX - 1e-6
    assert data["x_title"] == "rotor speed (rpm)"
    assert plots.damping_data(cr, None, None, uploaded=True)["x_title"] == \
        "rotor speed (rpm) of the uploaded operating points"
    assert plots.x_title(None, "wind_speed", uploaded=True) == "wind speed (m/s) of the uploaded operating points"
    assert plots.x_title(None, "wind_speed") == "wind speed (m/s) along the operating schedule"


def test_manual_point_note_names_the_values_set_by_hand():
    from app.state import AppState
    s = AppState(autorun=False)
    c = s.current
    assert manual_point_note(c, "wind_speed") == ""
    c.param.update(rpm_scheduled=False, rpm=10.5)
    note = manual_point_note(c, "wind_speed")
    assert "rotor speed 10.5 rpm" in note and "pitch" not in note
    assert manual_point_note(c, "rotor_speed") == ""  # a rotor-speed sweep uses the set values anyway
