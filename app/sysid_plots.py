"""Identification results to HoloViews elements and tables (pure functions, no state, no widgets).

Every function takes an :class:`engine.sysid.IdentificationStudy` (or None: an empty placeholder)
and returns a HoloViews element with hover tools; the linear modal reference of the study
(``study.reference``: Coleman analysis of the linearised model, exact for this isotropic rotor) is
overlaid as dashed lines. Unlike the modal-analysis tab (which replaces Bokeh data sources for
sub-300 ms slider updates, see :mod:`app.plots`), these plots change only once per Run, so whole
HoloViews elements are fine.
"""
from __future__ import annotations


import holoviews as hv
import holoviews.plotting.bokeh  # noqa: F401  (registers the Bokeh backend the options below are for)
import numpy as np
import pandas as pd

from engine.modal.labels import state_label

__all__ = ["signals_plot", "singular_values_plot", "stabilisation_plot", "damping_time_plot",
           "damping_amplitude_plot", "frequency_time_plot", "mode_table", "track_references", "MODE_COLORS",
           "TABLE_COLUMNS"]

MODE_COLORS = ["#1f77b4", "#ff7f0e", "#2ca02c", "#d62728", "#9467bd", "#8c564b", "#e377c2", "#7f7f7f"]
TABLE_COLUMNS = ["mode", "f identified (Hz)", "f reference (Hz)", "f error (%)", "zeta identified (%)",
                 "zeta reference (%)", "zeta error (%)", "harmonic j", "amplitude"]
_WIDTH = dict(responsive=True)


def _color(i: int) -> str:
    return MODE_COLORS[i % len(MODE_COLORS)]


def _empty(title: str, xlabel: str, ylabel: str, height: int = 260, **opts) -> hv.Overlay:
    """A placeholder before the first run (same axes as the real plot)."""
    return hv.Overlay([hv.Curve([], xlabel, ylabel)]).opts(title=title + " (press Run)", height=height, **_WIDTH,
                                                           **opts)


def _reference_modes(study):
    ref = study.reference
    return list(ref.modes) if ref is not None else []


def _nearest(modes, f: float):
    """Index of the mode nearest in frequency to ``f`` (None for NaN or no modes)."""
    if not modes or not np.isfinite(f):
        return None
    return int(np.argmin([abs(m.frequency_hz - f) for m in modes]))


def track_references(study) -> list:
    """For each moving-window track: (label, reference mode or None), matched by the nearest
    reference frequency to the track's median frequency."""
    refs = _reference_modes(study)
    out = []
    for t, tr in enumerate(study.moving_window.tracks if study.moving_window is not None else ()):
        f = float(np.nanmedian(tr.frequency_hz)) if np.any(tr.found) else np.nan
        k = _nearest(refs, f)
        label = refs[k].label if k is not None else f"track {t + 1}"
        out.append((label, refs[k] if k is not None else None))
    return out


# --------------------------------------------------------------------------------------------------
def signals_plot(study, max_signals: int = 4) -> hv.Layout:
    """Recorded signals (excitation and free decay) with the synthesised reconstruction over the
    analysed part of the free decay (dashed), one panel per signal; the shaded band is the
    analysed record, the dotted line the excitation switch-off."""
    if study is None:
        return hv.Layout([_empty("Signals and reconstruction", "time (s)", "signal")]).cols(1)
    sim, ident = study.simulation, study.identification
    rec = sim.record
    fit = ident.reconstruction()
    t_off = float(rec.time[sim.decay_start])
    t0, t1 = float(fit.time[0]), float(fit.time[-1])
    panels = []
    blades = list(rec.blade_names or ())
    for i, name in enumerate(rec.names[:max_signals]):
        unit = "rad" if name in blades else "u_t/H"
        # the signal in words: "edge, blade 1", "tower" (engine.modal.labels.state_label)
        words = (state_label(name, rec.blade_coordinate, blades.index(name) + 1) if name in blades
                 else state_label(name))
        measured = hv.Curve((rec.time, rec.values[i]), "time (s)", (name, f"{words} ({unit})"),
                            label="recorded").opts(color="#555555", line_width=1, tools=["hover"])
        recon = hv.Curve((fit.time, fit.signal(name)), "time (s)", (name, f"{words} ({unit})"),
                         label="reconstruction").opts(color="#d62728", line_dash="dashed", line_width=1.5,
                                                      tools=["hover"])
        band = hv.VSpan(t0, t1).opts(color="#2ca02c", alpha=0.08)
        off = hv.VLine(t_off).opts(color="black", line_dash="dotted", line_width=1)
        panels.append((band * off * measured * recon).opts(
            title=f"{words}: recorded and reconstructed", height=220, **_WIDTH, legend_position="top_left",
            show_legend=(i == 0), xlabel="time (s)", ylabel=f"{words} ({unit})"))
    return hv.Layout(panels).cols(2).opts(shared_axes=True)


