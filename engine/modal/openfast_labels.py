"""Mode labels in OpenFAST's vocabulary, from the coordinate names of
:mod:`engine.models.openfast_lin.states`.

The engine labels a mode by its dominant amplitude component (:func:`engine.modal.labels.label_modes`):
``flap1:BW`` (backward-whirling part of the blade-local coordinate ``flap1``), ``tower_fa1``
(an inertial coordinate), ... This module turns those components into the names turbine engineers
use: ``1st flap BW``, ``1st tower FA``, ``2nd tower SS``, ``drivetrain``; whirl ``S`` (symmetric,
collective), ``BW`` or ``FW`` from the whirl amplitudes; at standstill (no whirl) ``1st flap
collective``, ``1st flap tilt``, ``1st flap yaw``, ``1st edge vertical``, ``1st edge horizontal``
(the standing cyclic patterns, :mod:`engine.modal.labels`). The coordinate carries the ordinal, so
the count of a second mode matched to the same component adds nothing here: the labelling names
such modes by the next component they are made of (``drivetrain with 1st edge collective``).
"""
from __future__ import annotations

from engine.modal.labels import coordinate_label

__all__ = ["coordinate_label", "openfast_labeler"]


def openfast_labeler(component: str, count: int = 1) -> str:
    """Label of a mode from its component (``flap1:BW`` -> ``1st flap BW``, ``edge1:vertical``
    -> ``1st edge vertical``); ``count`` is not shown (see the module docstring)."""
    if ":" in component:
        local, whirl = component.split(":", 1)
        return f"{coordinate_label(local)} {whirl}"
    return coordinate_label(component) if component else "mode"
