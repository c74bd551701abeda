"""Results to tables (pandas DataFrames) and CSV text: mode table, blade-harmonic whirl, Campbell data."""
from __future__ import annotations

from typing import Optional

import numpy as np
import pandas as pd

from engine.sweep.campbell import CampbellResult
from engine.modal.labels import component_label
from engine.modal.results import ModalResult
from engine.core.units import rad_s_to_rpm

from .plots import damping_values

__all__ = ["mode_table", "whirl_table", "campbell_frame", "campbell_csv", "dominant_components"]


def dominant_components(shares: dict, n: int = 3, floor: float = 0.05) -> str:
    """The ``n`` largest kinetic-energy shares above ``floor`` (``Mode.label_shares``, the ones the
    mode's name was chosen from) in words, e.g. ``"1st flap BW 92 %, 1st tower FA 6 %"``."""
    items = sorted(shares.items(), key=lambda kv: -kv[1])
    shown = [(k, v) for k, v in items[:n] if v >= floor] or items[:1]
    return ", ".join(f"{component_label(k)} {100 * v:.0f} %" for k, v in shown)


def mode_table(result: Optional[ModalResult], reference: Optional[ModalResult] = None,
               matches: Optional[dict] = None) -> pd.DataFrame:
    """One row per mode: label, frequency (Hz), damping ratio (%), log decrement, dominant
    components (kinetic-energy shares); with an isotropic ``reference`` and ``matches`` (mode index -> reference index),
    also the change of frequency (Hz) and damping ratio (percentage points) caused by anisotropy."""
    cols = ["mode", "frequency (Hz)", "damping ratio (%)", "log decrement", "dominant components"]
    if result is None:
        return pd.DataFrame(columns=cols)
    rows = []
    for k, m in enumerate(result.modes):
        row = {"mode": m.label, "frequency (Hz)": m.frequency_hz, "damping ratio (%)": 100 * m.damping_ratio,
               "log decrement": m.log_decrement,
               "dominant components": dominant_components(m.label_shares or m.amplitudes)}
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


#: the whirl table at standstill: nothing turns, so there is no whirl to report
STANDSTILL_WHIRL = ("At standstill nothing turns, so there is no backward or forward whirl: the cyclic modes "
                    "are standing patterns (tilt and yaw for flap, vertical and horizontal for edge), named in "
                    "the mode table.")


def whirl_table(result: Optional[ModalResult], system, index: Optional[int], max_harmonic: int = 6) -> pd.DataFrame:
    """Whirl direction (S, BW, FW) of each blade harmonic j of mode ``index``, per blade-local
    coordinate (in words), from the engine's :meth:`ModalResult.spectrum`: only the harmonics
    with motion above the engine's threshold (a row with no letter at all says nothing); at
    standstill one ``note`` row (:data:`STANDSTILL_WHIRL`)."""
    if result is None or system is None or index is None or not (0 <= index < len(result.modes)):
        return pd.DataFrame(columns=["j", "response frequency (Hz)"])
    if result.rotor_speed == 0:
        return pd.DataFrame({"note": [STANDSTILL_WHIRL]})
    sp = result.spectrum(index, max_harmonic)
    data = {"j": sp.harmonics, "response frequency (Hz)": sp.response_frequency_hz}
    for local, letters in sp.whirl.items():
        data[f"{component_label(local)} whirl"] = list(letters)
    df = pd.DataFrame(data)
    letters = df[df.columns[2:]]
    keep = (letters != "").any(axis=1) if letters.shape[1] else np.zeros(len(df), dtype=bool)
    return df[keep].reset_index(drop=True)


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
