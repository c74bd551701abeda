"""Results to plot data (pure functions, no state, no GUI).

Each function turns engine results into the columns of the Bokeh data sources drawn by
:mod:`app.figures` (plain dicts of lists/arrays), so the figures are built once per session and
every update is a cheap data replacement in the browser.

Why not HoloViews elements (STYLE.md suggests them): measured on this machine, updating two
HoloViews overlays of eight elements after a rotor-speed change took 1.2 s per plot
(``update_frame`` of every sub-plot), far above the 300 ms target; replacing data sources takes a
few milliseconds. The functions stay pure and are tested without a browser.
"""
from __future__ import annotations

from typing import Optional, Sequence

import numpy as np

from engine.campbell import CampbellResult
from engine.modal import ModalResult

from .models import RPM

__all__ = ["campbell_data", "damping_data", "spectrum_data", "damping_values", "TRACK_COLORS",
           "EXCITATION_ORDERS", "track_color", "nearest_track"]

#: colours of the tracked modes (track t uses TRACK_COLORS[t % len])
TRACK_COLORS = ["#1f77b4", "#ff7f0e", "#2ca02c", "#d62728", "#9467bd", "#8c564b", "#e377c2", "#7f7f7f",
                "#bcbd22", "#17becf", "#393b79", "#637939", "#8c6d31", "#843c39", "#7b4173", "#3182bd",
                "#e6550d", "#31a354", "#756bb1", "#636363"]
COORDINATE_COLORS = ["#1f77b4", "#ff7f0e", "#2ca02c", "#d62728", "#9467bd", "#8c564b", "#e377c2", "#7f7f7f",
                     "#bcbd22", "#17becf"]
EXCITATION_ORDERS = (1, 3, 6, 9)


def track_color(t: int) -> str:
    return TRACK_COLORS[t % len(TRACK_COLORS)]


def damping_values(eigenvalues: np.ndarray, measure: str) -> np.ndarray:
    """Damping ratio in % (-100 sigma/|lambda|) or log decrement (-2 pi sigma/|omega|) of exponents."""
    lam = np.asarray(eigenvalues, dtype=complex)
    with np.errstate(invalid="ignore", divide="ignore"):
        if measure == "log decrement":
            return -2 * np.pi * lam.real / np.abs(lam.imag)
        return -100.0 * lam.real / np.abs(lam)


def damping_title(measure: str) -> str:
    return "log decrement (-)" if measure == "log decrement" else "damping ratio (%)"


def _lines(campbell: Optional[CampbellResult], values: Optional[np.ndarray]) -> dict:
    if campbell is None or values is None:
        return {"xs": [], "ys": [], "color": [], "mode": []}
    x = campbell.rotor_speeds / RPM
    return {"xs": [x for _ in campbell.labels], "ys": [values[t] for t in range(len(campbell.labels))],
            "color": [track_color(t) for t in range(len(campbell.labels))], "mode": list(campbell.labels)}


def _end_labels(campbell: Optional[CampbellResult], values: Optional[np.ndarray]) -> dict:
    out = {"x": [], "y": [], "text": [], "color": []}
    if campbell is None or values is None:
        return out
    x = campbell.rotor_speeds / RPM
    for t, lab in enumerate(campbell.labels):
        ok = np.flatnonzero(np.isfinite(values[t]))
        if ok.size:
            out["x"].append(float(x[ok[-1]]))
            out["y"].append(float(values[t][ok[-1]]))
            out["text"].append(lab)
            out["color"].append(track_color(t))
    return out


def _points(result: Optional[ModalResult], y_fn, selected: Optional[int]):
    if result is None or not result.modes:
        return {"x": [], "y": [], "mode": []}, {"x": [], "y": [], "mode": []}
    rpm = result.rotor_speed / RPM
    ys = [float(y_fn(m)) for m in result.modes]
    pts = {"x": [rpm] * len(ys), "y": ys, "mode": [m.label for m in result.modes]}
    if selected is not None and 0 <= selected < len(ys):
        sel = {"x": [rpm], "y": [ys[selected]], "mode": [result.modes[selected].label]}
    else:
        sel = {"x": [], "y": [], "mode": []}
    return pts, sel


def _range(values_list, include_zero=False, pad=0.08):
    vals = [np.asarray(v, dtype=float).ravel() for v in values_list if v is not None]
    vals = np.concatenate(vals) if vals else np.array([])
    vals = vals[np.isfinite(vals)]
    if not vals.size:
        return (0.0, 1.0)
    lo, hi = float(vals.min()), float(vals.max())
    if include_zero:
        lo, hi = min(lo, 0.0), max(hi, 0.0)
    span = max(hi - lo, 1e-3 * max(abs(hi), 1.0))
    return (lo - pad * span, hi + pad * span)


