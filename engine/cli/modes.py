"""``python -m engine modes``: the modes at one operating point (CLI.md ``modes``, docs/cli.md)."""
from __future__ import annotations

import math

from engine.cli.analysis import parse, single_point

__all__ = ["run", "mode_json", "modes_json"]

_INFO_KEYS = ("n_steps", "n_integrations", "n_harmonics", "time_invariance_error")


def mode_json(mode) -> dict:
    """One entry of the ``modes`` list."""
    return {
        "label": mode.label,
        "frequency_hz": mode.frequency_hz,
        "natural_frequency_hz": abs(mode.eigenvalue) / (2 * math.pi),
        "principal_frequency_hz": mode.principal_frequency_hz,
        "harmonic_index": int(mode.harmonic_index),
        "sigma": mode.sigma,
        "damping_ratio": mode.damping_ratio,
        "log_decrement": mode.log_decrement,
        "amplitudes": dict(mode.amplitudes),
    }


def info_json(result) -> dict:
    """The method's diagnostics reported in ``info`` (those it has): a typed diagnostics object
    (``result.diagnostics``) or a mapping (``result.info``)."""
    diag = getattr(result, "diagnostics", None)
    if diag is None:
        diag = getattr(result, "info", None) or {}
    if isinstance(diag, dict):
        return {k: diag[k] for k in _INFO_KEYS if diag.get(k) is not None}
    return {k: getattr(diag, k) for k in _INFO_KEYS if getattr(diag, k, None) is not None}


def modes_json(result) -> dict:
    """The ``modes`` document of CLI.md for a ModalResult."""
    doc = {"model": result.model, "method": result.method, "rotor_speed": result.rotor_speed,
           "isotropic": bool(result.isotropic), "exact": bool(result.exact), "success": bool(result.success),
           "modes": [mode_json(m) for m in result.modes]}
    if result.message:
        doc["message"] = result.message
    info = info_json(result)
    if info:
        doc["info"] = info
    return doc


def run(argv) -> dict:
    args = parse("python -m engine modes", "modes at one operating point", argv)
    return modes_json(single_point(args))
