"""The parser and the single-point analysis shared by ``modes``, ``spectrum`` and ``campbell``.

:func:`parse` builds the command's parser in two stages (:func:`engine.cli.options.preparse`):
the source (``--model NAME`` or ``--lin``) first, then only that source's options.
"""
from __future__ import annotations

from engine.cli import options
from engine.core.validation import InputError, require

__all__ = ["parse", "model_name", "check_method", "check_rotor_speed", "single_point"]

_METHODS_HELP = "coleman, floquet, implicit-floquet, hill (with --lin also mbc-average)"


def parse(prog: str, description: str, argv, add_command_options=None):
    """Parsed arguments of a model command; ``args.source`` is the model name or ``"lin"``."""
    first = options.preparse(argv)
    p = options.CliParser(prog=prog, description=description)
    options.add_source_selection(p)
    options.add_method_options(p, _METHODS_HELP)
    lin = bool(first.lin or first.lin_dir)
    if lin:
        from engine.cli import lin_source
        lin_source.add_options(p)
    elif first.model is not None:
        cls = options.model_class(first.model)
        extras = options.model_extras(first.model)
        if extras is not None:
            extras.add_options(p)
        options.add_model_options(p, cls)
    if add_command_options is not None:
        add_command_options(p, None if lin else first.model)
    args = p.parse_args(argv)
    args.source = "lin" if lin else args.model
    return args


def model_name(args) -> str:
    require(args.model is not None,
            "choose a model with --model (" + ", ".join(options.MODELS) + ") or give --lin FILES")
    options.model_class(args.model)  # unknown names: one-line error
    return args.model


def check_method(args) -> None:
    from engine.methods.registry import METHODS
    if args.source == "lin":
        return  # checked against the .lin methods
    if args.method not in METHODS:
        raise InputError(f"unknown method {args.method!r}; choose one of {', '.join(METHODS)}")


def check_rotor_speed(method: str, speed: float) -> None:
    """The periodic methods need a rotor period (rad/s > 0)."""
    from engine.methods.registry import PERIODIC_METHODS
    if method in PERIODIC_METHODS:
        require(speed > 0, f"--rotor-speed must be > 0 rad/s for method {method!r} (a rotor period is needed), "
                           f"got {speed:g}")


def single_point(args):
    """ModalResult at the operating point of the parsed arguments."""
    if args.source == "lin":
        from engine.cli.lin_source import analyze_lin
        return analyze_lin(args, options.analysis_options(args))
    name = model_name(args)
    check_method(args)
    opts = options.analysis_options(args)
    model = options.model_from_args(name, args)
    check_rotor_speed(args.method, float(model.rotor_speed))
    # as a sweep point (engine.sweep.points.ModelPoint): the model's own analysis when it has one
    # (the turbine's Floquet step count and labels), else analyze() with the model's labelling
    own = getattr(model, "modes", None)
    if callable(own):
        return own(args.method, **opts)
    from engine.methods.registry import analyze
    labelling = model.labelling() if callable(getattr(model, "labelling", None)) else None
    return analyze(model.system(), method=args.method, labelling=labelling, **opts)
