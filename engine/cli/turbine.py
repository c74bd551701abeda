"""Command line of the aeroelastic turbine (CLI.md extension): ``--model turbine`` and ``steady``.

``modes``/``spectrum``/``campbell --model turbine`` take ``--wind-speed WS`` (m/s), the common
``--rpm``/``--rotor-speed``, ``--pitch DEG``, ``--shear-exponent A``, ``--yaw-error DEG``,
``--ice-mass KG``, ``--gravity/--no-gravity``, ``--aero/--no-aero`` (structure only),
``--tilt/--no-tilt``, ``--dynamic-stall/--no-dynamic-stall``, ``--pitch-offsets D1 D2 D3``,
``--blade-stiffness-factors F1 F2 F3``, or ``--operating-point WS`` (rpm and pitch from the
schedule). Missing rpm/pitch are taken from the schedule at the wind speed.
``campbell --model turbine --wind-speeds START:STOP:COUNT`` sweeps along the schedule
(``--rpms``/``--rotor-speeds`` sweep the rotor speed at fixed wind and pitch instead).
``steady --model turbine ... --json`` prints thrust (N), torque (N m), power (W) and the blade-1
tip deflections (m). Bad input raises InputError (exit code 2).
"""
from __future__ import annotations

import argparse
import dataclasses
import math
from dataclasses import dataclass


from engine.core.validation import require
from engine.models.turbine.model import TurbineModel, WindSpeedSweep

__all__ = ["TurbineSource", "RotorSpeedSweep", "register", "cmd_steady", "model_from_args"]

_OPTIONS = [
    ("--wind-speed", dict(type=float, help="turbine: hub-height wind speed, m/s")),
    ("--pitch", dict(type=float, help="turbine: collective pitch, deg (default: schedule)")),
    ("--shear-exponent", dict(type=float, default=0.0, help="turbine: power-law shear exponent")),
    ("--yaw-error", dict(type=float, default=0.0, help="turbine: yaw error, deg")),
    ("--ice-mass", dict(type=float, default=0.0, help="turbine: ice mass on blade 1, kg")),
    ("--gravity", dict(action=argparse.BooleanOptionalAction, default=True, help="turbine: gravity")),
    ("--aero", dict(action=argparse.BooleanOptionalAction, default=True,
                    help="turbine: aerodynamics (--no-aero: structure only)")),
    ("--tilt", dict(action=argparse.BooleanOptionalAction, default=True,
                    help="turbine: shaft tilt and tower-top tilt effects on the inflow")),
    ("--dynamic-stall", dict(action=argparse.BooleanOptionalAction, default=True,
                             help="turbine: Oye separation states (--no-dynamic-stall: quasi-steady)")),
    ("--pitch-offsets", dict(type=float, nargs=3, metavar="DEG", help="turbine: pitch offset per blade, deg")),
    ("--operating-point", dict(type=float, metavar="WS",
                               help="turbine: wind speed whose scheduled rpm and pitch are used, m/s")),
    ("--wind-speeds", dict(metavar="START:STOP:COUNT", help="turbine campbell: wind speeds along the schedule, m/s")),
]


def _add_options(p, extra_common: bool = False):
    existing = {s for a in p._actions for s in a.option_strings}
    for flag, kw in _OPTIONS:
        if flag not in existing:
            p.add_argument(flag, **kw)
    if extra_common:
        p.add_argument("--model", help="model name (turbine)")
        p.add_argument("--rotor-speed", type=float, help="rotor speed, rad/s")
        p.add_argument("--rpm", type=float, help="rotor speed, rpm")
        p.add_argument("--blade-stiffness-factors", type=float, nargs="+", metavar="F",
                       help="turbine: bending stiffness factor per blade, three values")
        p.add_argument("--json", action="store_true", help="print JSON (the only output format)")


def model_from_args(args, rpm_override: bool = True) -> TurbineModel:
    """TurbineModel from the parsed CLI options (module docstring)."""
    rpm = None
    if getattr(args, "rotor_speed", None) is not None or getattr(args, "rpm", None) is not None:
        require(not (args.rotor_speed is not None and args.rpm is not None),
                "give either --rotor-speed or --rpm, not both")
        rpm = args.rpm if args.rpm is not None else args.rotor_speed * 30.0 / math.pi
    kw = dict(shear_exponent=args.shear_exponent, yaw_error=args.yaw_error, ice_mass=args.ice_mass,
              gravity=args.gravity, aero=args.aero, tilt=args.tilt, dynamic_stall=args.dynamic_stall)
    if getattr(args, "blade_stiffness_factors", None) is not None:
        kw["blade_stiffness_factors"] = tuple(args.blade_stiffness_factors)
    if args.pitch_offsets is not None:
        kw["pitch_offsets"] = tuple(args.pitch_offsets)
    if args.operating_point is not None:
        require(rpm is None and args.pitch is None,
                "--operating-point takes rpm and pitch from the schedule; do not give --rpm/--rotor-speed/--pitch")
        require(args.wind_speed is None or args.wind_speed == args.operating_point,
                "give either --wind-speed or --operating-point (or the same value)")
        return TurbineModel.operating_point(args.operating_point, **kw)
    require(args.wind_speed is not None, "--model turbine needs --wind-speed WS (m/s) or --operating-point WS")
    return TurbineModel(wind_speed=args.wind_speed, rpm=rpm if rpm_override else None, pitch=args.pitch, **kw)


