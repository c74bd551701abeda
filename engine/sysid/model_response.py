"""Frequency response of a model at its operating point: named inputs (generalised forces, the
turbine's point forces), the model's own modal analysis for the peak labels.

The input names are the model system's position coordinates (a unit generalised force, N or N m,
:func:`engine.methods.frequency_response.frequency_response`) and, for the turbine, its unit point
forces in N (``tower_top_fa``, ``tower_top_ss``, ``tip_flap_j``, ``tip_edge_j``:
:mod:`engine.sysid.turbine_excitation`). The CLI command ``response`` and the dashboard's frequency
response view both call :func:`model_frequency_response`.
"""
from __future__ import annotations

from typing import Optional, Sequence

from engine.core.validation import require
from engine.methods.forced_response import check_harmonics, hill_expansion
from engine.methods.frequency_response import (FrequencyResponse, check_frequencies, check_inputs, check_outputs,
                                               frequency_response, input_names, output_names)

__all__ = ["input_choices", "output_choices", "response_inputs", "model_frequency_response", "model_modes"]


def _point_forces(model, system) -> tuple:
    if getattr(model, "NAME", "") != "turbine":
        return ()
    from engine.sysid.turbine_excitation import force_keys
    return force_keys(system.n_blades)


def input_choices(model, system=None) -> list:
    """Every accepted input name: the point forces (turbine) first, then the position coordinates."""
    system = system if system is not None else model.system()
    return list(_point_forces(model, system)) + input_names(system)


def output_choices(model, system=None) -> list:
    """Every accepted output name: the states, then the multi-blade coordinates."""
    return output_names(system if system is not None else model.system())


def response_inputs(model, system, names: Sequence[str]) -> dict:
    """Input name -> amplitude (unit generalised force; a name given twice counts twice) or input
    vector (a unit point force); unknown names raise InputError listing the valid ones."""
    coords = input_names(system)
    points = _point_forces(model, system)
    inputs: dict = {}
    for name in check_inputs(names, list(points) + coords):
        if name in coords:
            inputs[name] = inputs.get(name, 0.0) + 1.0
        else:
            require(name not in inputs, f"input {name} given twice")
            from engine.sysid.turbine_excitation import force_input
            inputs[name] = force_input(model, {name: 1.0}, system)
    return inputs


def model_modes(model, method: str = "floquet", **options):
    """The model's modal analysis with its labels (its own ``modes`` when it has one)."""
    own = getattr(model, "modes", None)
    if callable(own):
        return own(method, **options)
    from engine.methods.registry import analyze
    labelling = model.labelling() if callable(getattr(model, "labelling", None)) else None
    return analyze(model.system(), method=method, labelling=labelling, **options)


def model_frequency_response(model, inputs: Sequence[str], outputs: Sequence[str], frequencies_hz,
                             n_harmonics: Optional[int] = None, method: str = "floquet",
                             **method_options) -> FrequencyResponse:
    """Frequency response of ``model`` (module docstring): names and bounds are checked before the
    expansion is diagonalised, the expansion before the modal analysis (``method``, its
    ``method_options``) that labels the peaks runs."""
    check_frequencies(frequencies_hz)
    check_harmonics(n_harmonics)
    system = model.system()
    resolved = response_inputs(model, system, list(inputs))
    outputs = check_outputs(system, outputs)
    expansion = hill_expansion(system, n_harmonics)
    modes = model_modes(model, method, **method_options)
    return frequency_response(system, resolved, outputs, frequencies_hz, modes=modes, expansion=expansion)
