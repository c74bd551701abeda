"""``python -m engine map``: a stability map, tracked modes over a grid of two model parameters.

``--x AXIS=START:STOP:COUNT --y AXIS=START:STOP:COUNT``; an axis is named like the model's option
without the dashes: ``rotor-speed`` (rad/s), every number parameter (``wind-speed``,
``shear-exponent``, ``ice-mass``, ``yaw-error``, ``rpm``, ``pitch`` ...) in its unit, and one blade's
entry of a per-blade parameter (``blade-stiffness-factors-1``, ``pitch-offsets-2``: the other
blades keep the values of ``--blade-stiffness-factors`` or the defaults). Every other option fixes
the model; a turbine wind-speed axis follows the operating schedule (rpm and pitch from the
schedule unless given), as ``campbell --wind-speeds`` does. ``--workers N`` / ``--dask-scheduler
ADDRESS`` run the points in parallel (:func:`engine.sweep.stability_map.stability_map`).

Output: ``x`` and ``y`` (``name``, ``parameter``, ``unit``, ``values``), ``shape`` ``[ny, nx]``;
every grid below is a list of ``ny`` rows of ``nx`` values (``grid[iy][ix]``): ``rotor_speeds``
(rad/s), ``operating`` (the values the model resolves itself at each point, e.g. the turbine's
scheduled ``rpm`` and ``pitch``), ``modes`` (per tracked mode: ``label``, ``frequency_hz``,
``sigma``, ``damping_ratio``; null where the track has no mode) and ``least_damped`` (``mode``:
index into ``modes``, ``label``, ``damping_ratio``, ``frequency_hz``).
"""
from __future__ import annotations

from engine.cli import options
from engine.cli.analysis import check_method, model_name, parse
from engine.core.validation import InputError, require
from engine.models.parameters import ROTOR_SPEED

__all__ = ["run", "map_json", "axis_choices"]


def axis_choices(cls) -> dict:
    """CLI axis name -> :class:`~engine.models.parameters.SweepAxis` of model class ``cls``."""
    return {ax.option: ax for ax in cls.map_axes()}


def _options(p, name):
    g = p.add_argument_group("map axes")
    names = ", ".join(axis_choices(options.model_class(name))) if name else "see --model NAME --help"
    g.add_argument("--x", metavar="AXIS=START:STOP:COUNT", help=f"horizontal axis; AXIS one of {names}")
    g.add_argument("--y", metavar="AXIS=START:STOP:COUNT", help="vertical axis (as --x)")
    p.add_argument("--workers", type=int, default=0, help="parallel worker processes")
    p.add_argument("--dask-scheduler", help="address of a Dask scheduler (e.g. tcp://host:8786) to run the map on")


def _split(text, flag: str, cls) -> tuple:
    """``(axis name, RANGE)`` of ``--x``/``--y`` ``AXIS=START:STOP:COUNT``."""
    require(text is not None, f"give the map axes with --x AXIS=START:STOP:COUNT and --y AXIS=START:STOP:COUNT "
                              f"(AXIS one of {', '.join(axis_choices(cls))})")
    axis, sep, rng = str(text).partition("=")
    require(sep == "=", f"{flag} must be AXIS=START:STOP:COUNT, got {text!r}")
    try:
        return cls.map_axis(axis).name, rng
    except InputError as exc:
        raise InputError(f"{flag}: {exc}") from None


def _axis(cls, name: str, rng: str, flag: str):
    """The engine's :class:`~engine.sweep.stability_map.MapAxis` of ``--x``/``--y`` (its checks)."""
    from engine.sweep.stability_map import map_axis
    return map_axis(cls, name, *options.range_parts(rng, f"{flag} {cls.map_axis(name).option}"))


def _check_not_given(cls, args, params: list) -> None:
    """The options of the parameters the map sets must not be given (per-blade ones may: they
    set the other blades)."""
    from engine.models.parameters import parameters_of
    for p in parameters_of(cls):
        if p.name not in params or p.kind == "per_blade":
            continue
        if p.role == ROTOR_SPEED:
            require(all(getattr(args, d, None) is None for d in options.ROTOR_SPEED_DESTS),
                    "the map sets the rotor speed; do not give --rotor-speed/--rpm")
        else:
            require(getattr(args, p.name, None) is None,
                    f"the map sets {p.name.replace('_', ' ')}; do not give {p.flag}")


def run(argv) -> dict:
    args = parse("python -m engine map", "stability map: tracked modes over a grid of two parameters", argv, _options)
    require(args.source != "lin", "map needs --model NAME (a grid of .lin sets is not supported)")
    name = model_name(args)
    check_method(args)
    opts = options.analysis_options(args)
    cls = options.model_class(name)
    (x_name, x_rng), (y_name, y_rng) = _split(args.x, "--x", cls), _split(args.y, "--y", cls)
    from engine.sweep.stability_map import check_axes, stability_map
    x_ax, y_ax = check_axes(cls, x_name, y_name)
    x, y = _axis(cls, x_name, x_rng, "--x"), _axis(cls, y_name, y_rng, "--y")
    _check_not_given(cls, args, [x_ax.parameter, y_ax.parameter])
    swept = "wind_speed" if "wind_speed" in (x_ax.parameter, y_ax.parameter) else x_ax.parameter
    template = options.model_from_args(name, args, swept=swept)
    from engine.sweep.stability_map import map_plan
    plan = map_plan(template, x, y, args.method, opts)  # grid bounded, every point validated, rotor turning
    ny, nx = plan.shape
    models = [[plan.model_at(i, j) for i in range(nx)] for j in range(ny)]
    with options.Executor(args.workers, args.dask_scheduler) as executor:
        result = stability_map(template, x, y, args.method, executor=executor, **opts)
    return map_json(result, _operating(cls, models))


def _operating(cls, models) -> dict:
    """Values the model resolves itself at every point (optional parameters: ``operating_<name>``)."""
    from engine.models.parameters import parameters_of
    out = {}
    for p in parameters_of(cls):
        if p.kind == "optional_float" and hasattr(models[0][0], "operating_" + p.name):
            out[p.name] = {"unit": p.unit, "values": [[float(getattr(m, "operating_" + p.name)) for m in row]
                                                      for row in models]}
    return out


def _axis_json(ax) -> dict:
    return {"name": ax.option, "parameter": ax.name, "unit": ax.unit, "values": ax.values}


def map_json(result, operating: dict | None = None) -> dict:
    """The ``map`` document (module docstring) of a :class:`~engine.sweep.stability_map.StabilityMap`."""
    least = result.least_damped
    return {"model": result.model, "method": result.method, "x": _axis_json(result.x), "y": _axis_json(result.y),
            "shape": list(result.shape), "rotor_speeds": result.rotor_speeds, "operating": operating or {},
            "modes": [{"label": lab, "frequency_hz": result.frequency_hz[t], "sigma": result.sigma[t],
                       "damping_ratio": result.damping_ratio[t]} for t, lab in enumerate(result.labels)],
            "least_damped": {"mode": least.track, "label": least.label, "damping_ratio": least.damping_ratio,
                             "frequency_hz": least.frequency_hz}}
