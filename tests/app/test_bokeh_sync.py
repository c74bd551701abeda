"""Only changed column data reaches the browser: one event per update, naming the changed columns."""
import numpy as np
import pytest
from bokeh.document import Document
from bokeh.document.events import ColumnDataChangedEvent
from bokeh.models import ColumnDataSource

from app.bokeh_sync import RAGGED_AS_LISTS, same_values, update_source, wire_column


def _source():
    doc = Document()
    src = ColumnDataSource({"x": np.array([1.0, np.nan]), "xs": [np.array([0.0, 1.0]), np.array([2.0])],
                            "label": ["a", "b"]})
    doc.add_root(src)
    events = []
    doc.on_change(lambda event: events.append(event))
    return src, events


def test_unchanged_data_sends_nothing():
    src, events = _source()
    sent = update_source(src, {"x": np.array([1.0, np.nan]), "xs": [np.array([0.0, 1.0]), np.array([2.0])],
                               "label": ["a", "b"]})
    assert not sent and events == []


def test_only_the_changed_columns_are_sent():
    src, events = _source()
    assert update_source(src, {"x": np.array([1.0, 3.0]), "xs": [np.array([0.0, 1.0]), np.array([2.0])],
                               "label": ["a", "b"]})
    changed = [e for e in events if isinstance(e, ColumnDataChangedEvent)]
    assert len(changed) == 1 and changed[0].cols == ["x"]
    np.testing.assert_array_equal(src.data["x"], [1.0, 3.0])
    assert src.data["label"] == ["a", "b"]


def test_new_columns_or_all_changed_replace_the_data():
    src, events = _source()
    assert update_source(src, {"x": np.array([5.0]), "y": np.array([6.0])})
    assert set(src.data) == {"x", "y"} and len(events) == 1


def test_same_values():
    assert same_values(np.array([np.nan, 1.0]), np.array([np.nan, 1.0]))
    assert not same_values(np.array([1.0, 2.0]), np.array([1.0, 2.5]))
    assert not same_values(np.array([1.0]), np.array([1.0], dtype=np.float32))
    assert same_values([np.array([1.0]), np.array([2.0, 3.0])], [np.array([1.0]), np.array([2.0, 3.0])])
    assert not same_values([np.array([1.0])], [np.array([1.0]), np.array([2.0])])
    assert same_values(np.array(["a", "b"]), np.array(["a", "b"]))
    assert not same_values([1.0, 2.0], np.array([1.0, 2.0]))  # a list replaced by an array is sent


def test_ragged_columns_go_as_lists_one_json_value_not_one_buffer_per_line():
    from bokeh.core.serialization import Serializer
    src, events = _source()
    lines = [np.array([0.0, np.nan, 1.0]), np.array([2.0])]
    assert update_source(src, {"x": np.array([1.0, np.nan]), "xs": lines, "label": ["a", "b"]})
    assert isinstance(src.data["xs"][0], list) and same_values(src.data["xs"], [[0.0, np.nan, 1.0], [2.0]])
    serializer = Serializer(deferred=True)
    serializer.encode(src.data["xs"])
    assert serializer.buffers == []  # arrays in a list would be one buffer each
    # the same lines again (arrays, with their NaN gap) send nothing
    events.clear()
    assert not update_source(src, {"x": np.array([1.0, np.nan]), "xs": [a.copy() for a in lines], "label": ["a", "b"]})
    assert events == []


def test_wire_column_keeps_large_ragged_columns_and_non_numeric_lists():
    big = [np.zeros(RAGGED_AS_LISTS)] * 2
    assert wire_column(big) is big
    assert wire_column(["a", "b"]) == ["a", "b"]
    assert wire_column([np.array(["a"])])[0].dtype.kind == "U"
    assert same_values([[1.0, float("nan")]], [[1.0, float("nan")]])
    assert not same_values([[1.0, float("nan")]], [[1.0, 2.0]])


def _held_events(update):
    """The document events of ``update()`` on a Campbell figure: (what changed, new value)."""
    from bokeh.document.events import ModelChangedEvent

    from app.figures import TrackFigure

    fig = TrackFigure("campbell", "Campbell diagram", "frequency (Hz)")
    doc = Document()
    doc.add_root(fig.fig)
    events = []
    doc.on_change(lambda event: events.append(
        (event.attr, event.new) if isinstance(event, ModelChangedEvent) else (type(event).__name__, None)))
    update(fig)
    return fig, events


def test_a_figure_update_is_one_repaint_in_the_browser():
    """hold_render is set before the update's changes and cleared after them (the browser
    repaints the plot once, when it is cleared)."""
    data = {"lines": {"xs": [[0.0, 1.0]], "ys": [[1.0, 2.0]], "color": ["red"], "mode": ["a"]},
            "points": {"x": [0.5], "y": [1.5], "mode": ["a"]}, "marker": 0.5, "x_range": (0, 1), "y_range": (0, 2)}
    fig, events = _held_events(lambda f: f.update(data))
    assert events[0] == ("hold_render", True) and events[-1] == ("hold_render", False)
    assert sum(1 for e in events if e[0] in ("data", "ColumnDataChangedEvent")) == 2 and len(events) > 4
    assert fig.fig.hold_render is False


def test_a_new_operating_point_alone_repaints_only_the_overlay():
    """When only the operating point moves (marker, modes, selected mode), nothing holds the
    plot: its renderers are on the overlay canvas, which the browser repaints alone."""
    data = {"lines": {"xs": [[0.0, 1.0]], "ys": [[1.0, 2.0]], "color": ["red"], "mode": ["a"]},
            "points": {"x": [0.5], "y": [1.5], "mode": ["a"]}, "marker": 0.5, "x_range": (0, 1), "y_range": (0, 2)}
    moved = {**data, "points": {"x": [0.7], "y": [1.6], "mode": ["a"]}, "marker": 0.7}

    def update(f):
        f.update(data)
        n = len(events)
        f.update(moved)
        del events[:n]

    events = []
    from app import figures

    fig = figures.TrackFigure("campbell", "Campbell diagram", "frequency (Hz)")
    doc = Document()
    doc.add_root(fig.fig)
    doc.on_change(lambda event: events.append(getattr(event, "attr", type(event).__name__)))
    update(fig)
    assert "hold_render" not in events and events.count("location") == 1 and len(events) == 2
    for renderer in (fig.marker, *[r for r in fig.fig.renderers if getattr(r, "data_source", None) in
                                   (fig.sources["points"], fig.sources["selected"])]):
        assert renderer.level == "overlay"
    assert all(r.level == "glyph" for r in fig.fig.renderers if getattr(r, "data_source", None) is fig.sources["lines"])


def test_a_failing_figure_update_does_not_freeze_the_plot(monkeypatch):
    from app import figures

    data = {"lines": {"xs": [[0.0, 1.0]], "ys": [[1.0, 2.0]], "color": ["red"], "mode": ["a"]},
            "marker": 0.5, "x_range": (0, 1), "y_range": (0, 2)}

    def broken(*args):
        raise RuntimeError("broken update")

    def failing(f):
        monkeypatch.setattr(figures, "apply_changes", broken)  # fails at the first source it sends, inside the hold
        with pytest.raises(RuntimeError, match="broken update"):
            f.update(data)

    fig, events = _held_events(failing)
    assert events == [("hold_render", True), ("hold_render", False)]
    assert fig.fig.hold_render is False
