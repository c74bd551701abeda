"""``python -m engine response``: frequency response (harmonic transfer function) of a periodic system.

``python -m engine response --model flapwise --blade-stiffness-factors 1.1 0.95 0.95 --rotor-speed 1.4
--input tilt --output tilt --output theta_1 --frequencies 0.2:2.3:2101 [--harmonics N] --json``

- ``--input NAME`` (repeatable, summed): a unit harmonic generalised force (N or N m) on a position
  coordinate of the model (flapwise ``theta_1..3``, ``tilt``, ``yaw``; edgewise ``theta_1..3``,
  ``tower``; turbine ``flap1_1`` (first flap mode of blade 1), ``tower_fa1``, ``tower_ss1``, ...), or
  for the turbine a unit point force in N: ``tower_top_fa``, ``tower_top_ss``, ``tip_flap_j``,
  ``tip_edge_j`` (engine.sysid.turbine_excitation);
- ``--output NAME`` (repeatable): any state (``tilt``, ``theta_1``, ``tilt_dot``) or multi-blade
  coordinate (``flap:a1``);
- ``--frequencies START:STOP:COUNT`` excitation frequencies in Hz;
- ``--harmonics N`` truncation of the harmonic expansion (response harmonics |j| <= N; default: the
  largest N <= 12 that keeps the hypermatrix small); ``--method`` the modal analysis that labels the
  peaks (default floquet).

The document (CLI.md ``response``): ``frequencies_hz``, ``rotor_speed``, ``outputs`` (coordinate,
rms per frequency, harmonics j, amplitude and phase_deg per frequency and j), ``peaks`` (local maxima
of each output's RMS attributed to a mode and harmonic: ``"0.41 Hz = 1st FW flap - 2P"``) and
``resonances`` (every excited modal frequency and side band in the range).
"""
from __future__ import annotations

from engine.cli import options
from engine.cli.analysis import check_method, model_name, parse
from engine.core.validation import require

__all__ = ["run", "response_json"]


def _options(p, model):
    p.add_argument("--input", action="append", metavar="COORD", required=True,
                   help="unit harmonic generalised force on this coordinate (N or N m; repeatable, summed); "
                        "turbine also: tower_top_fa, tower_top_ss, tip_flap_J, tip_edge_J point forces (N)")
    p.add_argument("--output", action="append", metavar="COORD", required=True,
                   help="output coordinate: any state or multi-blade coordinate (repeatable)")
    p.add_argument("--frequencies", required=True, metavar="START:STOP:COUNT",
                   help="excitation frequencies, Hz")


def response_json(result) -> dict:
    """The ``response`` document of a :class:`~engine.methods.frequency_response.FrequencyResponse`."""
    harmonics = [int(j) for j in result.harmonics]
    outputs = [{"coordinate": o.coordinate, "rms": o.rms, "harmonics": harmonics,
                "amplitude": o.amplitude, "phase_deg": o.phase_deg} for o in result.outputs]

    def resonance(r):
        return {"frequency_hz": r.frequency_hz, "label": r.label, "mode": r.mode_index, "harmonic": r.harmonic,
                "sign": r.sign, "damping_ratio": r.damping_ratio, "side_band": r.is_side_band,
                "expression": r.expression, "text": r.text, "weight": r.weight}

    peaks = [{"coordinate": p.coordinate, "frequency_hz": p.frequency_hz, "rms": p.rms, "label": p.label,
              "mode": p.mode_index, "harmonic": p.harmonic, "sign": p.resonance.sign,
              "resonance_frequency_hz": p.resonance.frequency_hz, "expression": p.resonance.expression,
              "detuning_half_bandwidths": p.detuning_half_bandwidths, "text": p.text, "unique": p.unique,
              "alternatives": [{"label": a.resonance.label, "mode": a.resonance.mode_index,
                                "harmonic": a.resonance.harmonic, "sign": a.resonance.sign,
                                "resonance_frequency_hz": a.resonance.frequency_hz,
                                "expression": a.resonance.expression,
                                "detuning_half_bandwidths": a.detuning_half_bandwidths} for a in p.alternatives]}
             for p in result.peaks]
    doc = {"model": result.model, "method": result.method, "rotor_speed": result.rotor_speed,
           "isotropic": result.isotropic, "inputs": list(result.inputs),
           "n_harmonics": result.n_harmonics, "hypermatrix_size": result.hypermatrix_size,
           "eigenvector_condition": result.condition,
           "frequencies_hz": result.frequencies_hz, "harmonics": harmonics, "outputs": outputs,
           "peaks": peaks, "resonances": [resonance(r) for r in result.resonances]}
    if result.message:
        doc["message"] = result.message
    return doc


def run(argv) -> dict:
    args = parse("python -m engine response", "frequency response (harmonic transfer function)", argv, _options)
    require(args.source != "lin", "response needs --model (OpenFAST .lin files carry no input matrix here)")
    name = model_name(args)
    check_method(args)
    from engine.methods.frequency_response import frequency_grid
    frequencies = frequency_grid(*options.range_parts(args.frequencies, "--frequencies"))
    from engine.methods.forced_response import check_harmonics
    n_harmonics = check_harmonics(args.harmonics)
    if args.method != "hill":
        args.harmonics = None  # the expansion's, not the modal method's
    opts = options.analysis_options(args)
    model = options.model_from_args(name, args)
    from engine.cli.analysis import check_rotor_speed
    check_rotor_speed(args.method, float(model.rotor_speed))
    from engine.sysid.model_response import model_frequency_response
    result = model_frequency_response(model, args.input, args.output, frequencies, n_harmonics=n_harmonics,
                                      method=args.method, **opts)
    return response_json(result)
