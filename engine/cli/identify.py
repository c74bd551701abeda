"""``python -m engine identify``: modal identification from simulated or measured signals.

Sources of the signals:

- ``--model edgewise|flapwise`` (with the model's options, generated from its declarations as for
  ``modes``): the model is simulated with the excitation protocol of MODELS.md section 2
  (``f0 cos(3 psi)`` for 16 revolutions, then free decay), optionally with the edgewise model's
  cubic damping (``--nonlinear-damping GT GB``) and stiffness (``--nonlinear-stiffness DT DB``),
  ``--excitation-scale S`` and measurement noise ``--noise SIGMA`` (standard deviation relative
  to each signal's RMS over the free decay, seeded by ``--seed``);
- ``--model turbine``: the aeroelastic turbine linearised about its steady state, excited by a
  tower-top or blade-tip force (``--excitation tower-ss|tower-fa|edge|flap``, options in
  :mod:`engine.cli.turbine_excitation`);
- ``--csv FILE --blades C1 C2 C3 [--tower COL ...]`` with ``--rotor-speed R`` (rad/s),
  ``--azimuth COL`` or ``--rotor-speed-column COL``.

Output ``{"modes": [{"frequency_hz", "damping_ratio", "sigma", "amplitudes": {signal: amplitude},
...}], "singular_values": [...]}`` (modes sorted by frequency, one per conjugate pair) and with
``--window REVS`` also ``"windows": [{"start_rev": x, "modes": [...]}, ...]`` in time order and the
associated ``"tracks"``; with ``--stabilisation MAXRANK`` also ``"stabilisation": [{"rank",
"frequency_hz", "damping_ratio", "sigma", "amplitude", "stable"}, ...]``. Every mode also carries
``label``, ``whirl_amplitudes`` (``q:S``, ``q:BW``, ``q:FW``, inertial signals) and
``harmonic_index``. The CLI only parses arguments, calls the public API and builds JSON.
"""
from __future__ import annotations

import argparse
import math
from dataclasses import replace

from engine.cli import options
from engine.cli.turbine_excitation import add_arguments as add_excitation_arguments, reject_turbine_options
from engine.core.validation import InputError, check_nonnegative, check_positive, require

__all__ = ["run", "build_parser", "cmd_identify", "identify_json"]

#: identification methods (engine.sysid.identify.IDENTIFICATION_METHODS; listed here for --help)
_METHODS_HELP = "pfa, pfa-cpp, pfa-lti"


#: models identify can simulate
SIMULATED = ("edgewise", "flapwise", "turbine")


def build_parser(argv) -> options.CliParser:
    """The ``identify`` parser; with ``--model NAME`` also that model's generated options."""
    first = options.preparse(argv, lin=False)
    p = options.CliParser(prog="python -m engine identify",
                          description="identify modes from a simulated or measured free decay")
    src = p.add_argument_group("signal source")
    src.add_argument("--model", help="simulate a model: edgewise, flapwise, turbine")
    src.add_argument("--csv", metavar="FILE", help="measured signals (time column plus named channels)")
    p.add_argument("--method", default="pfa-cpp", help="identification: " + _METHODS_HELP)
    p.add_argument("--rank", type=int, default=8, help="rank r of the projected transition matrix (default 8)")
    p.add_argument("--window", type=float, metavar="REVS", help="moving window length, revolutions")
    p.add_argument("--step", type=float, metavar="REVS", help="moving window step, revolutions (default window/4)")
    p.add_argument("--record", type=float, metavar="REVS",
                   help="analyse only the first REVS revolutions of the free decay (default: all of it)")
    p.add_argument("--start", type=float, metavar="REVS",
                   help="skip REVS revolutions at the start of the free decay (default 0; turbine 0.5)")
    p.add_argument("--block-rows", type=int, help="samples per Hankel column (default automatic)")
    p.add_argument("--stabilisation", type=int, metavar="MAXRANK",
                   help="also output stabilisation data for ranks 2, 4, ..., MAXRANK")
    sim = p.add_argument_group("simulation (--model)")
    simulated = first.model in SIMULATED
    if not simulated:
        p.add_argument("--rotor-speed", type=float, help="--csv: rotor speed, rad/s")
        p.add_argument("--rpm", type=float, help=argparse.SUPPRESS)
    sim.add_argument("--nonlinear-damping", type=float, nargs=2, metavar=("GT", "GB"),
                     help="edgewise cubic damping factors g_t, g_b")
    sim.add_argument("--nonlinear-stiffness", type=float, nargs=2, metavar=("DT", "DB"),
                     help="edgewise cubic stiffness factors d_t, d_b")
    sim.add_argument("--excitation-scale", type=float, default=1.0, help="factor on the excitation f0")
    sim.add_argument("--noise", type=float, default=0.0,
                     help="measurement noise, standard deviation relative to each signal's RMS")
    sim.add_argument("--seed", type=int, default=0, help="seed of the noise generator")
    sim.add_argument("--decay-revs", type=float, help="free decay simulated, revolutions (default 16; turbine 2)")
    sim.add_argument("--samples-per-rev", type=int, default=64, help="samples per revolution (default 64)")
    csvg = p.add_argument_group("measured signals (--csv)")
    csvg.add_argument("--blades", nargs="+", metavar="COL", help="blade 1..B columns")
    csvg.add_argument("--tower", nargs="+", default=[], metavar="COL", help="inertial (tower) columns")
    csvg.add_argument("--time-column", default="time", help="time column in s (default 'time')")
    csvg.add_argument("--azimuth", metavar="COL", help="blade-1 azimuth column")
    csvg.add_argument("--azimuth-unit", default="rad", help="rad or deg")
    csvg.add_argument("--rotor-speed-column", metavar="COL", help="rotor speed column, rad/s")
    csvg.add_argument("--initial-azimuth", type=float, default=0.0, help="blade-1 azimuth at the first sample, rad")
    csvg.add_argument("--blade-coordinate", default="blade",
                      help="name of the blade coordinate in whirl amplitudes and labels (e.g. edge, flap)")
    add_excitation_arguments(p)
    if simulated:  # the model's options, generated from its declarations
        extras = options.model_extras(first.model)
        if extras is not None:
            extras.add_options(p)
        options.add_model_options(p, options.model_class(first.model))
    p.add_argument("--json", action="store_true", help="print JSON (the only output format)")
    return p


