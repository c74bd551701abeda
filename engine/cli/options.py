"""Command-line options shared by the commands, the model options generated from the models.

A model's options are not written here: they are generated from its parameter declarations
(:func:`engine.models.parameters.parameters_of`), so a parameter added to a model is a CLI option
at once:

- ``float``/``int``/``optional_float`` -> ``--shear-exponent X``; ``bool`` -> ``--gravity/--no-gravity``;
  ``per_blade`` -> ``--blade-stiffness-factors F1 F2 F3`` (one value per blade);
- the parameter with role ``rotor_speed`` accepts ``--rotor-speed`` (rad/s) and ``--rpm``, converted
  to the parameter's own unit (:mod:`engine.core.units`);
- an option left out keeps the model's default; one given for a parameter that has no effect in
  the chosen configuration (``relevant_when``, e.g. ``--shear-exponent`` with ``--no-aero``, or
  ``--wind-speed`` with ``--no-aero --rpm N --pitch DEG``) is refused.

Parsing is done in two stages (:func:`preparse`): ``--model NAME`` / ``--lin`` first, then a parser
with that source's options only, so a command imports only the model it runs. ``--model NAME``
is resolved through :data:`MODELS` (name -> ``"module:Class"``, imported on use); CLI-only
options of a model (the turbine's ``--operating-point``) live in the module named by
:data:`MODEL_EXTRAS`.
"""
from __future__ import annotations

import argparse
import dataclasses
import importlib
import os

from engine.core.units import rad_s_to_rpm, rpm_to_rad_s
from engine.core.validation import InputError, check_finite, check_nonnegative, require

__all__ = ["note", "NOTES", "CliParser", "MODELS", "MODEL_EXTRAS", "model_class", "model_extras", "preparse",
           "add_source_selection", "add_model_options", "add_method_options", "model_from_args", "given_values",
           "analysis_options", "parse_range", "range_parts", "Executor", "ROTOR_SPEED_DESTS"]

#: ``--model NAME`` -> ``"module:Class"`` (or the class itself), imported only when chosen; a model
#: added here (or by a test fixture) gets its options, sweeps and help from its declarations
MODELS: dict = {
    "flapwise": "engine.models.flapwise:FlapwiseModel",
    "edgewise": "engine.models.edgewise:EdgewiseModel",
    "turbine": "engine.models.turbine.model:TurbineModel",
}

#: ``--model NAME`` -> module with the model's CLI-only options (``add_options(parser)``,
#: ``build_model(cls, args, values, swept)``)
MODEL_EXTRAS: dict = {"turbine": "engine.cli.turbine"}

#: notes of the current command (what a model leaves out of its input), printed on standard error
#: as ``note: ...`` lines after a successful run (:func:`engine.cli.main.main`)
NOTES: list = []


def note(text: str) -> None:
    """Record a note for the current command (once per text)."""
    if text not in NOTES:
        NOTES.append(text)


#: argparse destinations of ``--rotor-speed`` (rad/s) and ``--rpm``
ROTOR_SPEED_DESTS = ("rotor_speed_rad_s", "rotor_speed_rpm")


class CliParser(argparse.ArgumentParser):
    """argparse with one-line errors (InputError, exit 2) instead of usage text; no abbreviated
    options (``--mode`` must not be read as ``--model`` by the first stage)."""

    def __init__(self, *args, **kwargs):
        kwargs.setdefault("allow_abbrev", False)
        super().__init__(*args, **kwargs)

    def error(self, message):
        raise InputError(message)


def model_class(name: str) -> type:
    """The model class of ``--model name`` (imported now)."""
    if name not in MODELS:
        raise InputError(f"unknown model {name!r}; choose one of {', '.join(MODELS)}")
    target = MODELS[name]
    if isinstance(target, str):
        module, _, attr = target.partition(":")
        target = getattr(importlib.import_module(module), attr)
    return target


