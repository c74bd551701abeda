"""A lesson: one teaching scenario (settings to load, values it reproduces, what to notice).

A :class:`Lesson` is data only: the question it answers, the engine model and method it loads
(``model`` is the CLI model name, ``parameters`` the model's declared parameters in their declared
units), the view it opens and the mode it selects, and the values it reproduces
(:class:`Expected`). The computation of those values through the engine is
:mod:`engine.lessons.values`.

An expected value is either a *published* number (``value`` with its ``source``: paper and table)
or, where no published number exists, a *reference* the engine computes itself (``value`` None;
``reference`` says what it is: the Coleman analysis of the same rotor, its isotropic reference, a
closed-form result). ``relation`` states what must hold between the computed value ``c`` and the
reference ``r``:

- ``equal``: ``|c - r| <= tolerance`` (``tolerance_kind`` ``absolute``, in ``unit``) or
  ``|c - r| <= tolerance |r|`` (``relative``);
- ``at_least`` / ``at_most``: ``c >= r`` / ``c <= r`` (a threshold; ``tolerance`` is 0).
"""
from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass, field
from typing import Optional

from engine.core.validation import InputError

__all__ = ["Expected", "Lesson", "VIEWS", "RELATIONS", "PUBLISHED", "MODEL_REFERENCE"]

#: the views a lesson can open: id -> what it shows
VIEWS = {
    "modes": "modal analysis: mode table, harmonic spectrum, animation and Campbell diagram",
    "response": "frequency response to a harmonic input, peaks attributed to modes and side bands",
    "identification": "system identification from simulated free-decay records",
    "map": "stability map over two model parameters",
}

RELATIONS = ("equal", "at_least", "at_most")

#: kinds of reference
PUBLISHED = "published"
MODEL_REFERENCE = "model reference"


@dataclass(frozen=True)
class Expected:
    """One value a lesson reproduces.

    Attributes
    ----------
    key : str
        Identifier of the value within the lesson (the computation returns it under this key).
    name : str
        What the value is, in words ("1st tower fore-aft frequency").
    unit : str
        Unit of the value and of an absolute tolerance ("Hz", "-", "%").
    source : str
        Where the reference comes from: paper and table for a published value; for a model
        reference, what the engine computes it from.
    value : float, optional
        The published value; None when the reference is computed by the engine.
    tolerance : float
        Allowed difference (see the module docstring); 0 for a threshold.
    tolerance_kind : str
        ``absolute`` or ``relative``.
    relation : str
        ``equal``, ``at_least`` or ``at_most``.
    """

    key: str
    name: str
    unit: str
    source: str
    value: Optional[float] = None
    tolerance: float = 0.0
    tolerance_kind: str = "absolute"
    relation: str = "equal"

    def __post_init__(self):
        if self.relation not in RELATIONS:
            raise ValueError(f"expected value {self.key!r}: relation must be one of {RELATIONS}, got {self.relation!r}")
        if self.tolerance_kind not in ("absolute", "relative"):
            raise ValueError(f"expected value {self.key!r}: tolerance_kind must be absolute or relative")
        if not (math.isfinite(self.tolerance) and self.tolerance >= 0):
            raise ValueError(f"expected value {self.key!r}: tolerance must be finite and >= 0")

    @property
    def kind(self) -> str:
        """``published`` (a number from the literature) or ``model reference`` (computed)."""
        return PUBLISHED if self.value is not None else MODEL_REFERENCE

    def allowed(self, reference: float) -> float:
        """The allowed absolute difference from ``reference``."""
        return self.tolerance * abs(reference) if self.tolerance_kind == "relative" else self.tolerance

    def holds(self, computed: float, reference: float) -> bool:
        """Whether ``computed`` satisfies the relation to ``reference`` (False when either is not finite)."""
        if not (math.isfinite(computed) and math.isfinite(reference)):
            return False
        if self.relation == "at_least":
            return computed >= reference
        if self.relation == "at_most":
            return computed <= reference
        return abs(computed - reference) <= self.allowed(reference)

    def tolerance_text(self) -> str:
        """The tolerance in words: ``± 3 %``, ``± 0.002 Hz``, ``at least``, ``at most``."""
        if self.relation == "at_least":
            return "at least the reference"
        if self.relation == "at_most":
            return "at most the reference"
        if self.tolerance == 0:
            return "exactly"
        if self.tolerance_kind == "relative":
            return f"± {self.tolerance * 100:g} %"
        unit = "" if self.unit in ("", "-") else f" {self.unit}"
        return f"± {self.tolerance:g}{unit}"

    def to_dict(self) -> dict:
        return {"key": self.key, "name": self.name, "unit": self.unit, "kind": self.kind, "value": self.value,
                "source": self.source, "tolerance": self.tolerance, "tolerance_kind": self.tolerance_kind,
                "relation": self.relation, "tolerance_text": self.tolerance_text()}