@dataclass(frozen=True)
class RotorSpeedSweep:
    """Picklable ``rotor speed (rad/s) -> PeriodicSystem`` at fixed wind speed and pitch."""

    template: TurbineModel

    def __call__(self, rotor_speed: float):
        return dataclasses.replace(self.template, rpm=float(rotor_speed) * 30.0 / math.pi).system()


#: Magnus steps per period for the Floquet methods when --n-steps is not given: the automatic count
#: (2048, set by the fast Oye states) changes the eigenvalues by < 1e-7 relative against 256
#: (benchmarks/bench_turbine_aeroelastic.py), at an eighth of the cost.
DEFAULT_FLOQUET_STEPS = 256


def _options(args) -> dict:
    from engine.cli.main import _analysis_options
    opts = _analysis_options(args)
    if args.method in ("floquet", "implicit-floquet") and "n_steps" not in opts:
        opts["n_steps"] = DEFAULT_FLOQUET_STEPS
    return opts


@dataclass(frozen=True)
class TurbineSource:
    """``--model turbine`` for :data:`engine.cli.main.MODEL_SOURCES`."""

    name: str = "turbine"

    def add_arguments(self, p):
        _add_options(p)

    def _check(self, args):
        require(getattr(args, "model", None) == "turbine", "this source needs --model turbine")

    def system_factory(self, args):
        self._check(args)
        template = model_from_args(args)
        return RotorSpeedSweep(template), template.rotor_speed

    def analyze(self, args):
        """Single-point modal analysis (``modes``/``spectrum``); the system carries the turbine's
        labelling hooks (energy-weighted labels, aero lag modes)."""
        from engine.methods.registry import PERIODIC_METHODS, analyze
        self._check(args)
        model = model_from_args(args)
        if args.method in PERIODIC_METHODS:
            require(model.rotor_speed > 0, f"--rpm must be > 0 for method {args.method!r} (a rotor period is needed)")
        return analyze(model.system(), method=args.method, **_options(args))

    def campbell(self, args):
        """``--wind-speeds START:STOP:COUNT``: sweep along the schedule (else None: rotor-speed sweep)."""
        from engine.sweep.campbell import campbell_sweep
        from engine.cli.main import _executor, parse_range
        self._check(args)
        if getattr(args, "wind_speeds", None) is None:
            return None
        require(args.rotor_speeds is None and args.rpms is None,
                "give either --wind-speeds or --rotor-speeds/--rpms")
        require(args.rpm is None and args.rotor_speed is None and args.pitch is None and args.operating_point is None,
                "--wind-speeds takes rpm and pitch from the schedule; do not give --rpm/--pitch/--operating-point")
        values = parse_range(args.wind_speeds, "--wind-speeds")
        template = model_from_args_template(args)
        for v in values:       # validate every point before the sweep (unknown operating points)
            WindSpeedSweep(template).model(float(v))
        with _executor(args) as executor:
            sweep = campbell_sweep(WindSpeedSweep(template), values, args.method, parameter="wind_speed",
                                   executor=executor, **_options(args))
        return sweep


def model_from_args_template(args) -> TurbineModel:
    """Template model for sweeps: every option except the operating point (placeholder 11.4 m/s)."""
    ns = argparse.Namespace(**vars(args))
    ns.wind_speed, ns.operating_point, ns.rpm, ns.rotor_speed, ns.pitch = 11.4, None, None, None, None
    return model_from_args(ns, rpm_override=False)


def cmd_steady(args) -> dict:
    """The ``steady`` document: thrust, torque, power, blade-tip deflections."""
    require(args.model == "turbine", f"steady needs --model turbine, got {args.model!r}")
    model = model_from_args(args)
    doc = {"model": "turbine", "isotropic": bool(model.is_isotropic)}
    doc.update({k: v for k, v in model.steady().to_dict().items()})
    for k, v in list(doc.items()):
        if isinstance(v, float) and not math.isfinite(v):
            doc[k] = None
    return doc


def register(subparsers):
    """Add the ``steady`` subcommand (engine.cli.main.EXTRA_COMMANDS)."""
    p = subparsers.add_parser("steady", help="steady state of the aeroelastic turbine (thrust, torque, power, tip deflections)")
    _add_options(p, extra_common=True)
    p.set_defaults(func=cmd_steady)