def model_extras(name: str):
    """The module of the model's CLI-only options, or None."""
    module = MODEL_EXTRAS.get(name)
    return importlib.import_module(module) if module else None


# --------------------------------------------------------------------------------------------------
def add_source_selection(p, lin: bool = True) -> None:
    """``--model NAME`` and (``lin``) the OpenFAST file options ``--lin``, ``--lin-dir``, ``--lin-harmonics``."""
    p.add_argument("--model", help="model: " + ", ".join(MODELS) + (" (or --lin FILES)" if lin else ""))
    if lin:
        g = p.add_argument_group("OpenFAST linearisation files (instead of --model)")
        g.add_argument("--lin", nargs="+", metavar="FILE", help="OpenFAST .lin files of one operating point")
        g.add_argument("--lin-dir", metavar="DIR", help="campbell: directory of .lin sets (one per operating point)")
        g.add_argument("--lin-harmonics", type=int, metavar="H",
                       help="--lin with periodic methods: harmonics of the azimuth fit "
                            "(default: what the files support)")


def preparse(argv, lin: bool = True) -> argparse.Namespace:
    """First stage: only the source selection (``--model``, ``--lin``, ``--lin-dir``)."""
    p = CliParser(add_help=False)
    add_source_selection(p, lin)
    ns, _ = p.parse_known_args(argv)
    if lin and (ns.lin or ns.lin_dir):
        require(ns.model is None, "give either --model or --lin/--lin-dir, not both")
    return ns


def _number(x: float, unit: str) -> str:
    return f"{x:g} {unit}" if unit and unit != "-" else f"{x:g}"


def _help(p, cls, unit: str | None = None, scale: float = 1.0) -> str:
    """Help text of parameter ``p`` from its declaration (values shown in ``unit``, converted by
    ``scale`` from the declared unit)."""
    unit = p.unit if unit is None else unit
    parts = [p.doc.rstrip(".") if p.doc else p.title]
    if p.kind == "per_blade":
        values = " ".join(f"{v:g}" for v in p.default)
        parts.append(f"one value per blade ({cls.N_BLADES}), default {values}" +
                     (f" {unit}" if unit and unit != "-" else ""))
    elif p.kind == "bool":
        parts.append(f"default {'on' if p.default else 'off'}")
    elif p.kind == "text":
        if p.choices:
            parts.append(f"built in: {', '.join(p.choices)}; default {p.default}")
    elif p.default is not None:
        parts.append("default " + _number(p.default * scale, unit))
    if p.bounds is not None and p.kind not in ("bool", "text"):
        parts.append(f"range [{p.bounds[0] * scale:g}, {p.bounds[1] * scale:g}]" +
                     (f" {unit}" if unit and unit != "-" else ""))
    if p.relevant_when:
        parts.append(f"with --{p.relevant_when.replace('_', '-')} only")
    return "; ".join(parts).replace("%", "%%")


_METAVARS = {"deg": "DEG", "m/s": "M_S", "kg": "KG", "rpm": "RPM", "rad/s": "RAD_S"}


_GROUP_TITLES = {"turbine": "turbine",
                 "operating": "operating point", "anisotropy": "anisotropy", "model": "model configuration",
                 "constants": "model constants (advanced)"}


