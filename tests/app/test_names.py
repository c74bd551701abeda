"""What the page says about modes: names, table texts, units and the animation's loop note are
words, never the engine's internal coordinate names (``flap1:a0``), "(2)" or "(-)"."""
import re

import numpy as np
import pytest

from app import plots, tables
from app.animation import loop_note, loop_revolutions, mode_frames
from app.models import MODELS
from app.text import with_unit
from engine.methods.registry import analyze
from engine.models import FlapwiseModel
from engine.models.turbine.model import TurbineModel

INTERNAL = re.compile(r"[a-z]+\d?:[A-Za-z0-9]|_|\(\d+\)|\(-\)")


@pytest.fixture(scope="module")
def parked():
    model = TurbineModel(aero=False, rpm=0.0)
    return model, model.modes("coleman")


def test_mode_table_at_standstill_names_and_components_in_words(parked):
    _, res = parked
    df = tables.mode_table(res)
    names = df["mode"].tolist()
    assert len(set(names)) == len(names)
    assert names[3:8] == ["1st flap tilt", "1st flap yaw", "1st flap collective", "1st edge vertical",
                          "1st edge horizontal"]
    for text in df["dominant components"]:
        assert not INTERNAL.search(text), text
        assert text.endswith("%")
    # the shares the tilt mode was named from, largest first, in words
    tilt = df.loc[df["mode"] == "1st flap tilt", "dominant components"].iloc[0]
    assert tilt.startswith("1st flap tilt 91 %") and "1st tower FA 6 %" in tilt


def test_whirl_table_has_no_blank_rows_and_words_for_columns():
    res = analyze(FlapwiseModel().system(3.0), "floquet")
    system = FlapwiseModel().system(3.0)
    for k in range(len(res.modes)):
        wt = tables.whirl_table(res, system, k, 6)
        sp = res.spectrum(k, 6)
        letters = wt[[c for c in wt.columns if c.endswith(" whirl")]]
        assert (letters != "").any(axis=1).all()  # every row says something
        # the rows left out are exactly the harmonics without any letter
        expected = [int(j) for r, j in enumerate(sp.harmonics) if any(v[r] for v in sp.whirl.values())]
        assert wt["j"].tolist() == expected and 0 < len(expected) < len(sp.harmonics)
        assert list(wt.columns) == ["j", "response frequency (Hz)", "flap whirl"]


def test_whirl_table_at_standstill_says_why_it_is_empty(parked):
    model, res = parked
    wt = tables.whirl_table(res, model.system(), 3, 6)
    assert list(wt.columns) == ["note"] and "standstill" in wt["note"].iloc[0]
    assert "tilt and yaw" in wt["note"].iloc[0]


def test_spectrum_coordinates_in_words(parked):
    _, res = parked
    for frame, expected in (("multi-blade", "1st flap cosine-cyclic"), ("physical", "1st flap, blade 2")):
        rows = plots.spectrum_data(res, 3, frame, "harmonic j", 2)["rows"]
        assert expected in rows["coordinate"]
        assert not any(INTERNAL.search(c) for c in rows["coordinate"]), rows["coordinate"]


def test_units_and_loop_note_in_plain_words():
    assert with_unit("Sweep from", "rpm") == "Sweep from (rpm)"
    assert with_unit("Sweep from", "-") == with_unit("Sweep from", "") == "Sweep from"
    assert plots.damping_title("log decrement") == "log decrement"
    # the loop: 0.32 Hz mode, 0.2 Hz rotor: 3 revolutions hold 5 cycles of 1/3 Hz (4.2 % faster)
    loop = loop_revolutions(2 * np.pi * 0.32, 2 * np.pi * 0.2)
    note = loop_note(0.32, loop.frequency / (2 * np.pi), loop.revolutions)
    assert note.startswith("The animation runs the mode at 0.333 Hz instead of 0.320 Hz (4.2 % faster) so that "
                           "3 rotor revolutions hold a whole number of its cycles")
    assert loop_note(0.4, 0.4, 1) == ""


def test_animation_title_and_note():
    from app.state import AppState
    s = AppState(model="flapwise")
    fr = mode_frames(s.result, 0, s.point.system, MODELS["flapwise"].geometry, n_frames=12)
    m = s.result.modes[0]
    assert fr.title == f"{m.label}: {m.frequency_hz:.3f} Hz" and "loop:" not in fr.title
    w = loop_revolutions(m.eigenvalue.imag, s.result.rotor_speed)
    if abs(w.frequency / m.eigenvalue.imag - 1) > 1e-9:
        assert fr.note.startswith(f"The animation runs the mode at {w.frequency / (2 * np.pi):.3f} Hz")


def test_frequency_response_choices_in_words():
    """The input and output choices show words; their values stay the engine's names."""
    from app.response_view import ResponseView
    from app.state import AppState
    view = ResponseView(AppState(model="flapwise", autorun=False))
    s = view.state
    assert s.param.input.names["flap, blade 1"] == "theta_1"
    assert s.param.output_coordinates.names["flap cosine-cyclic"] == "flap:a1"
    assert "theta_1" in s.param.input.objects  # values unchanged
    labels = list(view.input_select.options) + list(view.output_select.options)
    assert labels and not any(INTERNAL.search(x) for x in labels), labels
    # the plot's hover and the peak table name the outputs the same way
    assert set(view.table.value["output"]) == {"tilt"} and set(view.figure.peaks.data["output"]) == {"tilt"}
    s.output_coordinates = ["theta_1", "flap:a1"]
    s.request()
    assert set(view.table.value["output"]) <= {"flap, blade 1", "flap cosine-cyclic"}
    assert set(view.figure.curves[1].data["output"]) == {"flap cosine-cyclic"}
