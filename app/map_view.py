"""The stability-map tab: two axes and their ranges, Compute / Cancel, progress, the heat map of the
damping (one mode, or the least-damped mode at every point) with contour lines and hover values;
a click on the map sets the page's operating point to that grid point.

The model and the method are those of the Modal analysis tab (its current settings); the map runs
in the server's worker processes (:class:`app.map_state.MapState`, :mod:`app.map_jobs`) and fills in
row by row.
"""
from __future__ import annotations

import holoviews as hv
import panel as pn
from panel.io.state import set_curdoc

from .map_plots import heat_map, map_grid
from .map_state import DAMPING_COLOUR, LEAST_DAMPED, MapState, model_or_none, page_values, axis_choices, track_names
from .page_order import in_order
from .state import METHOD_TITLES
from .text import plain, with_unit

__all__ = ["MapView"]

_NOTE = """
Each grid point is a full modal analysis of the model of the Modal analysis tab (its settings and
method) with the two map quantities set; a wind-speed axis follows the operating schedule (rotor
speed and pitch from the schedule). Modes are tracked over the map by mode-shape similarity (MAC):
along the horizontal axis in every row, then from row to row. The colour is the damping ratio
(red: least damped) or the frequency of the mode shown (choose with Colour), the black lines are
its contours; hover for both values, click a grid point to make it the operating point of the
Modal analysis tab.
"""


