"""``python -m engine spectrum``: harmonic spectrum of one periodic mode shape (CLI.md ``spectrum``)."""
from __future__ import annotations

from engine.cli.analysis import parse, single_point
from engine.core.validation import require

__all__ = ["run", "spectrum_json"]


def spectrum_json(result, index: int, max_harmonic: int = 12) -> dict:
    """The ``spectrum`` document of CLI.md for mode ``index``: the engine's
    :class:`~engine.modal.spectrum.ModeSpectrum` (harmonics j, response frequencies
    (omega_k + j Omega)/(2 pi), amplitude and phase per position coordinate, physical and
    multi-blade, whirl of each blade harmonic), formatted."""
    n_modes = len(result.modes)
    require(0 <= index < n_modes, f"--mode must be in [0, {n_modes - 1}] (index into the modes list), got {index}")
    require(max_harmonic >= 0, f"--max-harmonic must be >= 0, got {max_harmonic}")
    sp = result.spectrum(index, max_harmonic)
    coords = {}
    for c in sp.physical + sp.multiblade:
        coords.setdefault(c.name, {"amplitude": c.amplitude, "phase": c.phase})
    doc = {"model": result.model, "method": result.method, "rotor_speed": result.rotor_speed,
           "isotropic": bool(result.isotropic), "mode": index, "label": sp.label,
           "frequency_hz": sp.frequency_hz, "harmonics": [int(j) for j in sp.harmonics],
           "response_frequency_hz": sp.response_frequency_hz, "coordinates": coords}
    if sp.whirl:
        doc["whirl"] = {local: list(letters) for local, letters in sp.whirl.items()}
    return doc


def _options(p, model):
    p.add_argument("--mode", type=int, required=True, help="index into the modes list")
    p.add_argument("--max-harmonic", type=int, default=12, help="largest |j| reported (default 12)")


def run(argv) -> dict:
    args = parse("python -m engine spectrum", "harmonic spectrum of one periodic mode shape", argv, _options)
    return spectrum_json(single_point(args), args.mode, args.max_harmonic)
