"""Results to tables (pandas DataFrames) and CSV text: mode table, blade-harmonic whirl, Campbell data."""
from __future__ import annotations

from typing import Optional

import numpy as np
import pandas as pd

from engine.sweep.campbell import CampbellResult
from engine.modal.results import ModalResult, blade_harmonic_whirl, dominant_component

from .models import RPM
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
    """Whirl direction (S, BW, FW) of each blade harmonic j of mode ``index``: for every blade-local
    coordinate the B blade coefficients U_j are classified by :func:`engine.modal.results.blade_harmonic_whirl`;
    harmonics whose amplitude is below 1e-3 of the mode's largest are left blank."""
    if result is None or system is None or index is None or not (0 <= index < len(result.modes)):
        return pd.DataFrame(columns=["j", "response frequency (Hz)"])
    mode = result.modes[index]
    sel = np.abs(mode.harmonics) <= max_harmonic
    harm = mode.harmonics[sel]
    spec = mode.physical_spectrum[sel]
    groups: dict = {}
    for i, s in enumerate(system.states):
        if s.is_position and s.coordinate.is_blade:
            groups.setdefault(s.coordinate.local, []).append(i)
    top = np.abs(spec[:, list(result.position_indices)]).max() if len(result.position_indices) else 1.0
    data = {"j": harm.astype(int), "response frequency (Hz)": mode.response_frequencies_hz(result.rotor_speed)[sel]}
    for local, idx in groups.items():
        col = []
        for r in range(len(harm)):
            u = spec[r, idx]
            col.append(blade_harmonic_whirl(u) if np.abs(u).max() > 1e-3 * top else "")
        data[f"{local} whirl"] = col
    return pd.DataFrame(data)


def campbell_frame(campbell: Optional[CampbellResult], reference: Optional[CampbellResult] = None) -> pd.DataFrame:
    """Long-format Campbell data: one row per (case, track, sweep point) with the wind speed (for a
    sweep along the schedule), rotor speed, frequency, damping ratio, log decrement and sigma; ``case`` is ``anisotropic``/``isotropic reference`` or ``result``."""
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
            frame.update({"rotor speed (rpm)": cr.rotor_speeds / RPM, "rotor speed (rad/s)": cr.rotor_speeds,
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
