"""Labelling owned by the model (engine/modal/labels.py): analyze(..., labelling=...) names the
modes in the model's vocabulary; the periodic system carries no labelling configuration."""
import dataclasses

import numpy as np

from engine.core.system import PeriodicSystem
from engine.methods.registry import analyze
from engine.modal.labels import Labelling
from engine.models import FlapwiseModel
from engine.sweep.points import ModelPoint


def test_system_has_no_labelling_fields():
    names = {f.name for f in dataclasses.fields(PeriodicSystem)}
    assert not names & {"mode_labeler", "label_weights", "mode_classifier", "labelling"}


def test_labelling_given_to_analyze():
    system = FlapwiseModel().system(1.4)
    default = analyze(system, "coleman")
    assert [m.label for m in default.modes] == ["1st BW flap", "1st S flap", "1st FW flap", "1st yaw", "1st tilt"]
    own = Labelling(labeler=lambda comp, n: f"{comp} #{n}",
                    classifier=lambda m: "fast" if m.frequency_hz > 1.0 else None)
    named = analyze(system, "coleman", labelling=own)
    np.testing.assert_array_equal(named.eigenvalues, default.eigenvalues)
    # a fixed label shared by two modes names each by the component it is most made of
    assert [m.label for m in named.modes] == ["flap:BW #1", "flap:S #1", "flap:FW #1",
                                              "fast with nacelle yaw", "fast with tilt"]
    # weights change which component dominates: with a huge yaw inertia every mode with any yaw
    # motion is a yaw mode; the symmetric flap mode has none
    heavy = analyze(system, "coleman", labelling=Labelling(weights={"flap": 1.0, "tilt": 1.0, "yaw": 1e12}))
    assert [m.label for m in heavy.modes] == ["1st yaw", "1st S flap", "2nd yaw", "3rd yaw", "4th yaw"]


class _NamedFlapwise(FlapwiseModel):
    def labelling(self):
        return Labelling(labeler=lambda comp, n: f"{n}:{comp}")


def test_model_point_uses_the_models_labelling():
    res = ModelPoint(_NamedFlapwise(), "rotor_speed", "coleman")(1.4)
    assert res.modes[0].label == "1:flap:BW"


# ---------------------------------------------------------------------------------------------
# Standstill names and uniqueness (engine.modal.labels module docstring)

import pytest  # noqa: E402
import scipy.linalg  # noqa: E402

from engine.modal.labels import MIN_SHARE, component_label, label_modes, standstill_words  # noqa: E402
from engine.models import EdgewiseModel  # noqa: E402
from engine.models.turbine.model import TurbineModel  # noqa: E402


def _labels(result):
    return [m.label for m in result.modes]


def _assert_unique_and_plain(labels):
    assert len(set(labels)) == len(labels), labels
    for lab in labels:
        assert "(" not in lab and ":" not in lab and "BW/FW" not in lab, lab


def test_standstill_words_by_plane():
    assert standstill_words("flap") == standstill_words("flap2") == ("tilt", "yaw")
    assert standstill_words("edge1") == ("horizontal", "vertical")
    assert standstill_words("pitch") == ("cosine-cyclic", "sine-cyclic")
    assert component_label("flap1:BW") == "1st flap BW"
    assert component_label("edge1:vertical") == "1st edge vertical"
    assert component_label("tower_fa2") == "2nd tower FA" and component_label("yaw") == "nacelle yaw"