def run(argv) -> dict:
    return cmd_identify(build_parser(argv).parse_args(argv))


def _simulated_record(args):
    name = args.model
    if name == "turbine":
        from engine.cli.turbine_excitation import turbine_record
        return turbine_record(args, args.decay_revs)
    require(name in ("edgewise", "flapwise"),
            f"unknown model {name!r} for identify; choose edgewise, flapwise, turbine")
    reject_turbine_options(args)
    require(args.blade_coordinate == "blade", "--blade-coordinate is only used with --csv")
    for opt in ("blades", "azimuth", "rotor_speed_column"):
        require(getattr(args, opt) in (None, []), f"--{opt.replace('_', '-')} is only used with --csv")
    scale = args.excitation_scale
    require(math.isfinite(scale), f"--excitation-scale must be a finite number, got {scale!r}")
    noise = check_nonnegative("--noise", args.noise)
    decay = check_positive("--decay-revs", 16.0 if args.decay_revs is None else args.decay_revs, "revolutions")
    from engine.sysid.simulate import EDGEWISE_PROTOCOL, FLAPWISE_PROTOCOL, check_record_size
    check_record_size((EDGEWISE_PROTOCOL if name == "edgewise" else FLAPWISE_PROTOCOL).revolutions, decay,
                      args.samples_per_rev, "--decay-revs", "--samples-per-rev")
    common = dict(decay_revolutions=decay, samples_per_revolution=args.samples_per_rev, noise=noise,
                  seed=args.seed)
    from engine.sysid.simulate import simulate_edgewise, simulate_flapwise
    if name == "edgewise":
        for option, names in (("nonlinear_damping", ("g_t", "g_b")), ("nonlinear_stiffness", ("d_t", "d_b"))):
            pair = getattr(args, option)
            if pair is not None:
                require(all(getattr(args, n) is None for n in names),
                        f"give either --{option.replace('_', '-')} or --{names[0].replace('_', '-')}/"
                        f"--{names[1].replace('_', '-')}")
                for n, v in zip(names, pair):
                    setattr(args, n, v)
        model = options.model_from_args(name, args)
        om = model.rotor_speed
        exc = replace(EDGEWISE_PROTOCOL, scale=scale)
        sim = simulate_edgewise(model, rotor_speed=om, excitation=exc, **common)
    else:
        require(args.nonlinear_damping is None and args.nonlinear_stiffness is None,
                "--nonlinear-damping and --nonlinear-stiffness are only defined for --model edgewise")
        given = [getattr(args, d) for d in options.ROTOR_SPEED_DESTS]
        require(given.count(None) == 1, "--model flapwise needs exactly one of --rotor-speed (rad/s) or --rpm")
        model = options.model_from_args(name, args)
        om = check_positive("rotor speed", model.rotor_speed, "rad/s")
        exc = replace(FLAPWISE_PROTOCOL, scale=scale)
        sim = simulate_flapwise(model, rotor_speed=om, excitation=exc, **common)
    start = check_nonnegative("--start", args.start or 0.0, "revolutions")
    revs = None if args.record is None else check_positive("--record", args.record, "revolutions")
    return sim.free_decay(revs, start), {"model": name, "rotor_speed": om}


