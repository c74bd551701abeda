"""Input validation helpers: one place that names the argument and states expected versus actual.

Every bad input raises :class:`InputError` (a ``ValueError``), whose message names the parameter
and the allowed range; the CLI turns it into a one-line error and exit code 2.
"""
from __future__ import annotations

import math
from typing import Iterable

__all__ = ["InputError", "require", "check_finite", "check_positive", "check_nonnegative",
           "check_range", "check_choice"]


class InputError(ValueError):
    """Invalid user input (a parameter outside its range, an unknown name, a malformed file)."""


def require(condition: bool, message: str) -> None:
    """Raise :class:`InputError` with ``message`` unless ``condition`` holds."""
    if not condition:
        raise InputError(message)


def check_finite(name: str, value) -> float:
    try:
        v = float(value)
    except (TypeError, ValueError):
        raise InputError(f"{name} must be a number, got {value!r}") from None
    if not math.isfinite(v):
        raise InputError(f"{name} must be a finite number, got {value!r}")
    return v


def check_positive(name: str, value, unit: str = "") -> float:
    v = check_finite(name, value)
    if v <= 0:
        raise InputError(f"{name} must be > 0{(' ' + unit) if unit else ''}, got {value!r}")
    return v


def check_nonnegative(name: str, value, unit: str = "") -> float:
    v = check_finite(name, value)
    if v < 0:
        raise InputError(f"{name} must be >= 0{(' ' + unit) if unit else ''}, got {value!r}")
    return v


def check_range(name: str, value, low: float, high: float, unit: str = "") -> float:
    v = check_finite(name, value)
    if not (low <= v <= high):
        u = f" {unit}" if unit else ""
        raise InputError(f"{name} must be in [{low:g}, {high:g}]{u}, got {value!r}")
    return v


def check_choice(name: str, value, choices: Iterable[str]) -> str:
    choices = list(choices)
    if value not in choices:
        raise InputError(f"unknown {name} {value!r}; choose one of {', '.join(map(str, choices))}")
    return value
