"""Command line of the engine (../shared/spec/CLI.md): ``python -m engine <command> ... --json``.

The CLI only parses arguments, calls the public API and writes JSON. Bad input prints one line on
standard error and exits with code 2 (never a traceback, never partial JSON).

Extension points (so feature packages add their options without touching the core commands):

- ``MODEL_SOURCES``: name -> source object; ``--model NAME`` picks one, or a source whose
  ``selected(args)`` returns True (e.g. ``--lin FILES``). A source has
  ``system_factory(args) -> (rotor_speed -> PeriodicSystem, default rotor speed or None)`` and may
  have ``add_arguments(parser)`` (its options), ``extra_methods`` (method names it adds),
  ``analyze(args) -> ModalResult`` (own single-point analysis) and ``campbell(args) ->
  CampbellResult`` (own sweep, when it returns not None).
- ``EXTRA_COMMANDS``: module names whose ``register(subparsers)`` adds a subcommand; the
  subcommand's parser must set ``func`` (``args -> JSON-serialisable dict``) via set_defaults.
"""
from __future__ import annotations

import argparse
import importlib
import json
import math
import sys
from dataclasses import dataclass

import numpy as np

from engine.methods.registry import METHODS, PERIODIC_METHODS, analyze
from engine.sweep.campbell import campbell_sweep
from engine.modal.results import ModalResult
from engine.models import EdgewiseModel, FlapwiseModel
from engine.core.validation import InputError, check_finite, check_nonnegative, check_positive, require

__all__ = ["main", "build_parser", "MODEL_SOURCES", "EXTRA_COMMANDS", "modes_json", "campbell_json",
           "spectrum_json", "parse_range"]

RPM = 2 * np.pi / 60.0


# --------------------------------------------------------------------------------------------------
# model sources
@dataclass(frozen=True)
class FlapwiseSource:
    """``--model flapwise``: --rotor-speed/--rpm, --blade-stiffness-factors F1 F2 F3."""

    name: str = "flapwise"

    def model(self, args) -> FlapwiseModel:
        factors = args.blade_stiffness_factors or [1.0, 1.0, 1.0]
        require(len(factors) == 3, f"--blade-stiffness-factors needs 3 values (one per blade), got {len(factors)}")
        factors = [check_positive(f"--blade-stiffness-factors value {i + 1}", f) for i, f in enumerate(factors)]
        return FlapwiseModel(blade_stiffness_factors=tuple(factors))

    def system_factory(self, args):
        return self.model(args).system, None


@dataclass(frozen=True)
class EdgewiseSource:
    """``--model edgewise``: non-dimensional model scaled by --rotor-speed (default 1 rad/s)."""

    name: str = "edgewise"

    def system_factory(self, args):
        require(args.blade_stiffness_factors is None,
                "--blade-stiffness-factors is only available for --model flapwise")
        return EdgewiseModel().system, 1.0


MODEL_SOURCES = {"flapwise": FlapwiseSource(), "edgewise": EdgewiseSource()}

# --- OpenFAST linearisation files (engine/openfast, issue 6): selected by --lin FILE... / --lin-dir DIR
from engine.cli.lin_source import OpenFastSource  # noqa: E402

MODEL_SOURCES["openfast"] = OpenFastSource()
# --- end OpenFAST

# --- aeroelastic turbine (engine/turbine, issue 3): --model turbine
from engine.cli.turbine import TurbineSource  # noqa: E402

MODEL_SOURCES["turbine"] = TurbineSource()
# --- end turbine

#: modules adding subcommands (``register(subparsers)``); missing ones are skipped
EXTRA_COMMANDS = ["engine.cli.identify", "engine.cli.turbine"]


def _model_source(args):
    for src in MODEL_SOURCES.values():
        if getattr(src, "selected", None) is not None and src.selected(args):
            return src
    # sources picked by --model NAME (the others claim their own options, e.g. --lin)
    named = [k for k, src in MODEL_SOURCES.items() if getattr(src, "selected", None) is None]
    require(args.model is not None, "choose a model with --model (" + ", ".join(named) + ") or give --lin FILES")
    if args.model not in named:
        raise InputError(f"unknown model {args.model!r}; choose one of {', '.join(named)}")
    return MODEL_SOURCES[args.model]


