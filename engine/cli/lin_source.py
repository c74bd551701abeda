"""Command-line source for OpenFAST linearisation files (CLI.md: ``--lin FILE [FILE ...]``).

Plugged into :data:`engine.cli.main.MODEL_SOURCES`: selected when ``--lin`` or ``--lin-dir`` is given
(instead of ``--model``). ``modes --lin FILES --method mbc-average|floquet|...``;
``campbell --lin-dir DIR`` (one operating point per ``<case>.<k>.lin`` group or sub-directory);
``--lin-harmonics H`` sets the harmonics of the azimuth fit for the periodic methods.
Bad files raise :class:`InputError` (exit code 2).
"""
from __future__ import annotations

import warnings
from dataclasses import dataclass

from engine.core.validation import InputError, require
from engine.models.openfast_lin.campbell import lin_campbell
from engine.models.openfast_lin.lin_set import load_lin_set
from engine.models.openfast_lin.modes import LIN_METHODS, lin_modes
from engine.models.openfast_lin.periodic import AzimuthSamplingWarning

__all__ = ["OpenFastSource"]


def _check(args):
    require(getattr(args, "model", None) is None, "give either --model or --lin/--lin-dir, not both")
    require(args.blade_stiffness_factors is None, "--blade-stiffness-factors does not apply to --lin files")
    require(args.rotor_speed is None and args.rpm is None,
            "the rotor speed comes from the .lin files; do not give --rotor-speed/--rpm with --lin")
    require(args.method in LIN_METHODS, f"unknown method {args.method!r} for --lin files; choose one of "
                                        f"{', '.join(LIN_METHODS)}")


def _run(fn, *a, **kw):
    """Azimuth-sampling warnings are part of the result's message, not stderr noise."""
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always", AzimuthSamplingWarning)
        out = fn(*a, **kw)
    notes = [str(w.message) for w in caught if issubclass(w.category, AzimuthSamplingWarning)]
    return out, notes


@dataclass(frozen=True)
class OpenFastSource:
    name: str = "openfast"
    extra_methods: tuple = ("mbc-average",)

    def add_arguments(self, p):
        if any("--lin" in a.option_strings for a in p._actions):
            return
        p.add_argument("--lin", nargs="+", metavar="FILE", help="OpenFAST .lin files of one operating point")
        p.add_argument("--lin-dir", metavar="DIR", help="campbell: directory of .lin sets (one per operating point)")
        p.add_argument("--lin-harmonics", type=int, metavar="H",
                       help="--lin with periodic methods: harmonics of the azimuth fit (default: what the files support)")

    def selected(self, args) -> bool:
        return bool(getattr(args, "lin", None) or getattr(args, "lin_dir", None))

    def system_factory(self, args):  # pragma: no cover - analyze/campbell are used instead
        raise InputError("--lin files define one operating point; use modes or campbell --lin-dir")

    def _kwargs(self, args):
        kw = {}
        if args.lin_harmonics is not None:
            kw["fit_harmonics"] = args.lin_harmonics
        if getattr(args, "n_steps", None) is not None:
            require(args.method in ("floquet", "implicit-floquet"), "--n-steps applies to the floquet methods only")
            kw["n_steps"] = args.n_steps
        if getattr(args, "harmonics", None) is not None:
            require(args.method == "hill", "--harmonics applies to --method hill only")
            kw["n_harmonics"] = args.harmonics
        return kw

    def analyze(self, args):
        _check(args)
        require(args.lin, "--lin-dir is for campbell; give the files of one operating point with --lin")
        linset = load_lin_set(args.lin)
        result, notes = _run(lin_modes, linset, args.method, **self._kwargs(args))
        if notes:
            from dataclasses import replace
            result = replace(result, message="; ".join(([result.message] if result.message else []) + notes))
        return result

    def campbell(self, args):
        _check(args)
        require(args.lin_dir is not None, "campbell with OpenFAST files needs --lin-dir DIR")
        require(not args.lin, "give --lin-dir (a directory of operating points), not --lin, to campbell")
        require(getattr(args, "rotor_speeds", None) is None and getattr(args, "rpms", None) is None,
                "the operating points come from --lin-dir; do not give --rotor-speeds/--rpms")
        sweep, _ = _run(lin_campbell, args.lin_dir, args.method, **self._kwargs(args))
        return sweep

