"""Frequency response of a model by input names: the turbine's point forces are the generalised
forces of their virtual work, names are checked against the model's own coordinates."""
import numpy as np
import pytest

from engine.core.validation import InputError
from engine.methods.frequency_response import frequency_response
from engine.models import FlapwiseModel
from engine.models.turbine.model import TurbineModel
from engine.sysid.model_response import input_choices, model_frequency_response, response_inputs
from engine.sysid.turbine_excitation import force_input


@pytest.fixture(scope="module")
def turbine():
    return TurbineModel(aero=False, rpm=12.0, blade_stiffness_factors=(1.05, 1.0, 1.0))


def test_tower_top_force_equals_its_generalised_forces(turbine):
    """A unit fore-aft force on the tower top does virtual work on the tower coordinates only, with a
    constant generalised force Q = J^T F: its response equals that of the generalised forces Q."""
    system = turbine.system()
    q = force_input(turbine, {"tower_top_fa": 1.0}, system).generalised_force(np.linspace(0, 2 * np.pi, 7))
    assert np.ptp(q, axis=0).max() < 1e-9 * np.abs(q).max()
    names = [c.name for c in system.coordinates]
    forces = {n: float(q[0, i]) for i, n in enumerate(names) if abs(q[0, i]) > 1e-12 * np.abs(q).max()}
    assert set(forces) <= {"tower_fa1", "tower_fa2", "tower_ss1", "tower_ss2"} and "tower_fa1" in forces
    f = np.linspace(0.1, 1.0, 31)
    point = model_frequency_response(turbine, ["tower_top_fa"], ["tower_fa1", "flap1_1"], f, n_harmonics=3)
    general = frequency_response(system, forces, ["tower_fa1", "flap1_1"], f, n_harmonics=3, modes=())
    for a, b in zip(point.outputs, general.outputs):
        np.testing.assert_allclose(a.coefficients, b.coefficients, rtol=1e-9, atol=1e-12 * np.abs(b.coefficients).max())


def test_choices_and_unknown_names(turbine):
    choices = input_choices(turbine)
    assert choices[:2] == ["tip_flap_1", "tip_edge_1"] and "tower_top_ss" in choices and "flap1_1" in choices
    with pytest.raises(InputError, match=r"unknown input coordinate 'hub'; choose one of tip_flap_1, .*tower_fa1"):
        response_inputs(turbine, turbine.system(), ["hub"])
    flap = FlapwiseModel()
    assert input_choices(flap) == ["theta_1", "theta_2", "theta_3", "tilt", "yaw"]
    assert response_inputs(flap, flap.system(), ["tilt", "tilt", "yaw"]) == {"tilt": 2.0, "yaw": 1.0}


def test_labels_come_from_the_models_own_analysis():
    res = model_frequency_response(FlapwiseModel(blade_stiffness_factors=(1.1, 0.95, 0.95)), ["tilt"], ["tilt"],
                                   np.linspace(0.2, 2.3, 2101))
    assert res.method == "floquet" and res.isotropic is False
    assert "0.415 Hz = 1st FW flap - 2P" in [p.text for p in res.peaks]


def test_bad_frequencies_are_refused_before_the_system_is_built():
    import pytest
    from engine.core.validation import InputError
    from engine.sysid.model_response import model_frequency_response

    class Expensive:
        def system(self):
            raise AssertionError("built the system before checking the frequencies")

    with pytest.raises(InputError, match=r"frequencies must be finite and in \[0, 10000\] Hz"):
        model_frequency_response(Expensive(), ["tilt"], ["tilt"], [-1.0, 2.0])
