"""The stability map as a HoloViews heat map (pure functions of an engine map; no panel).

:func:`map_grid` picks the grids shown (one track, or the least-damped mode at every point: the
engine's :attr:`StabilityMap.least_damped`): damping ratio in percent and frequency in Hz, with the
grid values in page units; :func:`heat_map` draws it: an ``hv.Image`` coloured by the chosen
quantity (:data:`COLOURS`: the damping ratio, red low, or the frequency), its contour lines
(``hv.operation.contours``) and one hover point per grid point (axis values, damping ratio,
frequency, mode label). Rows not yet computed (a map filling in) are blank.
"""
from __future__ import annotations

from dataclasses import dataclass

import holoviews as hv
import numpy as np

from .map_state import DAMPING_COLOUR, FREQUENCY_COLOUR

__all__ = ["MapGrid", "map_grid", "heat_map", "ZETA", "FREQUENCY", "MODE", "COLOURS", "DAMPING_COLOUR",
           "FREQUENCY_COLOUR"]

#: value dimensions (names of the hover points' data columns)
ZETA = hv.Dimension("zeta_pct", label="damping ratio (%)")
FREQUENCY = hv.Dimension("frequency_hz", label="frequency (Hz)")
MODE = hv.Dimension("mode", label="mode")

#: what the colour shows -> (value dimension, colour map)
COLOURS = {DAMPING_COLOUR: (ZETA, "RdYlGn"), FREQUENCY_COLOUR: (FREQUENCY, "viridis")}


@dataclass(frozen=True)
class MapGrid:
    """What the heat map shows, arrays ``(ny, nx)`` (rows not yet computed are NaN / empty)."""

    x: np.ndarray
    y: np.ndarray
    x_title: str
    y_title: str
    zeta_pct: np.ndarray
    frequency_hz: np.ndarray
    labels: list
    title: str


def map_grid(m, track, x: np.ndarray, y: np.ndarray, x_title: str, y_title: str, title: str) -> MapGrid:
    """The grid of map ``m`` for ``track`` (an index into ``m.labels``, or None: the least-damped
    mode at every point); ``x``, ``y`` the full grid values in page units (``m`` may have fewer rows)."""
    ny, nx = len(y), len(x)
    zeta = np.full((ny, nx), np.nan)
    freq = np.full((ny, nx), np.nan)
    labels = [[""] * nx for _ in range(ny)]
    rows = m.shape[0] if m is not None else 0
    if rows:
        if track is None:
            least = m.least_damped
            zeta[:rows], freq[:rows] = least.damping_ratio, least.frequency_hz
            labels[:rows] = least.label
        else:
            zeta[:rows], freq[:rows] = m.damping_ratio[track], m.frequency_hz[track]
            labels[:rows] = [[m.labels[track] if m.mode_index[track, j, i] >= 0 else "" for i in range(nx)]
                             for j in range(rows)]
    return MapGrid(np.asarray(x, float), np.asarray(y, float), x_title, y_title, 100 * zeta, freq, labels, title)


def _bounds(v: np.ndarray):
    step = (v[-1] - v[0]) / (len(v) - 1) if len(v) > 1 else 1.0
    return v[0] - step / 2, v[-1] + step / 2


def heat_map(g: MapGrid, levels: int = 6, colour: str = DAMPING_COLOUR) -> hv.Overlay:
    """Image + contour lines + hover points of ``g`` (module docstring), coloured by ``colour``
    (a key of :data:`COLOURS`)."""
    vdim, cmap = COLOURS[colour]
    values = g.zeta_pct if vdim is ZETA else g.frequency_hz
    x0, x1 = _bounds(g.x)
    y0, y1 = _bounds(g.y)
    xd, yd = hv.Dimension("x", label=g.x_title), hv.Dimension("y", label=g.y_title)
    # hv.Image rows run from the top: flip so y grows upwards
    image = hv.Image(np.flipud(values), bounds=(x0, y0, x1, y1), kdims=[xd, yd], vdims=[vdim])
    finite = np.isfinite(values)
    span = np.nanmax(values) - np.nanmin(values) if finite.any() else 0.0
    image = image.opts(cmap=cmap, colorbar=True, clim=(np.nanmin(values), np.nanmax(values))
                       if span > 0 else (None, None), tools=["tap"], title=g.title, responsive=True,
                       min_height=420, clipping_colors={"NaN": "#eeeeee"})
    layers = [image]
    if finite.sum() >= 4 and span > 0 and finite.all(axis=1).sum() >= 2:
        full_rows = finite.all(axis=1)
        sub = hv.Image(np.flipud(values[full_rows]),
                       bounds=(x0, *_bounds(g.y[full_rows])[:1], x1, _bounds(g.y[full_rows])[1]),
                       kdims=[xd, yd], vdims=[vdim])
        layers.append(hv.operation.contours(sub, levels=levels, filled=False).opts(
            color="black", line_width=1, alpha=0.6, cmap=["black"], colorbar=False, show_legend=False))
    xs, ys = np.meshgrid(g.x, g.y)
    table = {"x": xs.ravel(), "y": ys.ravel(), ZETA.name: g.zeta_pct.ravel(), FREQUENCY.name: g.frequency_hz.ravel(),
             MODE.name: [label for row in g.labels for label in row]}
    points = hv.Points(table, kdims=[xd, yd], vdims=[ZETA, FREQUENCY, MODE]).opts(
        size=6, alpha=0.0, hover_alpha=0.5, color="black", tools=["hover"], nonselection_alpha=0.0,
        hover_tooltips=[(g.x_title, "@x{0.000}"), (g.y_title, "@y{0.000}"), ("ζ (%)", "@zeta_pct{0.000}"),
                        ("f (Hz)", "@frequency_hz{0.0000}"), ("mode", "@mode")])
    layers.append(points)
    return hv.Overlay(layers).opts(title=g.title)
