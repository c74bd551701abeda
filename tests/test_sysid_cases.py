"""Shared, cached simulations for the sysid tests (imported by tests/test_sysid_*.py; one
simulation per case and test session) and checks of the cache itself."""
from functools import lru_cache

import numpy as np

from engine.analysis import analyze
from engine.models import EdgewiseModel
from engine.sysid import simulate_edgewise


@lru_cache(maxsize=None)
def linear_edgewise():
    """The MODELS.md protocol (16 revolutions at 3P, then 16 revolutions of free decay), linear."""
    return simulate_edgewise(rtol=1e-10, atol=1e-12)


@lru_cache(maxsize=None)
def nonlinear_edgewise_decay(**params):
    """Free decay (12 revolutions) of the protocol with the given cubic coefficients."""
    return simulate_edgewise(EdgewiseModel(**params), decay_revolutions=12.0, rtol=1e-9, atol=1e-11).free_decay()


@lru_cache(maxsize=None)
def coleman_reference():
    return analyze(EdgewiseModel().system(1.0), method="coleman")


def test_with_noise_reuses_the_clean_simulation():
    sim = linear_edgewise()
    noisy = sim.with_noise(0.02, seed=5)
    assert noisy.noise == 0.02 and noisy.noise_free is sim.record
    assert np.array_equal(noisy.with_noise(0.0).record.values, sim.record.values)
    assert np.array_equal(noisy.record.values, sim.with_noise(0.02, seed=5).record.values)
    assert not np.array_equal(noisy.record.values, sim.record.values)
