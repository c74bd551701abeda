"""Mode labels: the dominant component of a mode and its ordinal, in the model's vocabulary.

How a model names its modes is a :class:`Labelling` the model provides (``model.labelling()``) and
:func:`engine.methods.registry.analyze` applies (``labelling=``); the periodic system itself holds
no labelling configuration. Without one, modes are named by their largest kinetic-energy share
(generalised masses from the system's M, when it has one) as ``1st BW flap``, ``2nd yaw``, ...
"""
from __future__ import annotations

from dataclasses import dataclass, replace
from typing import Callable, Optional

__all__ = ["Labelling", "label_modes", "default_label", "dominant_component", "ordinal"]


@dataclass(frozen=True)
class Labelling:
    """How a model labels its modes.

    labeler : callable, optional
        ``(component, count) -> label`` in the model's own vocabulary, e.g. ``("flap1:BW", 1) ->
        "1st flap BW"``; default :func:`default_label`.
    weights : dict, optional
        Generalised mass per local coordinate name (kg, kg m^2, ...): the dominant component is
        the one with the largest kinetic-energy share ``m |amplitude|^2`` (``B m`` for a blade
        component), independent of the coordinates' units. Default: the system's own
        (:meth:`engine.core.system.PeriodicSystem.kinetic_weights`, from M when it has one).
    classifier : callable, optional
        ``Mode -> label or None``: a fixed label for modes outside the usual vocabulary (e.g.
        ``"aero lag"`` for dynamic-stall state modes), left out of the others' ordinals.
    """

    labeler: Optional[Callable] = None
    weights: Optional[dict] = None
    classifier: Optional[Callable] = None

    def label(self, modes, system) -> list:
        """``modes`` (sorted by frequency) labelled for ``system`` (a PeriodicSystem)."""
        weights = self.weights if self.weights is not None else system.kinetic_weights()
        return label_modes(modes, self.labeler, weights, self.classifier, system.n_blades)


def ordinal(n: int) -> str:
    """1st, 2nd, 3rd, 4th, ..., 11th, 12th, 13th, ..., 21st, 22nd."""
    suffix = "th" if 11 <= n % 100 <= 13 else {1: "st", 2: "nd", 3: "rd"}.get(n % 10, "th")
    return f"{n}{suffix}"


def dominant_component(amplitudes: dict) -> str:
    """Key of the largest amplitude (``flap:BW``, ``tilt``...). Where backward and forward whirl
    are equal (a standing, non-whirling blade motion, e.g. at standstill) it is ``flap:BW/FW``."""
    if not amplitudes:
        return ""
    key = max(amplitudes, key=amplitudes.get)
    if key.endswith((":BW", ":FW")):
        q = key.rsplit(":", 1)[0]
        bw, fw = amplitudes.get(q + ":BW", 0.0), amplitudes.get(q + ":FW", 0.0)
        if abs(bw - fw) <= 1e-6 * max(bw, fw):
            return q + ":BW/FW"
    return key


def default_label(component: str, count: int) -> str:
    """``flap:BW`` -> ``1st BW flap``; ``tilt`` -> ``1st tilt``."""
    if ":" in component:
        q, whirl = component.split(":", 1)
        return f"{ordinal(count)} {whirl} {q}"
    return f"{ordinal(count)} {component}"


def label_modes(modes, labeler=None, weights=None, classifier=None, n_blades: int = 3) -> list:
    """Label modes (sorted by frequency) by their dominant component, counting repeats in order of
    frequency: the second mode dominated by yaw becomes "2nd yaw".

    ``labeler(component, count)`` may override the wording (a model's own vocabulary).
    ``weights`` (local name -> generalised mass) makes the dominant component the one with the
    largest kinetic-energy share ``m A^2`` (``B m A^2`` for a blade component), independent of the
    coordinates' units. ``classifier(mode)`` may return a fixed label for non-structural modes,
    which are then left out of the counts.
    """
    labeler = labeler or default_label
    counts = {}
    out = []
    for m in modes:
        fixed = classifier(m) if classifier is not None else None
        if fixed:
            out.append(replace(m, label=fixed))
            continue
        amps = m.amplitudes
        if weights:
            amps = {k: weights.get(k.split(":", 1)[0], 1.0) * (n_blades if ":" in k else 1.0) * v * v
                    for k, v in amps.items()}
        comp = dominant_component(amps)
        counts[comp] = counts.get(comp, 0) + 1
        out.append(replace(m, label=labeler(comp, counts[comp])))
    return out