def add_model_options(parser, cls, exclude=()) -> None:
    """Add one option per declared parameter of model class ``cls`` (module docstring)."""
    from engine.models.parameters import parameters_of
    groups = {}
    for p in parameters_of(cls):
        if p.name in exclude:
            continue
        title = f"{cls.NAME} model: {_GROUP_TITLES.get(p.group, p.group)}"
        g = groups.get(title) or groups.setdefault(title, parser.add_argument_group(title))
        if p.role == "rotor_speed":
            to_rad_s = rpm_to_rad_s(1.0) if p.unit == "rpm" else 1.0
            g.add_argument("--rotor-speed", dest=ROTOR_SPEED_DESTS[0], type=float, metavar="RAD_S",
                           help=_help(p, cls, "rad/s", to_rad_s))
            g.add_argument("--rpm", dest=ROTOR_SPEED_DESTS[1], type=float, metavar="RPM",
                           help=_help(dataclasses.replace(p, doc="The same in rpm"), cls, "rpm",
                                      to_rad_s / rpm_to_rad_s(1.0)))
        elif p.kind == "bool":
            g.add_argument(p.flag, dest=p.name, action=argparse.BooleanOptionalAction, default=None,
                           help=_help(p, cls))
        elif p.kind == "text":
            g.add_argument(p.flag, dest=p.name, type=str, metavar="NAME_OR_PATH" if p.choices else "FILE",
                           help=_help(p, cls))
        elif p.kind == "per_blade":
            # nargs="+": a wrong count is reported by the declaration ("needs 3 values (one per blade)")
            g.add_argument(p.flag, dest=p.name, type=float, nargs="+", metavar=_METAVARS.get(p.unit, "F"),
                           help=_help(p, cls))
        else:
            g.add_argument(p.flag, dest=p.name, type=int if p.kind == "int" else float,
                           metavar=_METAVARS.get(p.unit, "X"), help=_help(p, cls))


def given_values(cls, args, exclude=()) -> dict:
    """Parameter name -> value of the model options given on the command line (rotor speed
    converted to the parameter's unit); the others keep the model's defaults."""
    from engine.models.parameters import parameters_of
    values = {}
    for p in parameters_of(cls):
        if p.name in exclude:
            continue
        if p.role == "rotor_speed":
            rad_s, rpm = (getattr(args, d, None) for d in ROTOR_SPEED_DESTS)
            require(rad_s is None or rpm is None, "give either --rotor-speed or --rpm, not both")
            if rad_s is not None:
                speed = check_nonnegative("--rotor-speed", rad_s, "rad/s")
                values[p.name] = rad_s_to_rpm(speed) if p.unit == "rpm" else speed
            elif rpm is not None:
                rpm = check_nonnegative("--rpm", rpm, "rpm")
                values[p.name] = rpm if p.unit == "rpm" else rpm_to_rad_s(rpm)
            continue
        v = getattr(args, p.name, None)
        if v is not None:
            values[p.name] = tuple(v) if p.kind == "per_blade" else v
    return values


def _check_relevance(cls, values: dict, model) -> None:
    """Refuse a given option whose parameter has no effect in ``model`` (its ``relevant_when``: a
    boolean parameter, ``--no-NAME``, or a property described in the model's ``CONDITIONS``)."""
    from engine.models.parameters import parameters_of
    params = parameters_of(cls)
    names = {p.name for p in params}
    for p in params:
        if p.name in values and not model.relevant(p):
            flag = "--rotor-speed/--rpm" if p.role == "rotor_speed" else p.flag
            w = p.relevant_when
            if w in names:
                raise InputError(f"{flag} has no effect with --no-{w.replace('_', '-')}")
            why = cls.CONDITIONS.get(w, f"in this configuration ({w.replace('_', ' ')} is false)")
            raise InputError(f"{flag} has no effect {why}")


def model_from_args(name: str, args, swept: str | None = None):
    """The model of ``--model name`` with the given options (``swept``: the parameter a sweep sets,
    so it is not required here)."""
    cls = model_class(name)
    extras = model_extras(name)
    values = given_values(cls, args)
    if extras is not None and hasattr(extras, "build_model"):
        model = extras.build_model(cls, args, values, swept)
    else:
        model = cls(**values)
    # relevance at the sweep's points: the swept parameter set (as at its first value)
    probe = model
    if swept is not None and getattr(model, swept, 0.0) is None:
        probe = dataclasses.replace(model, **{swept: getattr(model, f"operating_{swept}")})
    _check_relevance(cls, values, probe)
    return model