def test_flapwise_standstill_names_match_the_hand_tilt_and_yaw_problems():
    """At Omega = 0 the a_1 (cosine-cyclic) flap pattern couples only with tilt and the b_1 pattern
    only with yaw (test_identification's two 2x2 problems): each mode is named for its problem."""
    from tests.modal.test_identification import GB, GX, GZ, J0, JB, JX, JZ
    model = FlapwiseModel(c_b=0, c_x=0, c_z=0)
    res = analyze(model.system(0.0), "coleman")
    assert _labels(res) == ["1st flap yaw", "1st flap tilt", "1st flap collective", "1st yaw", "1st tilt"]
    mxx, mzz = JX + 1.5 * JB + J0, JZ + 1.5 * JB + J0
    w_tilt = np.sort(np.sqrt(scipy.linalg.eigvals(np.diag([GB, GX]), np.array([[JB, JB], [1.5 * JB, mxx]])).real))
    w_yaw = np.sort(np.sqrt(scipy.linalg.eigvals(np.diag([GB, GZ]), np.array([[JB, -JB], [-1.5 * JB, mzz]])).real))
    f = {m.label: m.frequency_hz for m in res.modes}
    np.testing.assert_allclose([f["1st flap tilt"], f["1st tilt"]], w_tilt / (2 * np.pi), rtol=1e-12)
    np.testing.assert_allclose([f["1st flap yaw"], f["1st yaw"]], w_yaw / (2 * np.pi), rtol=1e-12)
    np.testing.assert_allclose(f["1st flap collective"], np.sqrt(GB / JB) / (2 * np.pi), rtol=1e-12)
    # the shares the names were chosen from: a standing pattern has no whirl
    tilt = res.modes[1].label_shares
    assert set(tilt) == {"flap:collective", "flap:tilt", "flap:yaw", "tilt", "yaw"}
    assert tilt["flap:yaw"] < 1e-20 and tilt["yaw"] < 1e-20 and sum(tilt.values()) == pytest.approx(1.0)
    # rotating: the whirl names, unchanged
    assert _labels(analyze(model.system(1.4), "coleman")) == [
        "1st BW flap", "1st S flap", "1st FW flap", "1st yaw", "1st tilt"]
    # an anisotropic rotor at standstill keeps the names
    aniso = FlapwiseModel(blade_stiffness_factors=(1.1, 0.95, 0.95)).system(0.0)
    assert _labels(analyze(aniso, "coleman")) == _labels(res)


def test_edgewise_names_unique_at_every_speed():
    """The edgewise model is scaled by its rotor speed (no standstill); its four modes keep four names."""
    for om in (0.05, 0.5, 1.0, 3.0):
        labels = _labels(analyze(EdgewiseModel().system(om), "floquet"))
        assert labels == ["1st tower", "1st BW edge", "1st S edge", "1st FW edge"], om
    with pytest.raises(Exception, match="rotor_speed"):
        EdgewiseModel().system(0.0)


@pytest.fixture(scope="module")
def turbine_standstill():
    return TurbineModel(aero=False, rpm=0.0).modes("coleman")


def test_nrel5mw_standstill_names(turbine_standstill):
    """NREL 5-MW parked: the field's names (Jonkman et al. 2009, table 9-1: asymmetric flapwise yaw
    and pitch, asymmetric edgewise, collective flap), no whirl and no repeats."""
    labels = _labels(turbine_standstill)
    assert labels == ["1st tower SS", "1st tower FA", "drivetrain", "1st flap tilt", "1st flap yaw",
                      "1st flap collective", "1st edge vertical", "1st edge horizontal", "2nd flap tilt",
                      "2nd flap yaw", "2nd flap collective", "2nd tower FA", "2nd tower SS", "1st edge collective"]
    _assert_unique_and_plain(labels)
    f = {m.label: m.frequency_hz for m in turbine_standstill.modes}
    # Jonkman's full-system values: asymmetric flap 0.666-0.668, collective flap 0.699, asymmetric edge 1.079-1.090
    assert 0.64 < f["1st flap tilt"] < 0.70 and 0.64 < f["1st flap yaw"] < 0.70
    assert 0.68 < f["1st flap collective"] < 0.74
    assert 1.05 < f["1st edge vertical"] < 1.12 and 1.05 < f["1st edge horizontal"] < 1.12
    # the tilt pattern is the one that moves the tower fore-aft, the horizontal edge pattern side-side
    by = {m.label: m.label_shares for m in turbine_standstill.modes}
    assert by["1st flap tilt"]["tower_fa1"] > 10 * by["1st flap yaw"]["tower_fa1"]
    assert by["1st edge horizontal"]["tower_ss1"] > 10 * by["1st edge vertical"]["tower_ss1"]


