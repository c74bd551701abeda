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

from engine.core.units import rpm_to_hz
from engine.sweep.campbell import CampbellResult
from engine.modal.results import ModalResult, damping_ratio, log_decrement
from engine.core.units import rad_s_to_rpm

from .label_layout import LABEL_GAP_PX, place_end_labels


__all__ = ["campbell_data", "damping_data", "spectrum_data", "damping_values", "TRACK_COLORS",
           "EXCITATION_ORDERS", "track_color", "nearest_track", "sweep_x", "x_title"]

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
    """Damping ratio in % or log decrement of exponents (the engine's measures)."""
    if measure == "log decrement":
        return log_decrement(eigenvalues)
    return 100.0 * damping_ratio(eigenvalues)


def damping_title(measure: str) -> str:
    return "log decrement" if measure == "log decrement" else "damping ratio (%)"


def sweep_x(campbell: CampbellResult) -> np.ndarray:
    """x of the sweep points: rotor speed in rpm, or the swept value (wind speed in m/s)."""
    return axis_x(campbell.parameter, campbell.values)


def axis_x(parameter: str, values) -> np.ndarray:
    """x of swept ``values`` of ``parameter`` (rad/s for the rotor speed: shown in rpm)."""
    if parameter == "rotor_speed":
        return rad_s_to_rpm(np.asarray(values, dtype=float))
    return np.asarray(values, dtype=float)


def x_title(campbell: Optional[CampbellResult], parameter: Optional[str] = None, uploaded: bool = False) -> str:
    """Axis title of the sweep's parameter (``parameter`` when there is no sweep yet);
    ``uploaded``: the points are uploaded linearisations, not the built-in schedule."""
    parameter = campbell.parameter if campbell is not None else (parameter or "rotor_speed")
    if parameter == "wind_speed":
        return ("wind speed (m/s) of the uploaded operating points" if uploaded
                else "wind speed (m/s) along the operating schedule")
    if parameter == "rotor_speed":
        return "rotor speed (rpm) of the uploaded operating points" if uploaded else "rotor speed (rpm)"
    return parameter.replace("_", " ")


def _lines(campbell: Optional[CampbellResult], values: Optional[np.ndarray]) -> dict:
    if campbell is None or values is None:
        return {"xs": [], "ys": [], "color": [], "mode": []}
    x = sweep_x(campbell)
    return {"xs": [x for _ in campbell.labels], "ys": [values[t] for t in range(len(campbell.labels))],
            "color": [track_color(t) for t in range(len(campbell.labels))], "mode": list(campbell.labels)}


def _end_labels(campbell: Optional[CampbellResult], values: Optional[np.ndarray]) -> dict:
    """Each track's label at its last finite point (``y0`` keeps that height when the label is
    moved apart from the others by :func:`_place_labels`)."""
    out = {"x": [], "y": [], "y0": [], "text": [], "color": []}
    if campbell is None or values is None:
        return out
    x = sweep_x(campbell)
    for t, lab in enumerate(campbell.labels):
        ok = np.flatnonzero(np.isfinite(values[t]))
        if ok.size:
            out["x"].append(float(x[ok[-1]]))
            out["y"].append(float(values[t][ok[-1]]))
            out["y0"].append(float(values[t][ok[-1]]))
            out["text"].append(lab)
            out["color"].append(track_color(t))
    return out


#: colour of the excitation rays and their labels
RAY_COLOR = "#777777"


def _place_labels(labels: dict, y_range: tuple, height_px: Optional[float], top_band: bool = False) -> dict:
    """The right-edge ``labels`` moved apart by at least one line of text on a plot area
    ``height_px`` tall (:func:`app.label_layout.place_end_labels`), with ``leaders`` (vertical
    lines from a moved label to its line's end); ``top_band`` keeps one line below the top free
    (for the excitation orders leaving through the top)."""
    leaders = {"xs": [], "ys": [], "color": []}
    if not height_px or not labels["y"]:
        return {"labels": labels, "leaders": leaders}
    placed = place_end_labels(labels["y0"], y_range, height_px, top_margin_px=LABEL_GAP_PX if top_band else 0.0)
    for k in np.flatnonzero(placed.moved):
        leaders["xs"].append([labels["x"][k], labels["x"][k]])
        leaders["ys"].append([labels["y0"][k], float(placed.y[k])])
        leaders["color"].append(labels["color"][k])
    return {"labels": dict(labels, y=[float(v) for v in placed.y]), "leaders": leaders}