def singular_values_plot(study, max_values: int = 40) -> hv.Overlay:
    """Singular values of H_0 (log scale) with the chosen rank marked."""
    title = "Singular values of the Hankel matrix"
    if study is None:
        return _empty(title, "index", "singular value", logy=True)
    ident = study.identification
    s = np.asarray(ident.singular_values)[:max_values]
    idx = np.arange(1, s.size + 1)
    rank = ident.pfa.rank
    kept = np.arange(s.size) < rank
    data = pd.DataFrame({"index": idx, "singular value": s, "relative": s / s[0] if s[0] > 0 else s,
                         "kept": np.where(kept, "kept", "discarded")})
    line = hv.Curve(data, "index", ["singular value", "relative"]).opts(color="#999999", logy=True)
    hover = ["hover"]
    kept_pts = hv.Scatter(data[kept], "index", ["singular value", "relative", "kept"], label=f"kept (r = {rank})")
    rest = hv.Scatter(data[~kept], "index", ["singular value", "relative", "kept"], label="discarded")
    cut = hv.VLine(rank + 0.5).opts(color="#d62728", line_dash="dashed")
    return (line * kept_pts.opts(color="#1f77b4", size=7, tools=hover, logy=True)
            * rest.opts(color="#bbbbbb", size=6, tools=hover, logy=True) * cut).opts(
        title=f"{title} ({ident.method}, rank {rank})", height=280, **_WIDTH, logy=True, legend_position="top_right",
        ylabel="singular value")


def _reference_spikes(study, top: float) -> hv.Spikes:
    """The linear reference frequencies as vertical lines over the whole rank axis (with hover)."""
    refs = _reference_modes(study)
    df = pd.DataFrame({"frequency (Hz)": [m.frequency_hz for m in refs], "rank r": [top] * len(refs),
                       "reference mode": [m.label for m in refs],
                       "reference damping (%)": [100 * m.damping_ratio for m in refs]})
    return hv.Spikes(df, "frequency (Hz)", ["rank r", "reference mode", "reference damping (%)"],
                     label="linear reference").opts(color="black", line_dash="dashed", line_width=1.2,
                                                    tools=["hover"], spike_length=top)


def stabilisation_plot(study) -> hv.Overlay:
    """Identified frequencies versus rank: stable estimates (unchanged from the previous rank)
    filled, others as crosses; the linear reference frequencies as dashed vertical lines."""
    title = "Stabilisation diagram"
    if study is None:
        return _empty(title, "frequency (Hz)", "rank r", height=300)
    a = study.stabilisation.arrays()
    if a["rank"].size == 0:
        return _empty(title, "frequency (Hz)", "rank r", height=300)
    df = pd.DataFrame({"frequency (Hz)": a["frequency_hz"], "rank r": a["rank"],
                       "damping ratio (%)": 100 * a["damping_ratio"], "amplitude": a["amplitude"],
                       "stable": np.where(a["stable"], "stable", "not stable")})
    vdims = ["rank r", "damping ratio (%)", "amplitude", "stable"]
    stable = hv.Scatter(df[a["stable"]], "frequency (Hz)", vdims, label="stable").opts(
        color="#2ca02c", size=9, marker="circle", tools=["hover"])
    other = hv.Scatter(df[~a["stable"]], "frequency (Hz)", vdims, label="not stable").opts(
        color="#888888", size=8, marker="x", tools=["hover"])
    top = float(a["rank"].max()) + 1.5
    chosen = hv.HLine(study.identification.pfa.rank).opts(color="#d62728", line_dash="dotted", line_width=1)
    return hv.Overlay([_reference_spikes(study, top), chosen, other, stable]).opts(
        title=f"{title} ({study.stabilisation.method})", height=320, **_WIDTH,
        legend_position="bottom_right", ylim=(0, top), xlabel="frequency (Hz)", ylabel="rank r")