def campbell_data(campbell: Optional[CampbellResult], reference: Optional[CampbellResult],
                  result: Optional[ModalResult], selected: Optional[int] = None, show_reference: bool = True,
                  orders: Sequence[int] = EXCITATION_ORDERS) -> dict:
    """Campbell diagram data: tracked frequencies (Hz) over rotor speed (rpm) ``lines`` with
    ``labels``, the isotropic ``reference`` lines, excitation ``rays`` f = n Omega/(2 pi) with
    ``ray_labels``, the modes of the operating point (``points``), the ``selected`` mode, the
    operating rotor speed ``marker`` (rpm) and axis ranges."""
    f = campbell.frequency_hz if campbell is not None else None
    fr = reference.frequency_hz if (reference is not None and show_reference) else None
    x_max = float(np.nanmax(campbell.rotor_speeds / RPM)) if campbell is not None else 30.0
    x_min = float(np.nanmin(campbell.rotor_speeds / RPM)) if campbell is not None else 0.0
    pts, sel = _points(result, lambda m: m.frequency_hz, selected)
    y_top = _range([f, fr, pts["y"]], include_zero=True)[1]
    rays = {"xs": [], "ys": []}
    ray_labels = {"x": [], "y": [], "text": []}
    for n in orders:
        xe = x_max
        ye = n * xe / 60.0
        if ye > y_top:
            xe, ye = y_top * 60.0 / n, y_top
        rays["xs"].append([0.0, xe])
        rays["ys"].append([0.0, ye])
        ray_labels["x"].append(xe)
        ray_labels["y"].append(ye)
        ray_labels["text"].append(f"{n}P")
    return {"lines": _lines(campbell, f), "labels": _end_labels(campbell, f),
            "reference": _lines(reference if fr is not None else None, fr),
            "rays": rays, "ray_labels": ray_labels, "points": pts, "selected": sel,
            "marker": result.rotor_speed / RPM if result is not None else float("nan"),
            "x_range": (min(0.0, x_min), x_max * 1.02), "y_range": (0.0, y_top)}


def damping_data(campbell: Optional[CampbellResult], reference: Optional[CampbellResult],
                 result: Optional[ModalResult], selected: Optional[int] = None, measure: str = "damping ratio",
                 show_reference: bool = True) -> dict:
    """Damping plot data (damping ratio % or log decrement over rpm): like :func:`campbell_data`,
    plus ``unstable`` points (negative damping) and the axis title."""
    d = damping_values(campbell.eigenvalues, measure) if campbell is not None else None
    dr = damping_values(reference.eigenvalues, measure) if (reference is not None and show_reference) else None
    y_fn = (lambda m: m.log_decrement) if measure == "log decrement" else (lambda m: 100 * m.damping_ratio)
    pts, sel = _points(result, y_fn, selected)
    unstable = {"x": [], "y": [], "mode": []}
    if d is not None:
        x = campbell.rotor_speeds / RPM
        for t, s in np.argwhere(np.isfinite(d) & (d < 0)):
            unstable["x"].append(float(x[s]))
            unstable["y"].append(float(d[t, s]))
            unstable["mode"].append(campbell.labels[t])
    x_max = float(np.nanmax(campbell.rotor_speeds / RPM)) if campbell is not None else 30.0
    return {"lines": _lines(campbell, d), "labels": _end_labels(campbell, d),
            "reference": _lines(reference if dr is not None else None, dr), "points": pts, "selected": sel,
            "unstable": unstable, "marker": result.rotor_speed / RPM if result is not None else float("nan"),
            "x_range": (0.0, x_max * 1.02), "y_range": _range([d, dr, pts["y"]], include_zero=True),
            "y_title": damping_title(measure)}


def spectrum_data(result: Optional[ModalResult], index: Optional[int], coordinates: str = "multi-blade",
                  axis: str = "response frequency", max_harmonic: int = 6, floor: float = 1e-6) -> dict:
    """Harmonic spectrum of mode ``index``: one row per (position coordinate, harmonic j) with
    relative amplitude |U_j|/max|U| (rows below ``floor`` dropped, for the log axis), phase arg U_j
    in degrees, the response frequency (omega_k + j Omega)/(2 pi) in Hz and ``x`` (that frequency
    or j, per ``axis``); multi-blade or physical coordinates."""
    cols = {k: [] for k in ("x", "amplitude", "phase", "coordinate", "color", "j", "response_hz")}
    out = {"rows": cols, "title": "no mode selected",
           "x_title": "response frequency (Hz)" if axis == "response frequency" else "harmonic j"}
    if result is None or index is None or not (0 <= index < len(result.modes)):
        return out
    mode = result.modes[index]
    sel = np.abs(mode.harmonics) <= max_harmonic
    harm = mode.harmonics[sel]
    spec = (mode.multiblade_spectrum if coordinates == "multi-blade" else mode.physical_spectrum)[sel]
    names = result.multiblade_names if coordinates == "multi-blade" else result.state_names
    pos = list(result.position_indices)
    freq = mode.response_frequencies_hz(result.rotor_speed)[sel]
    amp = np.abs(spec[:, pos])
    top = amp.max() if amp.size and amp.max() > 0 else 1.0
    for c, i in enumerate(pos):
        for r, j in enumerate(harm):
            a = amp[r, c] / top
            if a < floor:
                continue
            cols["x"].append(float(freq[r]) if axis == "response frequency" else float(j))
            cols["amplitude"].append(float(a))
            cols["phase"].append(float(np.degrees(np.angle(spec[r, i]))))
            cols["coordinate"].append(names[i])
            cols["color"].append(COORDINATE_COLORS[c % len(COORDINATE_COLORS)])
            cols["j"].append(int(j))
            cols["response_hz"].append(float(freq[r]))
    out["title"] = f"{mode.label}: {mode.frequency_hz:.3f} Hz ({coordinates} coordinates)"
    return out


def nearest_track(campbell: Optional[CampbellResult], values: Optional[np.ndarray], x_rpm, y) -> Optional[int]:
    """Track whose curve passes closest to the clicked point (distances scaled by the axis spans)."""
    if campbell is None or values is None or x_rpm is None or y is None or not len(campbell.labels):
        return None
    x = campbell.rotor_speeds / RPM
    span_x = max(float(np.ptp(x)), 1e-9)
    fin = values[np.isfinite(values)]
    span_y = max(float(fin.max() - fin.min()), 1e-9) if fin.size else 1.0
    d = np.hypot((x[None, :] - x_rpm) / span_x, (values - y) / span_y)
    d = np.where(np.isfinite(d), d, np.inf)
    if not np.isfinite(d).any():
        return None
    return int(np.unravel_index(np.argmin(d), d.shape)[0])
