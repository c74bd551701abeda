"""Placement of line labels without overlap (presentation only, no physics, no GUI).

The Campbell and damping plots name each line at its right end. Where modes are close the
labels would pile up, so :func:`spread` moves them apart vertically by at least one line of
text while keeping each as close as possible to its line's end: the least-squares positions
``p`` of the wanted positions ``d`` (pixels) subject to ``p[i+1] - p[i] >= gap`` (in the order
of ``d``) and ``lo <= p <= hi``. With ``q_i = p_i - i gap`` the gap constraint becomes
``q`` non-decreasing, an isotonic regression (pool adjacent violators,
:func:`scipy.optimize.isotonic_regression`), and the bounds are a clip of that solution.

:func:`place_end_labels` applies it to labels in data coordinates with the figure's pixel scale
(the plot area's height in pixels and the y range) and says which labels moved
(they get a leader line to their line's end).
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.optimize import isotonic_regression

__all__ = ["spread", "place_end_labels", "PlacedLabels", "LABEL_GAP_PX", "LEADER_MIN_PX"]

#: vertical distance between label centres, pixels (an 8 pt label is about 12.4 px tall in its font box)
LABEL_GAP_PX = 13.0
#: a label moved by more than this (pixels) gets a leader line to its line's end
LEADER_MIN_PX = 3.0


def spread(wanted, gap: float, lo: float = -np.inf, hi: float = np.inf) -> np.ndarray:
    """Positions nearest (least squares) to ``wanted`` with neighbours at least ``gap`` apart and
    all within ``[lo, hi]``; the order of ``wanted`` is kept. When the labels cannot fit
    (``(n - 1) gap > hi - lo``) the gap shrinks to fit them evenly."""
    d = np.asarray(wanted, dtype=float)
    n = d.size
    if n == 0:
        return d.copy()
    order = np.argsort(d, kind="stable")
    if n > 1 and np.isfinite(hi - lo):
        gap = min(gap, (hi - lo) / (n - 1))
    steps = gap * np.arange(n)
    q = isotonic_regression(d[order] - steps).x
    q = np.clip(q, lo, hi - steps[-1])
    out = np.empty(n)
    out[order] = q + steps
    return out


@dataclass(frozen=True)
class PlacedLabels:
    """Label heights (data units) and which labels moved by more than :data:`LEADER_MIN_PX`
    (they get a leader line to their line's end)."""

    y: np.ndarray
    moved: np.ndarray


def place_end_labels(y, y_range: tuple, height_px: float, gap_px: float = LABEL_GAP_PX,
                     top_margin_px: float = 0.0) -> PlacedLabels:
    """Spread labels wanted at data heights ``y`` on a plot area ``height_px`` pixels tall showing
    ``y_range``; labels stay half a gap inside the area (and ``top_margin_px`` below its top,
    room kept for other labels there)."""
    y = np.asarray(y, dtype=float)
    y0, y1 = float(y_range[0]), float(y_range[1])
    if y.size == 0 or not (y1 > y0) or not height_px > 0:
        return PlacedLabels(y.copy(), np.zeros(y.size, dtype=bool))
    per_px = (y1 - y0) / height_px
    px = (y - y0) / per_px
    half = gap_px / 2
    placed = spread(px, gap_px, half, max(half, height_px - half - top_margin_px))
    return PlacedLabels(y0 + placed * per_px, np.abs(placed - px) > LEADER_MIN_PX)