def _position(result: Optional[ModalResult], position: Optional[float]) -> float:
    if position is not None:
        return float(position)
    return rad_s_to_rpm(result.rotor_speed) if result is not None else float("nan")


def _x_range(campbell: Optional[CampbellResult], marker: float, span: Optional[tuple] = None) -> tuple:
    """The sweep's axis range: its points (and the whole ``span`` of a sweep still running, in the
    CampbellResult's units) and the ``marker``, padded."""
    if campbell is None:
        lo, hi = 0.0, 30.0
    else:
        x = sweep_x(campbell)
        if span is not None:
            x = np.concatenate([x, axis_x(campbell.parameter, span)])
        lo, hi = float(np.nanmin(x)), float(np.nanmax(x))
        if campbell.parameter == "rotor_speed":
            lo = min(0.0, lo)
    if np.isfinite(marker):
        lo, hi = min(lo, marker), max(hi, marker)
    pad = 0.02 * max(hi - lo, 1e-3)
    return (lo - (pad if lo != 0 else 0.0), hi + pad)


def _points(result: Optional[ModalResult], y_fn, selected: Optional[int], position: Optional[float] = None):
    if result is None or not result.modes:
        return {"x": [], "y": [], "mode": []}, {"x": [], "y": [], "mode": []}
    rpm = _position(result, position)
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


def _ray_exit(x: np.ndarray, y: np.ndarray, y_top: float) -> tuple:
    """Where a ray leaves the plot: ``(x, y, through_top)``, the first crossing of ``y_top``
    (linear between sweep points) or its last point."""
    above = np.flatnonzero(y > y_top)
    if not above.size:
        return float(x[-1]), float(y[-1]), False
    k = int(above[0])
    if k == 0:
        return float(x[0]), y_top, True
    t = (y_top - y[k - 1]) / (y[k] - y[k - 1])
    return float(x[k - 1] + t * (x[k] - x[k - 1])), y_top, True


def campbell_data(campbell: Optional[CampbellResult], reference: Optional[CampbellResult],
                  result: Optional[ModalResult], selected: Optional[int] = None, show_reference: bool = True,
                  orders: Sequence[int] = EXCITATION_ORDERS, position: Optional[float] = None,
                  parameter: Optional[str] = None, height_px: Optional[float] = None, uploaded: bool = False,
                  note: str = "", span: Optional[tuple] = None) -> dict:
    """Campbell diagram data: tracked frequencies (Hz) over the sweep axis (rotor speed in rpm, or
    wind speed in m/s along the schedule) ``lines`` with ``labels``, the isotropic ``reference``
    lines, excitation ``rays`` f = n Omega/(2 pi) (versus wind speed: n times the scheduled rotor
    speed of each point), the modes of the operating point (``points``, at ``position`` on the
    axis, default its rotor speed in rpm), the ``selected`` mode, the ``marker`` and axis ranges.

    Labels: a ray leaving through the right edge is labelled there with the modes (``labels``);
    one leaving through the top in ``ray_labels``. With ``height_px`` (the plot area's height in
    pixels) the right-edge labels are moved apart so that none overlaps another, with ``leaders``
    to their lines. ``uploaded``: the axis is that of uploaded operating points; ``note`` is
    shown with the plot; ``span``: the swept values' first and last of a sweep still running
    (the x axis spans the whole sweep while its points arrive)."""
    f = campbell.frequency_hz if campbell is not None else None
    fr = reference.frequency_hz if (reference is not None and show_reference) else None
    marker = _position(result, position)
    x_range = _x_range(campbell, marker, span)
    pts, sel = _points(result, lambda m: m.frequency_hz, selected, marker)
    y_top = _range([f, fr, pts["y"]], include_zero=True)[1]
    rays = {"xs": [], "ys": [], "text": []}
    ray_labels = {"x": [], "y": [], "text": []}
    labels = _end_labels(campbell, f)
    along_axis = campbell is not None and campbell.parameter != "rotor_speed"
    for n in orders:
        if along_axis:  # n P of the rotor speed of each sweep point (the schedule's)
            xe = sweep_x(campbell)
            ye = n * np.asarray(campbell.rotor_speeds) / (2 * np.pi)
        else:
            xe = np.array([0.0, x_range[1] / 1.02])
            ye = n * rpm_to_hz(xe)
        rays["xs"].append(xe)
        rays["ys"].append(ye)
        rays["text"].append(f"{n}P")
        xl, yl, through_top = _ray_exit(np.asarray(xe, dtype=float), np.asarray(ye, dtype=float), y_top)
        if through_top:
            ray_labels["x"].append(xl)
            ray_labels["y"].append(yl)
            ray_labels["text"].append(f"{n}P")
        else:
            for key, value in (("x", xl), ("y", yl), ("y0", yl), ("text", f"{n}P"), ("color", RAY_COLOR)):
                labels[key].append(value)
    placed = _place_labels(labels, (0.0, y_top), height_px, top_band=bool(ray_labels["x"]))
    return {"lines": _lines(campbell, f), **placed,
            "reference": _lines(reference if fr is not None else None, fr),
            "rays": rays, "ray_labels": ray_labels, "points": pts, "selected": sel,
            "marker": marker, "x_range": x_range, "y_range": (0.0, y_top),
            "x_title": x_title(campbell, parameter, uploaded), "note": note}