def _rotor_speed(args, default):
    """Rotor speed in rad/s from --rotor-speed or --rpm (validated: finite, >= 0)."""
    require(not (args.rotor_speed is not None and args.rpm is not None), "give either --rotor-speed or --rpm, not both")
    if args.rotor_speed is not None:
        return check_nonnegative("--rotor-speed", args.rotor_speed, "rad/s")
    if args.rpm is not None:
        return check_nonnegative("--rpm", args.rpm, "rpm") * RPM
    require(default is not None, "give the rotor speed with --rotor-speed (rad/s) or --rpm")
    return default


def _check_method_speed(method: str, speed: float):
    if method in PERIODIC_METHODS:
        require(speed > 0, f"--rotor-speed must be > 0 rad/s for method {method!r} (a rotor period is needed), got {speed:g}")


def parse_range(text: str, name: str):
    """``START:STOP:COUNT`` -> array of COUNT values (validated)."""
    parts = str(text).split(":")
    require(len(parts) == 3, f"{name} must be START:STOP:COUNT, got {text!r}")
    start = check_finite(f"{name} START", parts[0])
    stop = check_finite(f"{name} STOP", parts[1])
    try:
        count = int(parts[2])
    except ValueError:
        raise InputError(f"{name} COUNT must be an integer, got {parts[2]!r}") from None
    require(1 <= count <= 10000, f"{name} COUNT must be in [1, 10000], got {count}")
    require(stop >= start, f"{name} STOP must be >= START, got {text!r}")
    return np.linspace(start, stop, count)


# --------------------------------------------------------------------------------------------------
# JSON documents
def _finite(x):
    """JSON-safe number: nan/inf become None."""
    x = float(x)
    return x if math.isfinite(x) else None


def mode_json(mode) -> dict:
    return {
        "label": mode.label,
        "frequency_hz": _finite(mode.frequency_hz),
        "natural_frequency_hz": _finite(abs(mode.eigenvalue) / (2 * np.pi)),
        "principal_frequency_hz": _finite(mode.principal_frequency_hz),
        "harmonic_index": int(mode.harmonic_index),
        "sigma": _finite(mode.sigma),
        "damping_ratio": _finite(mode.damping_ratio),
        "log_decrement": _finite(mode.log_decrement),
        "amplitudes": {k: _finite(v) for k, v in mode.amplitudes.items()},
    }


def modes_json(result: ModalResult) -> dict:
    """The ``modes`` document of CLI.md."""
    doc = {"model": result.model, "method": result.method, "rotor_speed": _finite(result.rotor_speed),
           "isotropic": bool(result.isotropic), "exact": bool(result.exact), "success": bool(result.success),
           "modes": [mode_json(m) for m in result.modes]}
    if result.message:
        doc["message"] = result.message
    for key in ("n_steps", "n_integrations", "n_harmonics", "time_invariance_error"):
        if key in result.info:
            doc.setdefault("info", {})[key] = _finite(result.info[key])
    return doc


def campbell_json(sweep) -> dict:
    """The ``campbell`` document of CLI.md (tracked modes)."""
    doc = {"model": sweep.model, "method": sweep.method, "rotor_speeds": [_finite(v) for v in sweep.rotor_speeds]}
    if sweep.parameter != "rotor_speed":
        doc[sweep.parameter + "s"] = [_finite(v) for v in sweep.values]
    doc["isotropic"] = [bool(r.isotropic) for r in sweep.results]
    doc["modes"] = [{"label": lab,
                     "frequency_hz": [_finite(v) for v in sweep.frequency_hz[t]],
                     "sigma": [_finite(v) for v in sweep.sigma[t]],
                     "damping_ratio": [_finite(v) for v in sweep.damping_ratio[t]]}
                    for t, lab in enumerate(sweep.labels)]
    return doc


