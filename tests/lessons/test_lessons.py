"""The lessons catalogue (engine/lessons): every lesson loads an engine model, states its values
with sources and tolerances, and its computed values lie within those tolerances.

The computed values come from the engine (engine.lessons.values: the same model analyses, frequency
responses, identification studies and stability maps the page runs); the published numbers are the
ones the project's model tests already check (Jonkman et al. 2009 table 9-1, Gaertner et al. 2020
table 2.1). A few values are recomputed here by a separate route so the comparison can fail.
"""
import math

import numpy as np
import pytest

from engine.core.validation import InputError
from engine.lessons import LESSONS, VIEWS, Expected, check_lesson, lesson, lesson_ids
from engine.lessons.values import COMPUTATIONS, analyse
from engine.methods.registry import METHODS, analyze
from engine.models import FlapwiseModel

IDS = lesson_ids()


@pytest.fixture(scope="module")
def checks(lesson_checks):
    """Every lesson's comparison, computed once per test run (about 10 s on one core; tests/conftest.py)."""
    return lesson_checks


def test_catalogue_covers_the_scenarios_of_the_teaching_page():
    assert len(IDS) == len(set(IDS)) >= 9
    for required in ("isotropic-flapwise", "anisotropic-mode-shapes", "anisotropic-frequency-response",
                     "floquet-identification", "edgewise-identification", "edgewise-damping-trend",
                     "edgewise-stiffness-trend", "edgewise-softening-trend", "nrel5mw-standstill",
                     "nrel5mw-extreme-shear", "iced-blade", "stability-map", "iea15mw-campbell"):
        assert required in IDS
    assert set(COMPUTATIONS) == set(IDS)
    assert {x.view for x in LESSONS} == set(VIEWS)


@pytest.mark.parametrize("lesson_id", IDS)
def test_lesson_is_complete_and_its_model_builds(lesson_id):
    x = lesson(lesson_id)
    assert x.title and x.notice and x.try_next
    # the question: two or three sentences
    assert 2 <= x.question.count(". ") + x.question.count("? ") + 1 <= 4, x.question
    assert x.method in METHODS and x.view in VIEWS
    model = x.engine_model()
    assert model.NAME == x.model
    for e in x.expected:
        assert e.name and e.source and e.unit
        if e.kind == "published":
            assert e.relation == "equal" and e.tolerance > 0
            assert any(word in e.source for word in ("table", "issue")), e.source


def test_published_values_are_the_ones_the_project_checks():
    standstill = lesson("nrel5mw-standstill")
    assert {e.key: e.value for e in standstill.expected} == {"fa1": 0.324, "ss1": 0.312, "flap1": 0.6664,
                                                              "edge1": 1.0793, "flap2": 1.9337}
    assert all("table 9-1" in e.source for e in standstill.expected)
    iea = {e.key: e.value for e in lesson("iea15mw-campbell").expected if e.kind == "published"}
    assert iea == {"flap1_blade_report": 0.555, "flap1_blade_deck": 0.540}
    # lessons without a published value say what their reference is
    for lid in ("nrel5mw-extreme-shear", "iced-blade", "isotropic-flapwise", "stability-map"):
        x = lesson(lid)
        assert all(e.kind == "model reference" for e in x.expected if e.key.startswith(("zeta", "f_")))
    assert "No published value" in lesson("nrel5mw-extreme-shear").notice
    assert "No published" in lesson("iea15mw-campbell").notice


@pytest.mark.parametrize("lesson_id", IDS)
def test_computed_values_lie_within_the_stated_tolerance(checks, lesson_id):
    check = checks[lesson_id]
    x = lesson(lesson_id)
    assert [v.expected.key for v in check.values] == [e.key for e in x.expected]
    for v in check.values:
        e = v.expected
        assert math.isfinite(v.computed) and math.isfinite(v.reference), e.key
        assert v.difference == pytest.approx(v.computed - v.reference, abs=0)
        if e.value is not None:
            assert v.reference == e.value
        if e.relation == "equal":
            assert abs(v.computed - v.reference) <= e.allowed(v.reference), (e.key, v.computed, v.reference)
        elif e.relation == "at_least":
            assert v.computed >= v.reference, (e.key, v.computed, v.reference)
        else:
            assert v.computed <= v.reference, (e.key, v.computed, v.reference)
        assert v.passed
    assert check.passed


def test_standstill_values_by_a_separate_route(checks):
    """The NREL 5-MW standstill modes straight from the engine's analysis of the lesson's model."""
    from engine.models.turbine.model import TurbineModel
    res = analyze(TurbineModel(aero=False, rpm=0.0, pitch=0.0, gravity=False, tilt=False).system(), "coleman")
    f = np.sort(res.frequencies_hz)
    c = checks["nrel5mw-standstill"]
    # the two tower modes are the two lowest, the first flap family next
    np.testing.assert_allclose(sorted([c.value("fa1").computed, c.value("ss1").computed]), f[:2], rtol=1e-9)
    assert c.value("flap1").computed == pytest.approx(f[3], rel=1e-9)      # f[2]: drivetrain
    for key, published in (("fa1", 0.324), ("ss1", 0.312), ("flap1", 0.6664), ("edge1", 1.0793)):
        assert abs(c.value(key).computed / published - 1) < 0.03


