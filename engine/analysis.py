"""One entry point for every modal method: ``analyze(system, method=...)``.

``METHODS`` is the registry (name -> function ``(system, **options) -> ModalResult``), as in
scipy.integrate's ``solve_ivp(method=...)``.
"""
from __future__ import annotations

from .methods.coleman_method import coleman_analysis
from .methods.floquet_method import floquet_analysis
from .methods.hill_method import hill_analysis
from .methods.implicit_floquet_method import implicit_floquet_analysis
from .modal import ModalResult
from .system import PeriodicSystem
from .validation import check_choice

__all__ = ["analyze", "METHODS", "PERIODIC_METHODS"]

METHODS = {
    "coleman": coleman_analysis,
    "floquet": floquet_analysis,
    "implicit-floquet": implicit_floquet_analysis,
    "hill": hill_analysis,
}

#: methods that need a rotor period (Omega > 0)
PERIODIC_METHODS = {"floquet", "implicit-floquet"}


def analyze(system: PeriodicSystem, method: str = "floquet", **options) -> ModalResult:
    """Modal analysis of ``system`` with the named method (see ``METHODS``); options are passed on."""
    check_choice("method", method, METHODS)
    return METHODS[method](system, **options)
