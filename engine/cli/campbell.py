"""``python -m engine campbell``: tracked modes over a sweep (CLI.md ``campbell``, docs/cli.md).

The sweep axes are the model's (``SWEEP_AXES``): ``--rotor-speeds`` (rad/s) or ``--rpms`` for the
rotor speed, ``--wind-speeds`` for the turbine's operating schedule, each ``START:STOP:COUNT``;
every other option fixes the model. ``--workers N`` / ``--dask-scheduler ADDRESS`` run the points
in parallel.
"""
from __future__ import annotations

from engine.cli import options
from engine.cli.analysis import check_method, check_rotor_speed, model_name, parse
from engine.core.naming import option_name
from engine.core.units import rpm_to_rad_s
from engine.core.validation import require

__all__ = ["run", "campbell_json"]

ROTOR_SPEED = "rotor_speed"


def campbell_json(sweep) -> dict:
    """The ``campbell`` document of CLI.md (tracked modes)."""
    doc = {"model": sweep.model, "method": sweep.method, "rotor_speeds": sweep.rotor_speeds}
    if sweep.parameter != ROTOR_SPEED:
        doc[sweep.parameter + "s"] = sweep.values
    doc["isotropic"] = [bool(r.isotropic) for r in sweep.results]
    doc["modes"] = [{"label": lab, "frequency_hz": sweep.frequency_hz[t], "sigma": sweep.sigma[t],
                     "damping_ratio": sweep.damping_ratio[t]}
                    for t, lab in enumerate(sweep.labels)]
    return doc


def _flag(axis: str) -> str:
    return "--" + option_name(axis) + "s"


def _axes(name):
    """Sweep axes of the model other than the rotor speed."""
    if name is None:
        return ()
    return tuple(ax for ax in options.model_class(name).SWEEP_AXES if ax.name != ROTOR_SPEED)


def _options(p, name):
    g = p.add_argument_group("sweep")
    g.add_argument("--rotor-speeds", metavar="START:STOP:COUNT", help="rotor speeds, rad/s")
    g.add_argument("--rpms", metavar="START:STOP:COUNT", help="rotor speeds, rpm")
    for ax in _axes(name):
        lo, hi, n = ax.default
        g.add_argument(_flag(ax.name), dest=ax.name + "_sweep", metavar="START:STOP:COUNT",
                       help=f"{ax.title or ax.name}, {ax.unit} (e.g. {lo:g}:{hi:g}:{n})")
    p.add_argument("--workers", type=int, default=0, help="parallel worker processes")
    p.add_argument("--dask-scheduler", help="address of a Dask scheduler (e.g. tcp://host:8786) to run the sweep on")


def _sweep_values(args, name):
    """``(axis, values)``: the one sweep given (rotor speeds in rad/s)."""
    given = []
    if args.rotor_speeds is not None:
        given.append((ROTOR_SPEED, options.parse_range(args.rotor_speeds, "--rotor-speeds")))
    if args.rpms is not None:
        given.append((ROTOR_SPEED, rpm_to_rad_s(options.parse_range(args.rpms, "--rpms"))))
    flags = []
    for ax in _axes(name):
        flags.append(_flag(ax.name))
        text = getattr(args, ax.name + "_sweep")
        if text is not None:
            given.append((ax.name, options.parse_range(text, _flag(ax.name))))
    names = ", ".join(flags + ["--rotor-speeds"]) if flags else "--rotor-speeds"
    require(len(given) == 1, f"give the sweep with exactly one of {names} or --rpms START:STOP:COUNT")
    return given[0]


def run(argv) -> dict:
    args = parse("python -m engine campbell", "Campbell diagram: tracked modes over a sweep", argv, _options)
    if args.source == "lin":
        require(args.rotor_speeds is None and args.rpms is None,
                "the operating points come from --lin-dir; do not give --rotor-speeds/--rpms")
        from engine.cli.lin_source import campbell_lin
        return campbell_json(campbell_lin(args, options.analysis_options(args)))
    name = model_name(args)
    check_method(args)
    opts = options.analysis_options(args)
    axis, values = _sweep_values(args, name)
    cls = options.model_class(name)
    if axis == ROTOR_SPEED:
        param = cls.rotor_speed_parameter()
        require(param is not None, f"model {name!r} has no rotor speed to sweep")
        require(all(getattr(args, d, None) is None for d in options.ROTOR_SPEED_DESTS),
                "the sweep sets the rotor speed; do not give --rotor-speed/--rpm with --rotor-speeds/--rpms")
        require(values.min() >= 0, f"rotor speeds must be >= 0 rad/s, got a start of {values.min():g}")
        check_rotor_speed(args.method, float(values.min()))
        swept = param.name
    else:
        swept = axis
    template = options.model_from_args(name, args, swept=swept)
    points = [template.at(axis, float(v)) for v in values]  # every point validated before the sweep
    if axis != ROTOR_SPEED:
        check_rotor_speed(args.method, min(float(m.rotor_speed) for m in points))
    from engine.sweep.campbell import model_campbell
    with options.Executor(args.workers, args.dask_scheduler) as executor:
        sweep = model_campbell(template, values, axis, args.method, executor=executor, keep_results=True, **opts)
    return campbell_json(sweep)
