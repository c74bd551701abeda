"""Mode labels in OpenFAST's vocabulary, from the coordinate names of
:mod:`engine.models.openfast_lin.states`.

The engine labels a mode by its dominant amplitude component (:func:`engine.modal.labels.label_modes`):
``flap1:BW`` (backward-whirling part of the blade-local coordinate ``flap1``), ``tower_fa1``
(an inertial coordinate), ... This module turns those components into the names turbine engineers
use: ``1st flap BW``, ``1st tower FA``, ``2nd tower SS``, ``drivetrain``; whirl ``S`` (symmetric,
collective), ``BW`` or ``FW`` from the whirl amplitudes. A second mode dominated by the same
component gets `` (2)``.
"""
from __future__ import annotations

import re

from engine.modal.labels import ordinal

__all__ = ["coordinate_label", "openfast_labeler", "standstill_labeler"]

_INERTIAL = {
    "drivetrain": "drivetrain", "gen_azimuth": "generator azimuth", "yaw": "nacelle yaw",
    "teeter": "teeter", "rotor_furl": "rotor furl", "tail_furl": "tail furl",
    "platform_surge": "platform surge", "platform_sway": "platform sway", "platform_heave": "platform heave",
    "platform_roll": "platform roll", "platform_pitch": "platform pitch", "platform_yaw": "platform yaw",
}
_NUMBERED = [(re.compile(r"^flap(\d+)$"), "flap"), (re.compile(r"^edge(\d+)$"), "edge"),
             (re.compile(r"^tower_fa(\d+)$"), "tower FA"), (re.compile(r"^tower_ss(\d+)$"), "tower SS")]


def coordinate_label(name: str) -> str:
    """``flap1`` -> ``1st flap``, ``tower_ss2`` -> ``2nd tower SS``, ``drivetrain`` -> ``drivetrain``;
    unknown names are returned with underscores as spaces."""
    for pat, word in _NUMBERED:
        m = pat.match(name)
        if m:
            return f"{ordinal(int(m.group(1)))} {word}"
    return _INERTIAL.get(name, name.replace("_", " "))


def openfast_labeler(component: str, count: int) -> str:
    """Label of a mode from its dominant component (``flap1:BW`` -> ``1st flap BW``)."""
    if ":" in component:
        local, whirl = component.split(":", 1)
        label = f"{coordinate_label(local)} {whirl}"
    else:
        label = coordinate_label(component) if component else "mode"
    return label if count == 1 else f"{label} ({count})"


def standstill_labeler(component: str, count: int) -> str:
    """At standstill backward and forward whirl are not defined (the two cyclic modes of a blade
    coordinate are degenerate combinations): ``flap1:BW`` and ``flap1:FW`` become ``1st flap cyclic``."""
    if component.endswith((":BW", ":FW")):
        component = component.rsplit(":", 1)[0] + ":cyclic"
    return openfast_labeler(component, count)
