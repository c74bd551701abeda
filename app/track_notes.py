"""Notes shown with the Campbell and damping plots (text only, no panel, no physics).

A sweep along the operating schedule takes rotor speed and pitch from the schedule at each wind
speed, but the operating point uses the values the user set when a "from the schedule" toggle
is off: the marker then stands at the wind speed while its modes belong to another rotor speed
or pitch. :func:`manual_point_note` says so on the plot.
"""
from __future__ import annotations

import re
from typing import Optional

from .settings import ordered_controls

__all__ = ["manual_point_note"]


def manual_point_note(settings, parameter: str) -> str:
    """The note for a sweep along the schedule (``parameter == "wind_speed"``) when ``settings``
    (a model's :class:`app.settings.ModelSettings`, or None) set a scheduled value by hand; else ''."""
    if settings is None or parameter != "wind_speed":
        return ""
    manual = []
    for c in ordered_controls(type(settings)):
        if c.toggles and not getattr(settings, c.name):
            manual.append(_quantity(settings.param[c.toggles].label, getattr(settings, c.toggles)))
    if not manual:
        return ""
    return ("Lines: along the operating schedule. Dots at the marker: your operating point, with "
            + " and ".join(manual) + " set by hand (not the schedule's).")


def _quantity(label: str, value: Optional[float]) -> str:
    """``"rotor speed 10.5 rpm"`` from the label ``"Rotor speed (rpm)"`` and the value."""
    m = re.match(r"^(.*) \((.*)\)$", label)
    name, unit = (m.group(1), m.group(2)) if m else (label, "")
    name = name[:1].lower() + name[1:]
    if value is None:
        return name
    return f"{name} {value:.4g} {unit}".rstrip()
