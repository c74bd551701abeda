"""Frequency response -> plot and table data (pure functions; the numbers are the engine's
:class:`~engine.methods.frequency_response.FrequencyResponse`, formatted only)."""
from __future__ import annotations

from typing import Optional

import numpy as np
import pandas as pd

from .plots import track_color

__all__ = ["HOVER_HARMONICS", "MARKER_MIN_WEIGHT", "curve_data", "marker_data", "peak_data", "peak_table",
           "harmonic_column", "OFF_RESONANCE", "OTHER_CANDIDATE"]

#: harmonics |j| <= this are listed in the hover of the RMS curve
HOVER_HARMONICS = 3
#: resonances whose relative weight is below this are not marked (round-off level side bands)
MARKER_MIN_WEIGHT = 1e-4


def harmonic_column(j: int) -> str:
    return f"amp_{'m' if j < 0 else 'p'}{abs(j)}"


def curve_data(result, index: int, words: Optional[dict] = None) -> dict:
    """RMS of output ``index`` over the excitation frequency, with the amplitudes |Y_j| of the
    harmonics |j| <= HOVER_HARMONICS as hover columns; ``words``: the outputs' names in words
    (coordinate name -> ``flap, blade 1``)."""
    if result is None or index >= len(result.outputs):
        return {"f": [], "rms": [], "output": [], **{harmonic_column(j): [] for j in range(-HOVER_HARMONICS,
                                                                                              HOVER_HARMONICS + 1)}}
    o = result.outputs[index]
    rms = np.asarray(o.rms, dtype=float)
    floor = max(float(np.nanmax(rms, initial=0.0)) * 1e-12, 1e-300)  # a log axis cannot show 0
    data = {"f": result.frequencies_hz, "rms": np.maximum(rms, floor),
            "output": [(words or {}).get(o.coordinate, o.coordinate)] * rms.size}
    for j in range(-HOVER_HARMONICS, HOVER_HARMONICS + 1):
        hit = np.flatnonzero(o.harmonics == j)
        data[harmonic_column(j)] = o.amplitude[:, hit[0]] if hit.size else np.zeros(rms.size)
    return data


def marker_data(result, min_weight: float = MARKER_MIN_WEIGHT) -> dict:
    """The excited modal frequencies (n = 0) and side bands in the range: x (Hz), label text, kind."""
    if result is None:
        return {"x": [], "text": [], "kind": [], "color": [], "dash": []}
    rs = [r for r in result.resonances if r.weight >= min_weight]
    return {"x": [r.frequency_hz for r in rs], "text": [r.expression for r in rs],
            "kind": ["side band" if r.is_side_band else "mode" for r in rs],
            "color": ["#d62728" if r.is_side_band else "#444444" for r in rs],
            "dash": ["dotted" if r.is_side_band else "dashed" for r in rs]}


def peak_data(result, words: Optional[dict] = None) -> dict:
    """The attributed peaks of every output: f (Hz), rms, text, output (in ``words``), color."""
    if result is None:
        return {"f": [], "rms": [], "text": [], "output": [], "color": []}
    names = [o.coordinate for o in result.outputs]
    ps = list(result.peaks)
    return {"f": [p.frequency_hz for p in ps], "rms": [p.rms for p in ps], "text": [p.text for p in ps],
            "output": [(words or {}).get(p.coordinate, p.coordinate) for p in ps],
            "color": [track_color(names.index(p.coordinate)) for p in ps]}


#: the peak table's column of the distance from the attributed resonance
OFF_RESONANCE = "off resonance (half-bandwidths)"
#: the peak table's column of the next candidate resonance
OTHER_CANDIDATE = "other candidate (half-bandwidths off)"


def peak_table(result: Optional[object], words: Optional[dict] = None) -> pd.DataFrame:
    """One row per attributed peak: the output (in ``words``), frequency, RMS, mode, harmonic, the
    attribution, its distance from the resonance in half-bandwidths and the next candidate resonance."""
    cols = ["output", "peak (Hz)", "RMS", "mode", "harmonic n", "attribution", OFF_RESONANCE, OTHER_CANDIDATE]
    if result is None:  # typed like a filled table (the page's table keeps its column formats)
        return pd.DataFrame({"output": pd.Series([], dtype=object), "peak (Hz)": pd.Series([], dtype=float),
                             "RMS": pd.Series([], dtype=object), "mode": pd.Series([], dtype=object),
                             "harmonic n": pd.Series([], dtype=int), "attribution": pd.Series([], dtype=object),
                             OFF_RESONANCE: pd.Series([], dtype=float), OTHER_CANDIDATE: pd.Series([], dtype=object)})
    return pd.DataFrame({"output": [(words or {}).get(p.coordinate, p.coordinate) for p in result.peaks],
                         "peak (Hz)": [round(p.frequency_hz, 4) for p in result.peaks],
                         "RMS": [f"{p.rms:.3e}" for p in result.peaks],
                         "mode": [p.label for p in result.peaks],
                         "harmonic n": [p.harmonic for p in result.peaks],
                         "attribution": [p.text for p in result.peaks],
                         OFF_RESONANCE: [round(p.detuning_half_bandwidths, 2) for p in result.peaks],
                         OTHER_CANDIDATE: [p.alternatives[0].text if p.alternatives else "" for p in result.peaks]},
                        columns=cols)