def _track_frame(study, t: int, tr) -> pd.DataFrame:
    mw = study.moving_window
    return pd.DataFrame({"window start (s)": mw.start_times, "window start (rev)": mw.start_revolutions,
                         "frequency (Hz)": tr.frequency_hz, "damping ratio (%)": 100 * tr.damping_ratio,
                         "amplitude": tr.amplitude})


def _track_overlay(study, x: str, y: str, title: str, reference_value, logx: bool = False) -> hv.Overlay:
    if study is None or study.moving_window is None or not study.moving_window.tracks:
        return _empty(title, x, y, logx=logx)
    items = []
    refs = track_references(study)
    others = [c for c in ("window start (s)", "window start (rev)", "frequency (Hz)", "damping ratio (%)",
                          "amplitude") if c not in (x, y)]
    ref_rows = []
    for t, tr in enumerate(study.moving_window.tracks):
        label, ref = refs[t]
        df = _track_frame(study, t, tr).dropna(subset=[x, y])
        if df.empty:
            continue
        c = _color(t)
        items.append(hv.Curve(df, x, [y, *others], label=label).opts(color=c, line_width=1.5, logx=logx))
        items.append(hv.Scatter(df, x, [y, *others], label=label).opts(color=c, size=4, tools=["hover"], logx=logx))
        if ref is not None:
            ref_rows.append({y: reference_value(ref), "reference mode": ref.label, "color": c})
    if not items:
        return _empty(title, x, y, logx=logx)
    if ref_rows:  # one vectorised glyph for all reference lines
        items.insert(0, hv.HLines(pd.DataFrame(ref_rows), kdims=[y], vdims=["reference mode", "color"]).opts(
            color="color", line_dash="dashed", line_width=1))
    w = study.moving_window
    return hv.Overlay(items).opts(
        title=f"{title} ({w.window_revolutions:g}-rev windows; dashed: linear)",
        height=280, **_WIDTH, legend_position="right", xlabel=x, ylabel=y, logx=logx)


def damping_time_plot(study) -> hv.Overlay:
    """Damping ratio of every tracked mode versus window start time."""
    return _track_overlay(study, "window start (s)", "damping ratio (%)", "Damping versus time",
                          lambda m: 100 * m.damping_ratio)


def damping_amplitude_plot(study) -> hv.Overlay:
    """Damping ratio versus the mode's amplitude at the window start (log axis): flat for a linear
    system; a slope reveals amplitude-dependent (nonlinear) damping."""
    return _track_overlay(study, "amplitude", "damping ratio (%)", "Damping versus amplitude",
                          lambda m: 100 * m.damping_ratio, logx=True)


def frequency_time_plot(study) -> hv.Overlay:
    """Frequency of every tracked mode versus window start time."""
    return _track_overlay(study, "window start (s)", "frequency (Hz)", "Frequency versus time",
                          lambda m: m.frequency_hz)


# --------------------------------------------------------------------------------------------------
def mode_table(study) -> pd.DataFrame:
    """Identified modes with the nearest linear-reference mode and the relative differences."""
    if study is None:
        return pd.DataFrame(columns=TABLE_COLUMNS)
    refs = _reference_modes(study)
    rows = []
    for m in study.identification.modes:
        k = _nearest(refs, m.frequency_hz)
        ref = refs[k] if k is not None else None
        fr = ref.frequency_hz if ref is not None else np.nan
        zr = ref.damping_ratio if ref is not None else np.nan
        with np.errstate(invalid="ignore", divide="ignore"):
            rows.append([m.label or (ref.label if ref is not None else ""), m.frequency_hz, fr,
                         100 * (m.frequency_hz - fr) / fr, 100 * m.damping_ratio, 100 * zr,
                         100 * (m.damping_ratio - zr) / zr, int(m.harmonic_index), m.amplitude])
    return pd.DataFrame(rows, columns=TABLE_COLUMNS)
