"""Reference models (MODELS.md). Each model is a frozen dataclass of parameters whose
``system(rotor_speed)`` method builds a :class:`engine.core.system.PeriodicSystem`.

``MODELS`` maps the CLI model name to its class.
"""
from engine.models.flapwise import FlapwiseModel
from engine.models.edgewise import EdgewiseModel

MODELS = {"flapwise": FlapwiseModel, "edgewise": EdgewiseModel}

__all__ = ["FlapwiseModel", "EdgewiseModel", "MODELS"]