# --------------------------------------------------------------------------------------------------
def add_method_options(p, methods_help: str) -> None:
    p.add_argument("--method", default="floquet", help="modal method: " + methods_help)
    p.add_argument("--n-steps", type=int, help="floquet methods: Magnus steps per period (power of two)")
    p.add_argument("--harmonics", type=int, help="hill: number of harmonics n (hypermatrix (2n+1) N)")
    p.add_argument("--json", action="store_true", help="print JSON (the only output format)")


def analysis_options(args) -> dict:
    """Method keyword arguments from ``--n-steps`` / ``--harmonics`` (validated)."""
    opts = {}
    if args.n_steps is not None:
        require(args.n_steps >= 2 and (args.n_steps & (args.n_steps - 1)) == 0,
                f"--n-steps must be a power of two >= 2, got {args.n_steps}")
        require(args.method in ("floquet", "implicit-floquet"), "--n-steps applies to the floquet methods only")
        opts["n_steps"] = args.n_steps
    if args.harmonics is not None:
        require(args.method == "hill", "--harmonics applies to --method hill only")
        require(0 <= args.harmonics <= 100, f"--harmonics must be in [0, 100], got {args.harmonics}")
        opts["n_harmonics"] = args.harmonics
    return opts


def range_parts(text: str, name: str) -> tuple:
    """``START:STOP:COUNT`` -> ``(start, stop, count)``, parsed (numbers and an integer) but not bounded."""
    parts = str(text).split(":")
    require(len(parts) == 3, f"{name} must be START:STOP:COUNT, got {text!r}")
    start = check_finite(f"{name} START", parts[0])
    stop = check_finite(f"{name} STOP", parts[1])
    try:
        count = int(parts[2])
    except ValueError:
        raise InputError(f"{name} COUNT must be an integer, got {parts[2]!r}") from None
    return start, stop, count


def parse_range(text: str, name: str):
    """``START:STOP:COUNT`` -> array of COUNT values (validated)."""
    import numpy as np
    start, stop, count = range_parts(text, name)
    require(1 <= count <= 10000, f"{name} COUNT must be in [1, 10000], got {count}")
    require(stop >= start, f"{name} STOP must be >= START, got {text!r}")
    return np.linspace(start, stop, count)


class Executor:
    """Context manager for a sweep: a process pool (``--workers N``), a Dask cluster
    (``--dask-scheduler ADDRESS``), or None (serial)."""

    def __init__(self, workers: int = 0, dask_scheduler: str | None = None):
        self.workers = workers
        self.dask_scheduler = dask_scheduler
        self.pool = None

    def __enter__(self):
        limit = 4 * (os.cpu_count() or 1)  # more processes than that only compete for the cores
        require(0 <= self.workers <= limit, f"--workers must be in [0, {limit}] (4 per CPU), got {self.workers}")
        if self.dask_scheduler:
            require(self.workers == 0, "give either --workers or --dask-scheduler")
            try:
                from distributed import Client
            except ImportError:
                raise InputError("--dask-scheduler needs the 'distributed' package "
                                 "(pip install 'rotormodes[cluster]')") from None
            try:
                self.pool = Client(self.dask_scheduler, timeout=10)
            except (OSError, TimeoutError) as exc:
                raise InputError(f"cannot connect to the Dask scheduler {self.dask_scheduler!r}: {exc}") from None
        elif self.workers > 1:
            from concurrent.futures import ProcessPoolExecutor

            from engine.core.blas_threads import one_blas_thread
            self.pool = ProcessPoolExecutor(max_workers=self.workers, initializer=one_blas_thread)
        return self.pool

    def __exit__(self, *exc):
        if self.pool is not None:
            if self.dask_scheduler:
                self.pool.close()  # disconnect only; Client.shutdown() would stop the user's cluster
            else:
                self.pool.shutdown()
        return False
