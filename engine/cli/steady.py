"""``python -m engine steady``: steady state of a model that has one (the aeroelastic turbine):
aerodynamic thrust (N), torque (N m) and power (W), blade-tip flapwise and edgewise deflections (m)."""
from __future__ import annotations

from engine.cli import options
from engine.core.validation import require

__all__ = ["run", "steady_json"]


def steady_json(model) -> dict:
    doc = {"model": model.NAME, "isotropic": bool(model.is_isotropic)}
    doc.update(model.steady().to_dict())
    return doc


def run(argv) -> dict:
    first = options.preparse(argv, lin=False)
    p = options.CliParser(prog="python -m engine steady", description="steady state of the aeroelastic turbine "
                                                                      "(thrust, torque, power, tip deflections)")
    options.add_source_selection(p, lin=False)
    p.add_argument("--json", action="store_true", help="print JSON (the only output format)")
    cls = None
    if first.model is not None:
        cls = options.model_class(first.model)
        require(callable(getattr(cls, "steady", None)), f"steady needs --model turbine, got {first.model!r}")
        extras = options.model_extras(first.model)
        if extras is not None:
            extras.add_options(p)
        options.add_model_options(p, cls)
    args = p.parse_args(argv)
    require(cls is not None, "steady needs --model turbine")
    return steady_json(options.model_from_args(args.model, args))
