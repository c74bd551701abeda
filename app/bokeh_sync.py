"""Send only what changed to the browser (no panel): column data and Bokeh properties.

Assigning ``source.data = new`` serialises every column and makes the browser re-render every
renderer of the source, even when the values are the same as before (a Campbell diagram whose
tracks did not change when only the operating point moved). :func:`update_source` compares the
new columns with the ones the source holds and sends only the changed ones, in one message.

:func:`held_render` makes a figure's changes of one update one repaint in the browser.

Ragged columns (a multi-line's ``xs``/``ys``: one array per line) go as plain lists: Bokeh sends
every array of a list as a binary buffer of its own, a websocket frame pair each that the browser
handles one by one (a Campbell diagram of 20 tracks and its reference: some 80 frames per
update), while a short list of numbers is one JSON value of the message.
"""
from __future__ import annotations

from contextlib import contextmanager

import numpy as np

__all__ = ["apply_changes", "held_render", "same_values", "source_changes", "update_source", "wire_column"]

#: ragged columns up to this many numbers go as JSON lists (above: one binary buffer per item)
RAGGED_AS_LISTS = 50_000


def wire_column(value):
    """The form a column is sent in: a list or tuple of numeric arrays becomes a list of lists
    (see the module docstring); anything else is returned as it is."""
    if isinstance(value, (list, tuple)) and value and all(isinstance(v, np.ndarray) and v.dtype.kind in "fiu"
                                                          for v in value):
        if sum(v.size for v in value) <= RAGGED_AS_LISTS:
            return [v.tolist() for v in value]
    return value


def same_values(a, b) -> bool:
    """Whether two column values are equal (arrays elementwise with NaN == NaN; lists and tuples
    itemwise, so ragged multi-line columns compare too)."""
    if a is b:
        return True
    if isinstance(a, np.ndarray) and isinstance(b, np.ndarray):
        if a.shape != b.shape or a.dtype != b.dtype:
            return False
        try:
            return bool(np.array_equal(a, b, equal_nan=True))
        except TypeError:  # strings and objects have no NaN
            return bool(np.array_equal(a, b))
    if isinstance(a, (list, tuple)) and isinstance(b, (list, tuple)):
        return len(a) == len(b) and all(same_values(x, y) for x, y in zip(a, b))
    if isinstance(a, np.ndarray) or isinstance(b, np.ndarray):
        return False
    if isinstance(a, float) and isinstance(b, float) and a != a and b != b:
        return True  # NaN == NaN (the gaps of a line)
    try:
        return bool(a == b)
    except (TypeError, ValueError):
        return False


def source_changes(source, data: dict):
    """What :func:`update_source` would send for ``data``: None when nothing changed, else
    ``(columns, whole)``: the columns to send (in wire form) and whether they replace the whole
    data (the column set changed, or every column did)."""
    data = {k: wire_column(v) for k, v in data.items()}
    old = source.data
    if set(old) != set(data):
        return data, True
    changed = {k: v for k, v in data.items() if not same_values(wire_column(old[k]), v)}
    if not changed:
        return None
    return (data, True) if len(changed) == len(data) else (changed, False)


def apply_changes(source, changes) -> bool:
    """Send ``changes`` (from :func:`source_changes`) to ``source``; True if anything was sent."""
    if changes is None:
        return False
    columns, whole = changes
    if whole:
        source.data = dict(columns)
    else:
        source.data.update(columns)
    return True


def update_source(source, data: dict) -> bool:
    """Set ``source.data`` to ``data``, sending only the changed columns; True if anything was sent.

    The columns of a ColumnDataSource must keep equal lengths, so a change of the column set
    replaces the whole data, and changed columns are sent together (one ``data.update``). Ragged
    columns are sent as lists (:func:`wire_column`).
    """
    return apply_changes(source, source_changes(source, data))


@contextmanager
def held_render(*figures):
    """The browser repaints each of ``figures`` once, after all the changes made in the body.

    BokehJS repaints a plot at most once per animation frame, but an update of several sources
    reaches the page as several messages, which a loaded browser may handle over several frames,
    repainting the plot after each. A plot's ``hold_render`` (a Bokeh property) set before the
    changes and cleared after them defers its repaints until it is cleared, which repaints it
    once. Cleared in any case, so a failing update cannot freeze a plot.
    """
    for fig in figures:
        fig.hold_render = True
    try:
        yield
    finally:
        for fig in figures:
            fig.hold_render = False
