"""The frequency-response job of the dashboard: picklable, runs in a worker process like the point
jobs (``job(should_stop, progress) -> ResponseOutcome``); the physics is the engine's
(:func:`engine.sysid.model_response.model_frequency_response`)."""
from __future__ import annotations

import time
from dataclasses import dataclass, field
from typing import Optional

from .outcomes import error_text

__all__ = ["ResponseJob", "ResponseOutcome", "DEFAULTS", "defaults_for"]

#: per engine model name: (input, output, f_min Hz, f_max Hz) of a first view
DEFAULTS = {
    "flapwise": ("tilt", "tilt", 0.2, 2.3),
    "edgewise": ("tower", "tower", 0.05, 1.0),
    "turbine": ("tower_top_fa", "tower_fa1", 0.05, 2.0),
}


def defaults_for(model) -> tuple:
    """(input, output, f_min, f_max) for an engine model (the first coordinate otherwise)."""
    name = getattr(model, "NAME", "")
    if name in DEFAULTS:
        return DEFAULTS[name]
    coords = [c.name for c in model.system().coordinates]
    return coords[0], coords[0], 0.05, 2.0


@dataclass(frozen=True)
class ResponseOutcome:
    """The engine's FrequencyResponse (or None) with the input and output names of the model and
    their words (``words``: name -> ``flap, blade 1``, engine.modal.labels.coordinate_words), the
    rotor speed in rpm, an error text and the seconds it took."""

    result: Optional[object] = None
    inputs: tuple = ()
    outputs: tuple = ()
    words: dict = field(default_factory=dict)
    error: str = ""
    seconds: float = 0.0


@dataclass(frozen=True)
class ResponseJob:
    """Frequency response of ``model`` for ``inputs`` (summed) to ``outputs`` at ``n_points``
    excitation frequencies from ``f_min`` to ``f_max`` Hz."""

    model: object
    inputs: tuple
    outputs: tuple
    f_min: float
    f_max: float
    n_points: int
    n_harmonics: Optional[int] = None

    def failed(self, message: str) -> ResponseOutcome:
        """The outcome shown when the worker process failed."""
        return ResponseOutcome(error=f"Computation failed: {message}")

    def __call__(self, should_stop=None, progress=None) -> ResponseOutcome:
        from engine.methods.frequency_response import frequency_grid
        from engine.modal.labels import coordinate_words
        from engine.sysid.model_response import input_choices, model_frequency_response, output_choices
        t0 = time.perf_counter()
        choices: tuple = ((), ())
        words: dict = {}
        try:
            system = self.model.system()
            choices = (tuple(input_choices(self.model, system)), tuple(output_choices(self.model, system)))
            words = coordinate_words(system)
            frequencies = frequency_grid(self.f_min, self.f_max, self.n_points)
            if progress:
                progress(0.1)
            result = model_frequency_response(self.model, list(self.inputs), list(self.outputs), frequencies,
                                              n_harmonics=self.n_harmonics)
        except Exception as exc:
            return ResponseOutcome(inputs=choices[0], outputs=choices[1], words=words, error=error_text(exc),
                                   seconds=time.perf_counter() - t0)
        return ResponseOutcome(result=result, inputs=choices[0], outputs=choices[1], words=words,
                               seconds=time.perf_counter() - t0)