def _csv_record(args):
    require(args.model is None, "give either --model or --csv, not both")
    require(args.nonlinear_damping is None and args.nonlinear_stiffness is None and args.noise == 0,
            "--nonlinear-damping, --nonlinear-stiffness and --noise are only used with --model")
    require(args.rpm is None, "--rpm is not used with --csv (give --rotor-speed in rad/s)")
    reject_turbine_options(args)
    from engine.sysid.signals_csv import ColumnMapping, read_signals_csv
    mapping = ColumnMapping(blades=tuple(args.blades or ()), tower=tuple(args.tower or ()),
                            time=args.time_column, azimuth=args.azimuth, azimuth_unit=args.azimuth_unit,
                            rotor_speed_column=args.rotor_speed_column, rotor_speed=args.rotor_speed,
                            initial_azimuth=args.initial_azimuth, blade_coordinate=args.blade_coordinate)
    rec = read_signals_csv(args.csv, mapping)
    spr = rec.samples_per_revolution
    start = int(round(check_nonnegative("--start", args.start or 0.0, "revolutions") * spr))
    stop = rec.n_samples if args.record is None else start + int(round(
        check_positive("--record", args.record, "revolutions") * spr))
    require(stop <= rec.n_samples and stop - start >= 2,
            f"the CSV record has {rec.duration_revolutions:.4g} revolutions; --start/--record ask for more")
    return rec.slice(start, stop), {"csv": str(args.csv), "rotor_speed": rec.rotor_speed}


def identify_json(result, windows=None) -> dict:
    """JSON document of an identification (and optional moving-window analysis)."""
    doc = result.to_dict()
    doc["signals"] = list(result.analysed.names)
    if windows is not None:
        doc["window_revolutions"] = windows.window_revolutions
        doc["step_revolutions"] = windows.step_revolutions
        doc["windows"] = windows.to_dict()
        doc["tracks"] = [{"frequency_hz": t.frequency_hz, "damping_ratio": t.damping_ratio,
                          "sigma": t.sigma, "amplitude": t.amplitude}
                         for t in windows.tracks]
    return doc


def cmd_identify(args) -> dict:
    """Run ``identify`` for parsed arguments; returns the JSON document."""
    from engine.sysid.identify import IDENTIFICATION_METHODS, identify
    from engine.sysid.pfa import check_rank
    from engine.sysid.stabilisation import MAX_RANKS
    require((args.model is None) != (args.csv is None), "give a signal source: --model NAME or --csv FILE")
    require(args.method in IDENTIFICATION_METHODS,
            f"unknown method {args.method!r}; choose one of {', '.join(IDENTIFICATION_METHODS)}")
    require(args.rank is not None and args.rank >= 1, f"--rank must be an integer >= 1, got {args.rank!r}")
    if args.block_rows is not None:
        require(args.block_rows >= 1, f"--block-rows must be >= 1, got {args.block_rows}")
    if args.stabilisation is not None:
        require(2 <= args.stabilisation <= 2 * MAX_RANKS,
                f"--stabilisation MAXRANK must be in [2, {2 * MAX_RANKS}], got {args.stabilisation}")
    record, source = _simulated_record(args) if args.model is not None else _csv_record(args)
    if args.stabilisation is not None:  # before any identification: the record must support MAXRANK
        check_rank(record, args.stabilisation, IDENTIFICATION_METHODS[args.method][1], args.block_rows)
    result = identify(record, args.method, args.rank, args.block_rows)
    windows = None
    if args.window is not None:
        from engine.sysid.moving_window import moving_window_analysis
        windows = moving_window_analysis(record, check_positive("--window", args.window, "revolutions"),
                                         method=args.method, rank=args.rank, step_revolutions=args.step,
                                         block_rows=args.block_rows)
    elif args.step is not None:
        raise InputError("--step needs --window")
    doc = {**source, "record_revolutions": record.duration_revolutions, **identify_json(result, windows)}
    if args.stabilisation is not None:
        from engine.sysid.stabilisation import stabilisation_diagram
        stab = stabilisation_diagram(record, range(2, args.stabilisation + 1, 2), method=args.method,
                                     block_rows=args.block_rows)
        doc["stabilisation"] = stab.to_dict()["points"]
    return doc
