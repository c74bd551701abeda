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
    assert [m.label for m in named.modes] == ["flap:BW #1", "flap:S #1", "flap:FW #1", "fast", "fast"]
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
