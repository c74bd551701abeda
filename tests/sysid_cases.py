"""Shared, cached simulations for the sysid tests (imported by tests/sysid/, tests/cli/ and
tests/io/; one simulation per case and test session)."""
from functools import lru_cache

from engine.methods.registry import analyze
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
