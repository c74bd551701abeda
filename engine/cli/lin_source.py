"""OpenFAST linearisation files as the source of ``modes``/``spectrum``/``campbell`` (CLI.md: ``--lin``).

Selected by ``--lin FILE [FILE ...]`` or ``--lin-dir DIR`` instead of ``--model``:
``modes --lin FILES --method mbc-average|floquet|...``; ``campbell --lin-dir DIR`` (one operating
point per ``<case>.<k>.lin`` group or sub-directory); ``--lin-harmonics H`` sets the harmonics of
the azimuth fit for the periodic methods. Bad files raise :class:`InputError` (exit code 2).
"""
from __future__ import annotations

import argparse
import warnings
from dataclasses import replace

from engine.core.validation import require

__all__ = ["add_options", "check", "lin_methods", "analyze_lin", "campbell_lin"]


def lin_methods() -> tuple:
    from engine.models.openfast_lin.modes import LIN_METHODS
    return tuple(LIN_METHODS)


def add_options(p) -> None:
    """Options refused with .lin files (the files define the operating point)."""
    p.add_argument("--rotor-speed", type=float, help=argparse.SUPPRESS)
    p.add_argument("--rpm", type=float, help=argparse.SUPPRESS)


def check(args) -> None:
    require(args.rotor_speed is None and args.rpm is None,
            "the rotor speed comes from the .lin files; do not give --rotor-speed/--rpm with --lin")
    methods = lin_methods()
    require(args.method in methods,
            f"unknown method {args.method!r} for --lin files; choose one of {', '.join(methods)}")


def _run(fn, *a, **kw):
    """Azimuth-sampling warnings are part of the result's message, not stderr noise."""
    from engine.models.openfast_lin.periodic import AzimuthSamplingWarning
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always", AzimuthSamplingWarning)
        out = fn(*a, **kw)
    notes = [str(w.message) for w in caught if issubclass(w.category, AzimuthSamplingWarning)]
    return out, notes


def _kwargs(args, options: dict) -> dict:
    kw = dict(options)
    if args.lin_harmonics is not None:
        kw["fit_harmonics"] = args.lin_harmonics
    return kw


def analyze_lin(args, options: dict):
    """ModalResult of the .lin set of one operating point (``--lin FILES``)."""
    from engine.models.openfast_lin.lin_set import load_lin_set
    from engine.models.openfast_lin.modes import lin_modes
    check(args)
    require(args.lin, "--lin-dir is for campbell; give the files of one operating point with --lin")
    result, notes = _run(lin_modes, load_lin_set(args.lin), args.method, **_kwargs(args, options))
    if notes:
        result = replace(result, message="; ".join(([result.message] if result.message else []) + notes))
    return result


def campbell_lin(args, options: dict):
    """CampbellResult over the operating points of ``--lin-dir DIR``."""
    from engine.models.openfast_lin.campbell import lin_campbell
    check(args)
    require(args.lin_dir is not None, "campbell with OpenFAST files needs --lin-dir DIR")
    require(not args.lin, "give --lin-dir (a directory of operating points), not --lin, to campbell")
    sweep, _ = _run(lin_campbell, args.lin_dir, args.method, **_kwargs(args, options))
    return sweep