@dataclass(frozen=True)
class Lesson:
    """One teaching scenario.

    Attributes
    ----------
    id : str
        Short identifier (URL and CLI value): ``isotropic-flapwise``.
    title : str
    question : str
        The question the lesson answers (two or three sentences).
    model : str
        Engine model name (``flapwise``, ``edgewise``, ``turbine``).
    parameters : dict
        Declared parameters of the model that differ from its defaults, in their declared units
        (``rotor_speed`` in rad/s for the flapwise model, ``rpm`` for the turbine); per-blade
        values as tuples.
    method : str
        Modal method (``coleman``, ``floquet``, ``implicit-floquet``, ``hill``).
    view : str
        The view the lesson opens (:data:`VIEWS`).
    selected_mode : str
        Label of the mode the lesson selects ("" for none).
    display : dict
        Display settings of the page (``spectrum_axis``, ``spectrum_coordinates``, ``max_harmonic``,
        ``sweep_axis``, ``sweep_min``, ``sweep_max``, ``sweep_points``).
    view_settings : dict
        Settings of the opened view (identification: cubic coefficients, window; map: axes and
        ranges; response: input, outputs, frequency range), in engine units.
    expected : tuple of Expected
        The values the lesson reproduces.
    notice : str
        What to notice.
    try_next : str
        What to try next.
    """

    id: str
    title: str
    question: str
    model: str
    parameters: dict
    method: str
    view: str
    expected: tuple
    notice: str
    try_next: str
    selected_mode: str = ""
    display: dict = field(default_factory=dict)
    view_settings: dict = field(default_factory=dict)

    def __post_init__(self):
        if self.view not in VIEWS:
            raise ValueError(f"lesson {self.id!r}: view must be one of {', '.join(VIEWS)}, got {self.view!r}")
        keys = [e.key for e in self.expected]
        if len(set(keys)) != len(keys) or not keys:
            raise ValueError(f"lesson {self.id!r}: expected values need distinct keys, got {keys}")

    def model_class(self) -> type:
        """The engine model class of :attr:`model`."""
        from engine.models import EdgewiseModel, FlapwiseModel
        from engine.models.turbine.model import TurbineModel
        classes = {"flapwise": FlapwiseModel, "edgewise": EdgewiseModel, "turbine": TurbineModel}
        if self.model not in classes:
            raise InputError(f"lesson {self.id!r}: unknown model {self.model!r}; choose one of {', '.join(classes)}")
        return classes[self.model]

    def engine_model(self, **changes):
        """The engine model the lesson loads (``changes`` override parameters)."""
        return self.model_class()(**{**self.parameters, **changes})

    def expected_value(self, key: str) -> Expected:
        for e in self.expected:
            if e.key == key:
                return e
        raise KeyError(key)

    def to_dict(self) -> dict:
        """JSON-ready description (the CLI ``lessons`` listing)."""
        return {"id": self.id, "title": self.title, "question": self.question, "model": self.model,
                "parameters": {k: list(v) if isinstance(v, tuple) else v for k, v in self.parameters.items()},
                "method": self.method, "view": self.view, "selected_mode": self.selected_mode,
                "display": dict(self.display), "view_settings": dict(self.view_settings),
                "expected": [e.to_dict() for e in self.expected], "notice": self.notice,
                "try_next": self.try_next}

    def replace(self, **changes) -> "Lesson":
        return dataclasses.replace(self, **changes)