def spectrum_json(result: ModalResult, index: int, max_harmonic: int = 12) -> dict:
    """The ``spectrum`` document of CLI.md for mode ``index``: the engine's
    :class:`~engine.modal.spectrum.ModeSpectrum` (harmonics, response frequencies, amplitude and
    phase per position coordinate, physical and multi-blade, whirl of each blade harmonic)."""
    n_modes = len(result.modes)
    require(0 <= index < n_modes, f"--mode must be in [0, {n_modes - 1}] (index into the modes list), got {index}")
    require(max_harmonic >= 0, f"--max-harmonic must be >= 0, got {max_harmonic}")
    sp = result.spectrum(index, max_harmonic)
    coords = {}
    for c in sp.physical + sp.multiblade:
        coords.setdefault(c.name, {"amplitude": [_finite(a) for a in c.amplitude],
                                   "phase": [_finite(p) for p in c.phase]})
    doc = {"model": result.model, "method": result.method, "rotor_speed": _finite(result.rotor_speed),
           "isotropic": bool(result.isotropic), "mode": index, "label": sp.label,
           "frequency_hz": _finite(sp.frequency_hz), "harmonics": [int(j) for j in sp.harmonics],
           "response_frequency_hz": [_finite(f) for f in sp.response_frequency_hz], "coordinates": coords}
    if sp.whirl:
        doc["whirl"] = {local: list(letters) for local, letters in sp.whirl.items()}
    return doc


# --------------------------------------------------------------------------------------------------
# commands
def _analysis_options(args) -> dict:
    opts = {}
    if getattr(args, "n_steps", None) is not None:
        require(args.n_steps >= 2 and (args.n_steps & (args.n_steps - 1)) == 0,
                f"--n-steps must be a power of two >= 2, got {args.n_steps}")
        require(args.method in ("floquet", "implicit-floquet"), "--n-steps applies to the floquet methods only")
        opts["n_steps"] = args.n_steps
    if getattr(args, "harmonics", None) is not None:
        require(args.method == "hill", "--harmonics applies to --method hill only")
        require(0 <= args.harmonics <= 100, f"--harmonics must be in [0, 100], got {args.harmonics}")
        opts["n_harmonics"] = args.harmonics
    return opts


def _single_point(args) -> ModalResult:
    source = _model_source(args)
    if getattr(source, "analyze", None) is not None:
        return source.analyze(args)
    factory, default_speed = source.system_factory(args)
    speed = _rotor_speed(args, default_speed)
    _check_method_speed(args.method, speed)
    return analyze(factory(speed), method=args.method, **_analysis_options(args))


def cmd_modes(args) -> dict:
    return modes_json(_single_point(args))


def cmd_spectrum(args) -> dict:
    return spectrum_json(_single_point(args), args.mode, args.max_harmonic)


def cmd_campbell(args) -> dict:
    source = _model_source(args)
    if getattr(source, "campbell", None) is not None:
        sweep = source.campbell(args)
        if sweep is not None:
            return campbell_json(sweep)
    factory, _ = source.system_factory(args)
    require((args.rotor_speeds is None) != (args.rpms is None),
            "give the sweep with exactly one of --rotor-speeds or --rpms START:STOP:COUNT")
    if args.rotor_speeds is not None:
        speeds = parse_range(args.rotor_speeds, "--rotor-speeds")
    else:
        speeds = parse_range(args.rpms, "--rpms") * RPM
    require(speeds.min() >= 0, f"rotor speeds must be >= 0 rad/s, got a start of {speeds.min():g}")
    _check_method_speed(args.method, float(speeds.min()))
    with _executor(args) as executor:
        sweep = campbell_sweep(factory, speeds, args.method, executor=executor, **_analysis_options(args))
    return campbell_json(sweep)


class _executor:
    """Context manager: a process pool (--workers N), a Dask cluster (--dask-scheduler ADDRESS),
    or None (serial)."""

    def __init__(self, args):
        self.args = args
        self.pool = None

    def __enter__(self):
        a = self.args
        require(a.workers >= 0, f"--workers must be >= 0, got {a.workers}")
        if a.dask_scheduler:
            require(a.workers == 0, "give either --workers or --dask-scheduler")
            try:
                from distributed import Client
            except ImportError:
                raise InputError("--dask-scheduler needs the 'distributed' package (pip install 'rotormodes[cluster]')") from None
            try:
                self.pool = Client(a.dask_scheduler, timeout=10)
            except (OSError, TimeoutError) as exc:
                raise InputError(f"cannot connect to the Dask scheduler {a.dask_scheduler!r}: {exc}") from None
        elif a.workers > 1:
            from concurrent.futures import ProcessPoolExecutor
            self.pool = ProcessPoolExecutor(max_workers=a.workers)
        return self.pool

    def __exit__(self, *exc):
        if self.args.dask_scheduler and self.pool is not None:
            self.pool.close()  # disconnect only; Client.shutdown() would stop the user's cluster
        elif self.pool is not None:
            self.pool.shutdown()
        return False


