"""One entry point for every modal method: ``analyze(system, method=...)``.

``METHODS`` is the registry (name -> function ``(system, **options) -> ModalResult``), as in
scipy.integrate's ``solve_ivp(method=...)``.
"""
from __future__ import annotations

import inspect
from dataclasses import replace

from engine.methods.coleman import coleman_analysis
from engine.methods.floquet import floquet_analysis
from engine.methods.hill import hill_analysis
from engine.methods.implicit_floquet import implicit_floquet_analysis
from engine.modal.labels import Labelling
from engine.modal.results import ModalResult
from engine.core.system import PeriodicSystem
from engine.core.validation import InputError, check_choice

__all__ = ["analyze", "METHODS", "PERIODIC_METHODS"]

METHODS = {
    "coleman": coleman_analysis,
    "floquet": floquet_analysis,
    "implicit-floquet": implicit_floquet_analysis,
    "hill": hill_analysis,
}

#: methods that need a rotor period (Omega > 0)
PERIODIC_METHODS = {"floquet", "implicit-floquet"}


def analyze(system: PeriodicSystem, method: str = "floquet", labelling: Labelling | None = None,
            **options) -> ModalResult:
    """Modal analysis of ``system`` with the named method (see ``METHODS``); options are passed on.
    ``labelling`` (a model's :class:`~engine.modal.labels.Labelling`, e.g. ``model.labelling()``)
    names the modes in the model's vocabulary; default: the dominant kinetic-energy component."""
    check_choice("method", method, METHODS)
    fn = METHODS[method]
    accepted = [n for n in inspect.signature(fn).parameters if n != "system"]
    unknown = sorted(set(options) - set(accepted))
    if unknown:
        raise InputError(f"unknown option{'s' if len(unknown) > 1 else ''} {', '.join(map(repr, unknown))} for "
                         f"method {method!r}; it takes {', '.join(accepted)}")
    result = fn(system, **options)
    if labelling is None:
        return result
    return replace(result, modes=tuple(labelling.label(result.modes, system)))