def test_isotropic_lesson_against_the_closed_form_and_coleman(checks):
    """MODELS.md section 1 by hand: the symmetric flap mode at 1.4 rad/s; Coleman of the same model."""
    jb, gb, cb, om = 4e6, 8e7, 1e5, 1.4
    s = -cb / (2 * jb)
    f_hand = math.sqrt((gb + om ** 2 * jb) / jb - s ** 2) / (2 * math.pi)
    c = checks["isotropic-flapwise"]
    assert c.value("f_s_hand").reference == pytest.approx(f_hand, rel=1e-14)
    assert c.value("f_s").computed == pytest.approx(f_hand, rel=1e-9)
    col = {m.label: m.frequency_hz for m in analyze(FlapwiseModel(rotor_speed=1.4).system(1.4), "coleman").modes}
    assert c.value("f_bw").reference == pytest.approx(col["1st BW flap"], rel=1e-12)


def test_floquet_lesson_principal_frequency_is_shifted_by_the_rotor_speed(checks):
    c = checks["floquet-identification"]
    f_rot = 3.0 / (2 * math.pi)
    for key in ("bw", "fw"):
        fp, j, f = (c.value(f"{p}_{key}").computed for p in ("fp", "j", "f"))
        assert abs(fp) <= f_rot / 2 + 1e-12
        assert f == pytest.approx(fp + j * f_rot, rel=1e-12)
        assert j != 0          # the principal frequency alone would be wrong


def test_anisotropic_and_iced_rotors_have_side_bands_the_references_lack(checks):
    a = checks["anisotropic-mode-shapes"]
    assert a.value("side_band_fw").computed > 1e3 * a.value("side_band_iso").computed
    ice = checks["iced-blade"]
    assert ice.value("share_1p").computed > 1e6 * max(ice.value("share_1p_iso").computed, 1e-30)
    r = checks["anisotropic-frequency-response"]
    assert r.value("side_band_peaks").computed >= 2 and r.value("side_band_peaks_iso").computed == 0
    # about 0.41 Hz: the 1st FW flap frequency (about 0.86 Hz) minus 2P (0.446 Hz)
    assert r.value("peak_fw_2p").computed == pytest.approx(0.415, abs=3e-3)


def test_nonlinear_trends_point_the_right_way(checks):
    d = checks["edgewise-damping-trend"]
    assert d.value("zeta_first").computed > 1.1 * d.value("zeta_last").reference
    s = checks["edgewise-stiffness-trend"]
    assert s.value("f_first").computed > s.value("f_last").computed
    soft = checks["edgewise-softening-trend"]
    assert soft.value("f_first").computed < soft.value("f_last").computed
    # the Campbell diagram's tower track at 10 m/s is the operating point's 1st tower FA mode
    iea = checks["iea15mw-campbell"]
    assert iea.value("f_tower_fa_campbell").computed == pytest.approx(iea.value("f_tower_fa").reference, rel=1e-9)


def test_a_views_own_result_is_compared_as_computed():
    """A map and a frequency response computed as the page does (its own grid in rpm, its own
    frequency grid), handed to the comparison: the same values as the comparison computes alone;
    a result of the wrong kind is refused."""
    from engine.methods.frequency_response import frequency_grid
    from engine.sweep.stability_map import map_axis, stability_map
    from engine.sysid.model_response import model_frequency_response
    x = lesson("stability-map")
    model = x.engine_model()
    xa = map_axis(model, "rotor_speed", 1.0, 30.0, 6, unit="rpm")
    ya = map_axis(model, "blade_stiffness_factors_1", 0.9, 1.1, 5)
    own = check_lesson(x, stability_map(model, xa, ya, x.method))
    alone = check_lesson(x)
    for a, b in zip(own.values, alone.values):
        assert a.computed == pytest.approx(b.computed, rel=1e-9) and a.passed, a.expected.key
    r = lesson("anisotropic-frequency-response")
    v = r.view_settings
    res = model_frequency_response(r.engine_model(), [v["input"]], list(v["outputs"]),
                                   frequency_grid(v["f_min"], v["f_max"], v["n_points"]))
    own, alone = check_lesson(r, res), check_lesson(r)
    assert [a.computed for a in own.values] == pytest.approx([b.computed for b in alone.values], rel=1e-12)
    with pytest.raises(InputError, match="compares IdentificationStudy, got FrequencyResponse"):
        check_lesson(lesson("edgewise-identification"), res)
    with pytest.raises(InputError, match="compares no view result"):
        check_lesson(lesson("isotropic-flapwise"), res)


@pytest.mark.parametrize("lesson_id", [x.id for x in LESSONS if x.view == "modes" and x.selected_mode])
def test_selected_mode_exists_at_the_lesson_settings(lesson_id):
    x = lesson(lesson_id)
    labels = [m.label for m in analyse(x.engine_model(), x.method).modes]
    assert x.selected_mode in labels, labels


def test_a_wrong_value_fails_the_comparison():
    x = lesson("isotropic-flapwise")
    wrong = x.replace(expected=(Expected("f_bw", "1st BW flap", "Hz", "made up", 0.46, 0.01, "relative"),))
    c = check_lesson(wrong)
    assert not c.passed and c.value("f_bw").difference == pytest.approx(0.4475459885 - 0.46, abs=1e-9)
    e = Expected("k", "n", "-", "s", None, 0.0, "absolute", "at_least")
    assert e.holds(2.0, 1.0) and not e.holds(0.5, 1.0) and not e.holds(math.nan, 1.0)


def test_unknown_lesson_and_bad_declarations():
    with pytest.raises(InputError, match="unknown lesson 'nope'; choose one of isotropic-flapwise"):
        lesson("nope")
    with pytest.raises(ValueError, match="relation must be one of"):
        Expected("k", "n", "-", "s", relation="roughly")
    with pytest.raises(ValueError, match="view must be one of"):
        lesson("isotropic-flapwise").replace(view="poster")
