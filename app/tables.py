"""Results to tables (pandas DataFrames) and CSV text: mode table, blade-harmonic whirl, Campbell data."""
from __future__ import annotations

from typing import Optional

import numpy as np
import pandas as pd

from engine.sweep.campbell import CampbellResult
from engine.modal.labels import dominant_component
from engine.modal.results import ModalResult
from engine.core.units import rad_s_to_rpm

from .plots import damping_values

__all__ = ["mode_table", "whirl_table", "campbell_frame", "campbell_csv", "dominant_components"]


def dominant_components(amplitudes: dict, n: int = 3, floor: float = 0.1) -> str:
    """The ``n`` largest normalised amplitudes above ``floor``, e.g. ``"flap:BW 1.00, yaw 0.35"``."""
    items = sorted(amplitudes.items(), key=lambda kv: -kv[1])
    return ", ".join(f"{k} {v:.2f}" for k, v in items[:n] if v >= floor) or dominant_component(amplitudes)


def mode_table(result: Optional[ModalResult], reference: Optional[ModalResult] = None,
               matches: Optional[dict] = None) -> pd.DataFrame:
    """One row per mode: label, frequency (Hz), damping ratio (%), log decrement, dominant
    components; with an isotropic ``reference`` and ``matches`` (mode index -> reference index),
    also the change of frequency (Hz) and damping ratio (percentage points) caused by anisotropy."""
    cols = ["mode", "frequency (Hz)", "damping ratio (%)", "log decrement", "dominant components"]
    if result is None:
        return pd.DataFrame(columns=cols)
    rows = []
    for k, m in enumerate(result.modes):
        row = {"mode": m.label, "frequency (Hz)": m.frequency_hz, "damping ratio (%)": 100 * m.damping_ratio,
               "log decrement": m.log_decrement, "dominant components": dominant_components(m.amplitudes)}
        if reference is not None:
            r = (matches or {}).get(k)
            if r is not None:
                ref = reference.modes[r]
                row["Δ frequency vs isotropic (Hz)"] = m.frequency_hz - ref.frequency_hz
                row["Δ damping vs isotropic (%-pt)"] = 100 * (m.damping_ratio - ref.damping_ratio)
            else:
                row["Δ frequency vs isotropic (Hz)"] = np.nan
                row["Δ damping vs isotropic (%-pt)"] = np.nan
        rows.append(row)
    df = pd.DataFrame(rows)
    # the long text last, so the comparison columns stay in view
    return df[[c for c in df.columns if c != "dominant components"] + ["dominant components"]]


def whirl_table(result: Optional[ModalResult], system, index: Optional[int], max_harmonic: int = 6) -> pd.DataFrame:
    """Whirl direction (S, BW, FW) of each blade harmonic j of mode ``index``, per blade-local
    coordinate, from the engine's :meth:`ModalResult.spectrum` (blank below its threshold)."""
    if result is None or system is None or index is None or not (0 <= index < len(result.modes)):
        return pd.DataFrame(columns=["j", "response frequency (Hz)"])
    sp = result.spectrum(index, max_harmonic)
    data = {"j": sp.harmonics, "response frequency (Hz)": sp.response_frequency_hz}
    for local, letters in sp.whirl.items():
        data[f"{local} whirl"] = list(letters)
    return pd.DataFrame(data)


def campbell_frame(campbell: Optional[CampbellResult], reference: Optional[CampbellResult] = None) -> pd.DataFrame:
    """Long-format Campbell data: one row per (case, track, sweep point) with the wind speed (for a
    sweep along the schedule), rotor speed, frequency, damping ratio, log decrement and sigma;
    ``case`` is ``result`` or ``isotropic reference``."""
    cols = ["case", "track", "mode", "rotor speed (rpm)", "rotor speed (rad/s)", "frequency (Hz)",
            "damping ratio (%)", "log decrement", "sigma (1/s)"]
    frames = []
    for case, cr in (("result", campbell), ("isotropic reference", reference)):
        if cr is None:
            continue
        dr = damping_values(cr.eigenvalues, "damping ratio")
        ld = damping_values(cr.eigenvalues, "log decrement")
        for t, lab in enumerate(cr.labels):
            frame = {"case": case, "track": t, "mode": lab}
            if cr.parameter == "wind_speed":
                frame["wind speed (m/s)"] = cr.values
            frame.update({"rotor speed (rpm)": rad_s_to_rpm(cr.rotor_speeds), "rotor speed (rad/s)": cr.rotor_speeds,
                          "frequency (Hz)": cr.frequency_hz[t], "damping ratio (%)": dr[t], "log decrement": ld[t],
                          "sigma (1/s)": cr.sigma[t]})
            frames.append(pd.DataFrame(frame))
    if not frames:
        return pd.DataFrame(columns=cols)
    if campbell is not None and campbell.parameter == "wind_speed":
        cols.insert(3, "wind speed (m/s)")
    return pd.concat(frames, ignore_index=True)[cols]


def campbell_csv(campbell: Optional[CampbellResult], reference: Optional[CampbellResult] = None) -> str:
    return campbell_frame(campbell, reference).to_csv(index=False)
