"""Picklable point functions of a sweep (:func:`engine.sweep.runner.sweep`): one operating point's
modal analysis, post-processed in the worker (labels come with the result; the spectra are cut to
``|j| <= max_harmonic`` so little is sent back from a worker process).
"""
from __future__ import annotations

from dataclasses import dataclass, field
from typing import Callable, Optional

from engine.methods.registry import analyze
from engine.modal.results import ModalResult

__all__ = ["ModelPoint", "SystemPoint"]


@dataclass(frozen=True)
class ModelPoint:
    """``value -> ModalResult`` of ``model.at(axis, value)`` (a model of :mod:`engine.models`:
    rotor speed in rad/s for ``axis="rotor_speed"``, else the parameter's unit).

    The model's own analysis is used when it has one (``model.modes(method, **options)``, e.g. the
    turbine's Floquet step count and labels), else ``analyze(model.system(), method, **options)``
    with the model's ``labelling()`` when it has one. With
    ``max_harmonic`` the result keeps only ``|j| <= max_harmonic`` (:meth:`ModalResult.compact`).
    """

    model: object
    axis: str
    method: str = "floquet"
    options: dict = field(default_factory=dict)
    max_harmonic: Optional[int] = None

    def model_at(self, value):
        """The model at sweep value ``value`` (raises the model's InputError when out of range)."""
        return self.model.at(self.axis, value)

    def __call__(self, value) -> ModalResult:
        m = self.model_at(value)
        own = getattr(m, "modes", None)
        if callable(own):
            result = own(self.method, **self.options)
        else:
            labelling = m.labelling() if callable(getattr(m, "labelling", None)) else None
            result = analyze(m.system(), method=self.method, labelling=labelling, **self.options)
        return result if self.max_harmonic is None else result.compact(self.max_harmonic)


@dataclass(frozen=True)
class SystemPoint:
    """``value -> ModalResult`` of ``analyze(factory(value), method, **options)`` for a picklable
    ``factory`` (e.g. a model's bound ``system`` method: value = rotor speed in rad/s)."""

    factory: Callable
    method: str = "floquet"
    options: dict = field(default_factory=dict)
    max_harmonic: Optional[int] = None

    def __call__(self, value) -> ModalResult:
        result = analyze(self.factory(value), method=self.method, **self.options)
        return result if self.max_harmonic is None else result.compact(self.max_harmonic)
