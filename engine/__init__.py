"""Modal engine for the aeroelastic dynamics of rotating wind turbines.

Public API (imported on first use, so ``python -m engine`` starts fast)::

    from engine import analyze, campbell_sweep, FlapwiseModel
    result = analyze(FlapwiseModel().system(1.4), method="floquet")

- :func:`engine.analyze` (:mod:`engine.methods.registry`): Coleman, Floquet, implicit Floquet and
  Hill behind one entry;
- :func:`engine.campbell_sweep` and :func:`engine.model_campbell` (:mod:`engine.sweep.campbell`):
  tracked sweeps through one loop (:func:`engine.sweep.runner.sweep`: serial, process pool or Dask,
  bounded work in flight) of picklable points (:class:`engine.ModelPoint`);
- :func:`engine.stability_map` (:mod:`engine.sweep.stability_map`): tracked modes over a grid of
  two model parameters (:class:`engine.MapAxis`), on the same loop;
- results: ``result.spectrum(k)`` (harmonics with the whirl of every blade harmonic),
  ``mode.time_response(t, Omega)``, typed ``result.diagnostics``; a model's mode names are a
  :class:`engine.Labelling` (``analyze(..., labelling=model.labelling())``);
- :class:`engine.PeriodicSystem` (:mod:`engine.core.system`): the periodic system with tagged states;
- the models in :mod:`engine.models`.

Layers (enforced by import-linter, see pyproject.toml): ``core`` < ``modal`` < ``methods`` <
``sweep`` and ``io`` (independent of each other) < ``models`` < ``sysid`` < ``cli``. The engine
never imports GUI libraries.
"""
import importlib

_LAZY = {
    "analyze": "engine.methods.registry",
    "METHODS": "engine.methods.registry",
    "campbell_sweep": "engine.sweep.campbell",
    "model_campbell": "engine.sweep.campbell",
    "ModelPoint": "engine.sweep.points",
    "stability_map": "engine.sweep.stability_map",
    "MapAxis": "engine.sweep.stability_map",
    "Labelling": "engine.modal.labels",
    "PeriodicSystem": "engine.core.system",
    "Coordinate": "engine.core.system",
    "State": "engine.core.system",
    "second_order_system": "engine.core.system",
    "InputError": "engine.core.validation",
    "FlapwiseModel": "engine.models.flapwise",
    "EdgewiseModel": "engine.models.edgewise",
}

__all__ = sorted(_LAZY)


def __getattr__(name):
    if name in _LAZY:
        return getattr(importlib.import_module(_LAZY[name]), name)
    raise AttributeError(f"module 'engine' has no attribute {name!r}")
