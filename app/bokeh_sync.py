"""Send only what changed to the browser (no panel): column data and Bokeh properties.

Assigning ``source.data = new`` serialises every column and makes the browser re-render every
renderer of the source, even when the values are the same as before (a Campbell diagram whose
tracks did not change when only the operating point moved). :func:`update_source` compares the
new columns with the ones the source holds and sends only the changed ones, in one message.
"""
from __future__ import annotations

import numpy as np

__all__ = ["same_values", "update_source"]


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
    try:
        return bool(a == b)
    except (TypeError, ValueError):
        return False


def update_source(source, data: dict) -> bool:
    """Set ``source.data`` to ``data``, sending only the changed columns; True if anything was sent.

    The columns of a ColumnDataSource must keep equal lengths, so a change of the column set
    replaces the whole data, and changed columns are sent together (one ``data.update``).
    """
    old = source.data
    if set(old) != set(data):
        source.data = dict(data)
        return True
    changed = {k: v for k, v in data.items() if not same_values(old[k], v)}
    if not changed:
        return False
    if len(changed) == len(data):
        source.data = dict(data)
    else:
        source.data.update(changed)
    return True