class MapView(pn.viewable.Viewer):
    """The stability-map tab of one session (module docstring)."""

    def __init__(self, app_state, **params):
        super().__init__(**params)
        self.app_state = app_state
        self.state = s = MapState(app_state)
        self._doc = pn.state.curdoc
        self._dirty = False
        self.x_select = pn.widgets.Select(name="Horizontal axis", width=300, description=s.param.x_axis.doc)
        self.y_select = pn.widgets.Select(name="Vertical axis", width=300, description=s.param.y_axis.doc)
        self.x_select.link(s, value="x_axis")
        self.y_select.link(s, value="y_axis")
        self.range_widgets = [
            pn.widgets.FloatInput.from_param(s.param.x_min, width=95), pn.widgets.FloatInput.from_param(s.param.x_max,
                                                                                                          width=95),
            pn.widgets.IntInput.from_param(s.param.x_points, width=95),
            pn.widgets.FloatInput.from_param(s.param.y_min, width=95), pn.widgets.FloatInput.from_param(s.param.y_max,
                                                                                                          width=95),
            pn.widgets.IntInput.from_param(s.param.y_points, width=95)]
        self.mode_select = pn.widgets.Select(name="Mode shown", options=[LEAST_DAMPED], value=LEAST_DAMPED, width=300,
                                             description=s.param.mode.doc)
        self.mode_select.param.watch(self._on_mode, "value")
        self.colour_select = pn.widgets.RadioButtonGroup.from_param(
            s.param.colour, name="Colour", button_type="default", description=s.param.colour.doc)
        self.compute_button = pn.widgets.Button(name="Compute map", button_type="primary", width=140)
        self.cancel_button = pn.widgets.Button(name="Cancel", button_type="default", width=100, disabled=True)
        self.compute_button.on_click(lambda e: s.compute())
        self.cancel_button.on_click(lambda e: s.cancel())
        self.progress = pn.indicators.Progress(value=0, max=100, width=240, active=False, visible=False)
        self.status = pn.pane.Markdown("", name="map_status")
        self.source = pn.pane.Markdown("", styles={"font-size": "0.9em"})
        self.alert = pn.pane.Alert("", alert_type="danger", visible=False, name="map_error")
        self.point_note = pn.pane.Markdown("", name="map_point")
        self.plot = pn.pane.HoloViews(None, sizing_mode="stretch_width", min_height=440, name="map_plot")
        s.param.watch(lambda *e: self._queue(), ["outcome", "running", "progress", "error", "note", "mode", "colour"])
        app_state.param.watch(lambda *e: self._queue(), ["model", "method", "show_hidden_modes"])
        self._refresh()

    # ---- updates (queued onto the session's event loop, as the Modal analysis tab does) ------------
    def _queue(self):
        if self._dirty:
            return
        self._dirty = True
        doc = self._doc
        if doc is None or doc.session_context is None:
            self._refresh()
        else:
            with set_curdoc(doc):
                # (a queued refresh in order; the first one is part of the tab's own rendering)
                pn.state.execute(in_order()(self._refresh), schedule=True)

    def _refresh(self):
        self._dirty = False
        s, a = self.state, self.app_state
        cls = a.entry.model_class
        options = axis_choices(cls, a.entry.fixed, model_or_none(a)) if cls is not None else {}
        if self.x_select.options != options:
            s.model_changed()
            self.x_select.options = options
            self.y_select.options = options
        self.x_select.value, self.y_select.value = s.x_axis, s.y_axis
        self.range_widgets[0].name = with_unit("from", s.unit(s.x_axis))
        self.range_widgets[1].name = with_unit("to", s.unit(s.x_axis))
        self.range_widgets[3].name = with_unit("from", s.unit(s.y_axis))
        self.range_widgets[4].name = with_unit("to", s.unit(s.y_axis))
        method = METHOD_TITLES.get(a.method, a.method)
        self.source.object = (f"**Model**: {plain(a.entry.title)}; **method**: {method} "
                              "(the settings of the Modal analysis tab).")
        self.alert.object, self.alert.visible = plain(s.error), bool(s.error)
        self.progress.value = int(round(100 * s.progress))
        self.progress.visible = self.progress.active = s.running
        self.cancel_button.disabled = not s.running
        choices = s.mode_choices()
        if self.mode_select.options != choices:
            self.mode_select.options = choices
        if s.mode not in choices:
            s.param.mode.objects = choices
            s.mode = LEAST_DAMPED
        s.param.mode.objects = choices
        self.mode_select.value = s.mode
        out = s.outcome
        parts = []
        if s.running:
            parts.append(f"Map computing: {100 * s.progress:.0f} %")
        if s.note:
            parts.append(plain(s.note))
        self.status.object = "  \n".join(parts)
        if s.map is not None:
            self._draw(out)
        elif not s.running:
            self.plot.object = None

    def _draw(self, out):
        s = self.state
        m = out.map
        names = track_names(m.labels)
        track = names.index(s.mode) if s.mode in names else None
        x, y = s.x_values(), page_values(out.y if out.y is not None else m.y)
        quantity = "Damping" if s.colour == DAMPING_COLOUR else "Frequency"
        title = (f"{quantity} of the least-damped mode" if track is None else f"{quantity} of {s.mode}") + \
                f" ({m.shape[0] * m.shape[1]} of {len(x) * len(y)} points)"
        overlay = heat_map(map_grid(m, track, x, y, s.title(m.x.name), s.title(m.y.name), title), colour=s.colour)
        tap = hv.streams.Tap(source=overlay.get(0), x=None, y=None)
        tap.add_subscriber(self._on_tap)
        self.plot.object = overlay

    def _on_mode(self, event):
        if event.new and event.new != self.state.mode:
            self.state.param.mode.objects = list(self.mode_select.options)
            self.state.mode = event.new

    def _on_tap(self, x=None, y=None):
        point = self.state.set_operating_point(x, y)
        if point is not None:
            s = self.state
            self.point_note.object = (f"Operating point set to {s.title(s.map.x.name)} = {point[0]:.4g}, "
                                      f"{s.title(s.map.y.name)} = {point[1]:.4g} (see the Modal analysis tab).")

    def __panel__(self):
        w = self.range_widgets
        controls = pn.Column(
            "### Stability map", self.source,
            self.x_select, pn.Row(*w[:3]), self.y_select, pn.Row(*w[3:]),
            pn.Row(self.compute_button, self.cancel_button), self.progress, self.status, self.mode_select,
            pn.pane.Markdown("Colour", margin=(0, 10, -10, 10)), self.colour_select,
            pn.pane.Markdown(_NOTE, styles={"font-size": "0.85em"}), width=340, name="map_controls")
        main = pn.Column(self.alert, self.plot, self.point_note, sizing_mode="stretch_width")
        return pn.Row(controls, main, sizing_mode="stretch_width")