def test_nrel5mw_rated_names_unique():
    import re
    """Rotating at rated: the whirl names; the two collective-edge/drivetrain modes and the two aero
    lag modes each get a distinct name (no "drivetrain (2)")."""
    labels = _labels(TurbineModel().modes())
    _assert_unique_and_plain(labels)
    assert labels.count("drivetrain") == 1 and "1st edge S" in labels
    for name in ("1st tower SS", "1st tower FA", "1st flap BW", "1st flap S", "1st flap FW", "1st edge BW",
                 "1st edge FW", "2nd flap BW", "2nd flap S", "2nd flap FW", "2nd tower FA"):
        assert name in labels
    # the aero lag modes: named by the blade section whose stall state each moves, and its whirl
    lag = [x for x in labels if x.startswith("aero lag")]
    assert lag and all(re.fullmatch(r"aero lag with stall separation, section \d+ (S|BW|FW)", x) for x in lag), lag


def test_assignment_separates_two_modes_of_one_coordinate():
    """Two modes whose largest share is the same coordinate: the one-to-one assignment names the
    second for the component it is made of next, as long as that share reaches MIN_SHARE."""
    from engine.modal.results import Mode

    def mode(amps):
        return Mode(eigenvalue=1j, principal_eigenvalue=1j, harmonic_index=0, harmonics=np.array([0]),
                    physical_spectrum=np.zeros((1, 1)), multiblade_spectrum=np.zeros((1, 1)), amplitudes=amps)

    a = mode({"drivetrain": 1.0, "edge:S": 0.3})
    b = mode({"drivetrain": 1.0, "edge:S": 0.8})
    assert [m.label for m in label_modes([a, b])] == ["1st drivetrain", "1st S edge"]
    # where no one-to-one choice reaches MIN_SHARE both keep their largest component, counted
    c = mode({"drivetrain": 1.0, "tilt": 0.01})
    weak = mode({"drivetrain": 1.0, "tilt": np.sqrt(MIN_SHARE / 2)})
    assert [m.label for m in label_modes([c, weak])] == ["1st drivetrain", "2nd drivetrain"]
    # a vocabulary without counts (OpenFAST's) tells them apart by the next component, then by frequency
    from engine.modal.openfast_labels import openfast_labeler
    assert [m.label for m in label_modes([c, weak], openfast_labeler)] == ["drivetrain with tilt", "drivetrain"]
    same = mode({"drivetrain": 1.0})
    assert [m.label for m in label_modes([same, same], openfast_labeler)] == [
        "drivetrain, lower", "drivetrain, upper"]


def test_openfast_standstill_files_named_as_standing_patterns():
    """OpenFAST's parked NREL 5-MW linearisation (no mass matrix: amplitude shares): tilt/yaw and
    vertical/horizontal instead of whirl, one name per mode."""
    from pathlib import Path

    from engine.models.openfast_lin import load_lin_set, mbc_average_modes
    data = Path(__file__).resolve().parents[2] / "engine" / "data" / "openfast-lin"
    res = mbc_average_modes(load_lin_set(data / "Standstill.1.lin"))
    labels = _labels(res)
    _assert_unique_and_plain(labels)
    assert labels[:2] == ["1st tower SS", "1st tower FA"]
    assert labels[3:8] == ["1st flap tilt", "1st flap yaw", "1st flap collective", "1st edge vertical",
                           "1st edge horizontal"]
    import re
    assert not any(re.search(r"\b(BW|FW|S)\b|cyclic", x) for x in labels), labels


def test_coordinate_words_of_the_turbine_states_and_inputs():
    from engine.modal.labels import coordinate_label, coordinate_words
    words = coordinate_words(TurbineModel().system())
    assert words["flap1_2"] == "1st flap, blade 2" and words["tower_fa1_dot"] == "1st tower FA rate"
    assert words["edge1:b1"] == "1st edge sine-cyclic" and words["f_s05_1"] == "stall separation, section 5, blade 1"
    assert words["f_s12:a0"] == "stall separation, section 12 collective"
    assert len(set(words.values())) == len(words)  # one name per state
    assert coordinate_label("tip_edge_3") == "tip edge force, blade 3"
    assert coordinate_label("tower_top_ss") == "tower-top force SS"
