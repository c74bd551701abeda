"""Propagator building blocks: batched exponential, Magnus exactness for constant A, step rule."""
import numpy as np
import pytest
import scipy.linalg

from engine.models import FlapwiseModel
from engine.core.propagator import Propagator, batched_expm, step_count
from engine.core.system import Coordinate, PeriodicSystem, State
from engine.core.validation import InputError


@pytest.mark.parametrize("scale", [1e-3, 0.05, 1.0, 5.0])
def test_batched_expm_matches_scipy(scale):
    rng = np.random.default_rng(0)
    x = rng.standard_normal((7, 6, 6)) * scale
    ref = np.array([scipy.linalg.expm(m) for m in x])
    assert np.max(np.abs(batched_expm(x) - ref)) / np.max(np.abs(ref)) < 1e-12


def _constant_system(a, omega=2.0):
    n = a.shape[0]
    states = tuple(State(Coordinate(f"x{i}", f"x{i}"), None) for i in range(n))
    return PeriodicSystem("constant", states, omega, 1, lambda psi: np.broadcast_to(a, (psi.size, n, n)).copy())


def test_magnus_is_exact_for_constant_matrix():
    a = np.array([[0.0, 1.0], [-4.0, -0.1]])
    system = _constant_system(a)
    _, mono = Propagator(system, 8).fundamental_solution()
    assert np.max(np.abs(mono - scipy.linalg.expm(a * system.period))) < 1e-12


def test_step_count_grows_as_rotor_slows_and_is_power_of_two():
    counts = [step_count(FlapwiseModel().system(om)) for om in (3.0, 1.4, 0.3, 0.05)]
    assert counts == sorted(counts)
    assert all(c & (c - 1) == 0 for c in counts)


def test_propagator_rejects_bad_step_count_and_zero_speed():
    with pytest.raises(InputError, match="power of two"):
        Propagator(FlapwiseModel().system(1.0), 100)
    with pytest.raises(InputError, match="rotor_speed must be > 0"):
        step_count(FlapwiseModel().system(0.0))


@pytest.mark.parametrize("n_blades", [2, 3, 4, 5])
def test_closed_form_multiblade_inverse(n_blades):
    from engine.core.coleman import multiblade_inverse, multiblade_matrix
    psi = np.array([0.0, 0.3, 2.1])
    prod = multiblade_inverse(psi, n_blades) @ multiblade_matrix(psi, n_blades)
    assert np.max(np.abs(prod - np.eye(n_blades))) < 1e-14
