"""CLI-only options of ``--model turbine`` (its parameters are generated from the model).

- ``--operating-point WS``: the wind speed whose scheduled rpm and pitch are used (the same as
  ``--wind-speed WS`` with ``--rpm``/``--pitch`` left out, which also take the schedule's values);
- the operating point must be given (``--wind-speed`` or ``--operating-point``) unless it means
  nothing: structure only (``--no-aero``) at a given rotor speed, or when a sweep sets it;
- ``--turbine nrel5mw|iea15mw|path/to/Main.fst|path/to/deck.zip [--schedule ops.csv]`` (generated
  from the model's declarations) chooses the turbine; what the model leaves out of a deck (the support structure
  below the clamped tower base, ServoDyn's controller) is printed as ``note: ...`` lines on
  standard error;
- the analysis is the model's own (:meth:`TurbineModel.modes`: its own Magnus step count for the
  Floquet methods unless ``--n-steps`` is given).
"""
from __future__ import annotations

from engine.cli.options import note
from engine.core.validation import require

__all__ = ["add_options", "build_model"]


def add_options(p) -> None:
    p.add_argument("--operating-point", type=float, metavar="WS",
                   help="turbine: wind speed whose scheduled rpm and pitch are used, m/s")


def build_model(cls, args, values: dict, swept: str | None = None):
    """The turbine of the parsed options (module docstring); ``swept`` names the parameter a sweep
    sets (``wind_speed`` or ``rpm``). The turbine's notes go to standard error."""
    model = _build(cls, args, values, swept)
    for text in model.notes:
        note(text)
    return model


def _build(cls, args, values: dict, swept: str | None = None):
    op = getattr(args, "operating_point", None)
    if op is not None:
        require("rpm" not in values and "pitch" not in values,
                "--operating-point takes rpm and pitch from the schedule; do not give --rpm/--rotor-speed/--pitch")
        require(values.get("wind_speed", op) == op, "give either --wind-speed or --operating-point (or the same value)")
        require(swept != "wind_speed", "--wind-speeds sweeps the operating point; do not give --operating-point")
        values = {k: v for k, v in values.items() if k != "wind_speed"}
        return cls.operating_point(op, **values)
    if swept == "wind_speed":
        require("wind_speed" not in values, "--wind-speeds sweeps the wind speed; do not give --wind-speed")
    elif "wind_speed" not in values:
        structure_only = values.get("aero") is False
        require(structure_only and (swept == "rpm" or "rpm" in values),
                "--model turbine needs --wind-speed WS (m/s) or --operating-point WS "
                "(structure only, --no-aero with --rpm, needs neither)")
    return cls(**values)
