"""Participation factors: which modes belong to genuinely first-order (e.g. aerodynamic) states."""
import numpy as np
import pytest

from engine.methods.registry import analyze
from engine.core.system import Coordinate, PeriodicSystem, State


def oscillator_with_lag(scale=1.0):
    """m y'' + c y' + k y = g z, z' = -(z - y)/tau: a structural mode and a lag mode; ``scale``
    rescales the lag state (units must not matter)."""
    k, c, g, tau = 4.0, 0.1, 0.5, 0.2
    a = np.array([[0.0, 1.0, 0.0],
                  [-k, -c, g / scale],
                  [scale / tau, 0.0, -1.0 / tau]])
    states = (State(Coordinate("y", "y"), 0), State(Coordinate("y", "y"), 1), State(Coordinate("z", "z"), None))
    return PeriodicSystem("lag", states, 1.0, 1, lambda psi: np.broadcast_to(a, (psi.size, 3, 3)).copy())


@pytest.mark.parametrize("method", ["coleman", "floquet", "hill"])
@pytest.mark.parametrize("scale", [1.0, 1e4])
def test_first_order_share_small_for_the_structural_mode_and_unit_independent(method, scale):
    res = analyze(oscillator_with_lag(scale), method)
    assert len(res.modes) == 1  # the lag mode is real (non-oscillating); the oscillator remains
    share = res.modes[0].first_order_share
    ref = analyze(oscillator_with_lag(1.0), "coleman").modes[0].first_order_share
    assert 0 < share < 0.1
    assert share == pytest.approx(ref, rel=1e-6)


def test_systems_without_first_order_states_have_zero_share():
    from engine.models import FlapwiseModel
    res = analyze(FlapwiseModel().system(1.0), "floquet")
    assert all(m.first_order_share == 0.0 for m in res.modes)
