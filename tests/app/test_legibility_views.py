"""Legibility of the dashboard without a browser: labels spread on the served figures, the
schedule note on the Campbell, the upload's own axis title and the file box agreeing with the
analysis, the spectrum legend outside the data, sliders without value bubbles."""
from pathlib import Path

import numpy as np
import panel as pn
import pytest

from app.label_layout import LABEL_GAP_PX
from app.state import AppState
from app.text import plain
from app.views import Dashboard

LIN = Path(__file__).resolve().parents[2] / "engine" / "data" / "openfast-lin" / "ws00_ws03"


def _pixels(fig, source):
    y0, y1 = fig.fig.y_range.start, fig.fig.y_range.end
    return (np.asarray(source.data["y"], dtype=float) - y0) / (y1 - y0) * fig.frame_height


@pytest.fixture(scope="module")
def flapwise():
    s = AppState(model="flapwise", sweep_points=4, settings={"rotor_speed_rpm": 12.0})
    return s, Dashboard(s)


def test_figure_labels_are_spread_in_pixels(flapwise):
    s, d = flapwise
    for fig in (d.campbell_fig, d.damping_fig):
        assert fig.fig.frame_height == fig.frame_height
        px = np.sort(_pixels(fig, fig.sources["labels"]))
        assert px.size >= 3
        assert np.all(np.diff(px) >= LABEL_GAP_PX - 1e-6)
    # the flapwise model's BW/FW pair starts at one frequency: its labels sit apart, with leaders
    assert d.campbell_fig.sources["labels"].data["text"].count("1P") == 1


def test_sliders_have_no_value_bubbles(flapwise):
    s, d = flapwise
    sliders = [w for w in d.model_controls["flapwise"].widgets.values() if isinstance(w, pn.widgets.FloatSlider)]
    assert sliders and not any(w.tooltips for w in sliders)


def test_spectrum_legend_below_the_plot_area(flapwise):
    s, d = flapwise
    amp = d.spectrum_figs.amp
    assert d.spectrum_figs.legend in amp.below and not any(m in amp.center for m in amp.legend)
    assert d.spectrum_figs.legend.ncols >= 2


def test_hand_set_rotor_speed_noted_on_the_schedule_campbell():
    s = AppState(autorun=False)
    s.runner.submit = lambda *a, **k: None  # the layout only
    d = Dashboard(s)
    assert d.campbell_fig.note.text == "" and not d.campbell_fig.note.visible
    s.current.param.update(rpm_scheduled=False, rpm=9.0)
    d._refresh_tracks()
    assert "rotor speed 9 rpm set by hand" in d.campbell_fig.note.text and d.campbell_fig.note.visible
    assert d.damping_fig.note.text == d.campbell_fig.note.text
    s.current.rpm_scheduled = True
    d._refresh_tracks()
    assert not d.campbell_fig.note.visible


def test_upload_axis_title_and_a_rejected_upload_keeps_the_box_and_note_in_agreement():
    s = AppState(model="flapwise", sweep_points=3, autorun=False)
    d = Dashboard(s)
    files = [(p.name, p.read_bytes()) for p in sorted(LIN.glob("*.lin"))]
    assert s.set_upload(files), s.upload_error
    d._flush()
    d._refresh_tracks()
    assert d.campbell_fig.fig.xaxis.axis_label == "wind speed (m/s) of the uploaded operating points"
    assert d.upload_files.visible
    assert plain("ws00.0: 0 m/s") in d.upload_files.object and plain("ws03.0: 3 m/s") in d.upload_files.object
    before = d.upload_files.object
    cleared = []
    d.file_input.clear = lambda: cleared.append(True)
    d.file_input.param.update(filename=["broken.1.lin"], value=[b"not a linearisation\n"])
    assert cleared == [True]  # the rejected file leaves the box
    d._flush()
    assert d.upload_alert.visible and "broken" in d.upload_alert.object
    assert "still shows the files uploaded before" in d.upload_alert.object
    assert d.upload_files.object == before


def test_isotropic_reference_key_above_the_plot_area():
    s = AppState(model="flapwise", sweep_points=4, settings={"rotor_speed_rpm": 12.0, "blade_stiffness_factors_1": 1.1})
    d = Dashboard(s)
    fig = d.campbell_fig
    assert fig.key in fig.fig.above and fig.key not in fig.fig.center
    assert s.campbell_reference is not None and fig.key.text == fig.KEY and "isotropic reference" in fig.KEY
    # an isotropic rotor has no reference: the key's line stays (a blank), so the layout stays
    s.current.blade_stiffness_factors_1 = 1.0
    d._flush()
    assert s.campbell_reference is None and fig.key.text == fig.NO_KEY and fig.key.visible