def damping_data(campbell: Optional[CampbellResult], reference: Optional[CampbellResult],
                 result: Optional[ModalResult], selected: Optional[int] = None, measure: str = "damping ratio",
                 show_reference: bool = True, position: Optional[float] = None,
                 parameter: Optional[str] = None, height_px: Optional[float] = None, uploaded: bool = False,
                 note: str = "", span: Optional[tuple] = None) -> dict:
    """Damping plot data (damping ratio % or log decrement over the sweep axis): like
    :func:`campbell_data` (labels moved apart with ``height_px``), plus ``unstable`` points
    (negative damping) and the axis title."""
    d = damping_values(campbell.eigenvalues, measure) if campbell is not None else None
    dr = damping_values(reference.eigenvalues, measure) if (reference is not None and show_reference) else None
    y_fn = (lambda m: m.log_decrement) if measure == "log decrement" else (lambda m: 100 * m.damping_ratio)
    marker = _position(result, position)
    pts, sel = _points(result, y_fn, selected, marker)
    unstable = {"x": [], "y": [], "mode": []}
    if d is not None:
        x = sweep_x(campbell)
        for t, s in np.argwhere(np.isfinite(d) & (d < 0)):
            unstable["x"].append(float(x[s]))
            unstable["y"].append(float(d[t, s]))
            unstable["mode"].append(campbell.labels[t])
    y_range = _range([d, dr, pts["y"]], include_zero=True)
    return {"lines": _lines(campbell, d), **_place_labels(_end_labels(campbell, d), y_range, height_px),
            "reference": _lines(reference if dr is not None else None, dr), "points": pts, "selected": sel,
            "unstable": unstable, "marker": marker, "x_range": _x_range(campbell, marker, span),
            "y_range": y_range, "y_title": damping_title(measure),
            "x_title": x_title(campbell, parameter, uploaded), "note": note}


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
    sp = result.spectrum(index, max_harmonic)
    for c, coord in enumerate(sp.coordinates(multiblade=coordinates == "multi-blade")):
        for r, j in enumerate(sp.harmonics):
            a = coord.amplitude[r]
            if a < floor:
                continue
            freq = float(sp.response_frequency_hz[r])
            cols["x"].append(freq if axis == "response frequency" else float(j))
            cols["amplitude"].append(float(a))
            cols["phase"].append(float(np.degrees(coord.phase[r])))
            cols["coordinate"].append(coord.label or coord.name)
            cols["color"].append(COORDINATE_COLORS[c % len(COORDINATE_COLORS)])
            cols["j"].append(int(j))
            cols["response_hz"].append(freq)
    out["title"] = f"{mode.label}: {mode.frequency_hz:.3f} Hz ({coordinates} coordinates)"
    return out


def nearest_track(campbell: Optional[CampbellResult], values: Optional[np.ndarray], x_rpm, y) -> Optional[int]:
    """Track whose curve passes closest to the clicked point (distances scaled by the axis spans)."""
    if campbell is None or values is None or x_rpm is None or y is None or not len(campbell.labels):
        return None
    x = sweep_x(campbell)
    span_x = max(float(np.ptp(x)), 1e-9)
    fin = values[np.isfinite(values)]
    span_y = max(float(fin.max() - fin.min()), 1e-9) if fin.size else 1.0
    d = np.hypot((x[None, :] - x_rpm) / span_x, (values - y) / span_y)
    d = np.where(np.isfinite(d), d, np.inf)
    if not np.isfinite(d).any():
        return None
    return int(np.unravel_index(np.argmin(d), d.shape)[0])
