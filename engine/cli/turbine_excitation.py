"""``python -m engine identify --model turbine``: the simulated record of the aeroelastic turbine.

Glue between the ``identify`` command (:mod:`engine.cli.identify`) and
:func:`engine.sysid.turbine_excitation.simulate_turbine`; it only parses options and calls the public API.

::

    python -m engine identify --model turbine --operating-point 11.4 --no-gravity --no-tilt \\
        --excitation tower-ss --method pfa-cpp --rank 16 --json

Options (besides the turbine's model options, generated from the model):

- ``--excitation tower-ss|tower-fa|edge|flap``: a force on the tower top (side-side / fore-aft)
  or at the tip of blade 1 (edgewise / flapwise), amplitude ``1e4 N * --excitation-scale``;
- ``--excitation-frequency HZ``: default the model's uncoupled structural frequency of the excited
  component (1st tower side-side / fore-aft bending, 1st blade edge / flap mode at standstill), a
  near-resonant excitation that needs no modal analysis;
- ``--excitation-revs REVS`` (default 2) of excitation, then ``--decay-revs`` (default 2 for the
  turbine) of free decay; ``--start`` (default 0.5 for the turbine) and ``--record`` select the
  analysed part of the free decay;
- ``--blade-coordinate edge1|flap1|flap2``: the blade signals recorded (default edge1).
"""
from __future__ import annotations

import math

from engine.core.validation import check_choice, check_nonnegative, check_positive, require

__all__ = ["EXCITATIONS", "add_arguments", "turbine_record", "reject_turbine_options"]

#: name -> (force name, structural frequency used as the default excitation frequency)
EXCITATIONS = {
    "tower-ss": ("tower_top_ss", "tower_ss"),
    "tower-fa": ("tower_top_fa", "tower_fa"),
    "edge": ("tip_edge_1", "edge"),
    "flap": ("tip_flap_1", "flap"),
}
DEFAULT_FORCE = 1e4            # N
DEFAULT_EXCITATION_REVS = 2.0
DEFAULT_DECAY_REVS = 2.0
DEFAULT_START_REVS = 0.5       # skip the heavily damped flap and aero lag transients
TURBINE_ONLY = ("excitation", "excitation_frequency", "excitation_revs")


def add_arguments(p) -> None:
    """Add the excitation options to the ``identify`` parser (the turbine's model options are
    generated from the model, :mod:`engine.cli.options`)."""
    g = p.add_argument_group("turbine excitation (--model turbine)")
    g.add_argument("--excitation", help="turbine: force on " + ", ".join(EXCITATIONS) + " (default tower-ss)")
    g.add_argument("--excitation-frequency", type=float, metavar="HZ",
                   help="turbine: excitation frequency, Hz (default: the excited component's structural frequency)")
    g.add_argument("--excitation-revs", type=float, metavar="REVS",
                   help="turbine: revolutions of excitation before the free decay "
                        f"(default {DEFAULT_EXCITATION_REVS:g})")


def reject_turbine_options(args) -> None:
    """InputError if a turbine-only option is given with another model or a CSV file."""
    given = [o for o in TURBINE_ONLY if getattr(args, o, None) not in (None, [])]
    flags = ", ".join("--" + o.replace("_", "-") for o in given)
    require(not given, f"{flags} {'is' if len(given) == 1 else 'are'} only used with --model turbine")


def _default_frequency(model, component: str) -> float:
    b = model.structure.basis
    if component.startswith("tower_"):
        return float(b.tower_modes[component.split("_")[1]].frequencies_hz[0])
    return float(b.blade_frequencies_hz[0 if component == "flap" else 1])


def turbine_record(args, decay_revs=None):
    """``(record, source)`` for ``identify --model turbine``: the analysed part of the simulated
    free decay and the JSON source description (model, operating point, excitation)."""
    from engine.cli.options import model_from_args
    from engine.sysid.turbine_excitation import TurbineExcitation, simulate_turbine
    require(args.nonlinear_damping is None and args.nonlinear_stiffness is None,
            "--nonlinear-damping and --nonlinear-stiffness are only defined for --model edgewise")
    for opt in ("blades", "azimuth", "rotor_speed_column"):
        require(getattr(args, opt) in (None, []), f"--{opt.replace('_', '-')} is only used with --csv")
    name = check_choice("--excitation", args.excitation or "tower-ss", EXCITATIONS)
    force, component = EXCITATIONS[name]
    scale = args.excitation_scale
    require(math.isfinite(scale), f"--excitation-scale must be a finite number, got {scale!r}")
    coordinate = "edge1" if args.blade_coordinate == "blade" else args.blade_coordinate
    model = model_from_args("turbine", args)
    freq = (_default_frequency(model, component) if args.excitation_frequency is None
            else check_nonnegative("--excitation-frequency", args.excitation_frequency, "Hz"))
    revs = DEFAULT_EXCITATION_REVS if args.excitation_revs is None else check_positive(
        "--excitation-revs", args.excitation_revs, "revolutions")
    decay = DEFAULT_DECAY_REVS if decay_revs is None else check_positive("--decay-revs", decay_revs, "revolutions")
    from engine.sysid.simulate import check_record_size
    from engine.sysid.turbine_excitation import check_excitation_frequency
    spr = check_record_size(revs, decay, args.samples_per_rev, "--decay-revs", "--samples-per-rev")
    if args.excitation_frequency is not None:
        check_excitation_frequency(freq, model.rotor_speed, spr)
    exc = TurbineExcitation({force: DEFAULT_FORCE}, freq, revolutions=revs, scale=scale)
    sim = simulate_turbine(model, exc, decay_revolutions=decay, samples_per_revolution=args.samples_per_rev,
                           blade_coordinate=coordinate, noise=check_nonnegative("--noise", args.noise),
                           seed=args.seed)
    start = DEFAULT_START_REVS if args.start is None else check_nonnegative("--start", args.start, "revolutions")
    record_revs = None if args.record is None else check_positive("--record", args.record, "revolutions")
    source = {"model": "turbine", "rotor_speed": model.rotor_speed, "operating_point": model.parameters(),
              "excitation": {"name": name, "force": force, "amplitude_n": DEFAULT_FORCE * scale,
                             "frequency_hz": freq, "revolutions": revs, "decay_revolutions": decay,
                             "start_revolutions": start}}
    return sim.free_decay(record_revs, start), source
