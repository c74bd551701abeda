"""Interface names of the engine's identifiers (one definition for the CLI and the documents)."""
from __future__ import annotations

__all__ = ["option_name"]


def option_name(name: str) -> str:
    """The CLI form of an identifier: ``blade_stiffness_factors_1`` -> ``blade-stiffness-factors-1``
    (a parameter's flag is ``--`` and this; a sweep or map axis is named so)."""
    return str(name).replace("_", "-").lower()