class _Parser(argparse.ArgumentParser):
    """argparse with one-line errors (exit 2) instead of usage text."""

    def error(self, message):
        raise InputError(message)


def _add_model_arguments(p):
    named = [k for k, src in MODEL_SOURCES.items() if getattr(src, "selected", None) is None]
    p.add_argument("--model", help="model name: " + ", ".join(named) + " (or --lin FILES)")
    p.add_argument("--method", default="floquet",
                   help="modal method: " + ", ".join(METHODS) + " (with --lin also mbc-average)")
    p.add_argument("--rotor-speed", type=float, help="rotor speed, rad/s")
    p.add_argument("--rpm", type=float, help="rotor speed, rpm")
    p.add_argument("--blade-stiffness-factors", type=float, nargs="+", metavar="F",
                   help="flapwise model: G_j = F_j G_b, three values")
    p.add_argument("--n-steps", type=int, help="floquet methods: Magnus steps per period (power of two)")
    p.add_argument("--harmonics", type=int, help="hill: number of harmonics n (hypermatrix (2n+1) N)")
    p.add_argument("--json", action="store_true", help="print JSON (the only output format)")
    for src in MODEL_SOURCES.values():
        if hasattr(src, "add_arguments"):
            src.add_arguments(p)


def build_parser() -> argparse.ArgumentParser:
    parser = _Parser(prog="python -m engine", description="Modal analysis of periodic rotor systems")
    sub = parser.add_subparsers(dest="command", parser_class=_Parser)
    p = sub.add_parser("modes", help="modes at one operating point")
    _add_model_arguments(p)
    p.set_defaults(func=cmd_modes)
    p = sub.add_parser("campbell", help="Campbell diagram: tracked modes over a rotor-speed sweep")
    _add_model_arguments(p)
    p.add_argument("--rotor-speeds", help="START:STOP:COUNT in rad/s")
    p.add_argument("--rpms", help="START:STOP:COUNT in rpm")
    p.add_argument("--workers", type=int, default=0, help="parallel worker processes")
    p.add_argument("--dask-scheduler", help="address of a Dask scheduler (e.g. tcp://host:8786) to run the sweep on")
    p.set_defaults(func=cmd_campbell)
    p = sub.add_parser("spectrum", help="harmonic spectrum of one periodic mode shape")
    _add_model_arguments(p)
    p.add_argument("--mode", type=int, required=True, help="index into the modes list")
    p.add_argument("--max-harmonic", type=int, default=12, help="largest |j| reported")
    p.set_defaults(func=cmd_spectrum)
    for mod_name in EXTRA_COMMANDS:
        try:
            mod = importlib.import_module(mod_name)
        except ModuleNotFoundError as exc:
            if exc.name and mod_name.startswith(exc.name):
                continue  # the feature package is not installed
            raise
        mod.register(sub)
    return parser


def _validate_method(args):
    if getattr(args, "method", None) is not None and args.func in (cmd_modes, cmd_spectrum, cmd_campbell):
        allowed = list(METHODS) + list(getattr(_model_source(args), "extra_methods", []))
        if args.method not in allowed:
            raise InputError(f"unknown method {args.method!r}; choose one of {', '.join(allowed)}")


def main(argv=None) -> int:
    """Entry point; returns the exit code (0 ok, 2 bad input, 1 internal failure)."""
    try:
        parser = build_parser()
        args = parser.parse_args(argv)
        if not getattr(args, "func", None):
            raise InputError("give a command: modes, campbell, spectrum" +
                             "".join(f", {c}" for c in sorted(set(parser._subparsers._group_actions[0].choices) - {"modes", "campbell", "spectrum"})))
        _validate_method(args)
        doc = args.func(args)
        text = json.dumps(doc, allow_nan=False)
    except InputError as exc:
        print(f"error: {exc}".replace("\n", " "), file=sys.stderr)
        return 2
    except Exception as exc:  # numerical failure: still one line, no traceback, no partial JSON
        print(f"internal error: {type(exc).__name__}: {exc}".replace("\n", " "), file=sys.stderr)
        return 1
    print(text)
    return 0
