"""Bokeh figures of the dashboard, built once per session and updated by replacing source data.

Each class takes the dicts of :mod:`app.plots` in ``update(data)``. Model names (``name=...``)
let the browser tests find sources and figures in ``Bokeh.documents[0]``.
"""
from __future__ import annotations

from contextlib import nullcontext

from bokeh.events import Tap
from bokeh.models import BoxAnnotation, ColumnDataSource, HoverTool, Label, Legend, Range1d, Span, TapTool, Title
from bokeh.plotting import figure

from .bokeh_sync import apply_changes, held_render, source_changes, update_source
from .plots import RAY_COLOR

#: font of the line labels (app.label_layout.LABEL_GAP_PX is the line height it needs)
LABEL_FONT = "8pt"
#: labels end this many pixels left of their line's end (where a leader line runs)
LABEL_OFFSET_PX = 4

__all__ = ["TrackFigure", "SpectrumFigures"]


def _empty(*cols):
    return {c: [] for c in cols}


class TrackFigure:
    """Tracked modes versus the sweep axis (Campbell or damping): lines, labels, reference, rays,
    operating point marker, current modes, selected mode and (damping) unstable points.

    The line labels sit at the right end of their lines, right-aligned, moved apart by
    :mod:`app.plots` (in pixels of the plot area, whose height is fixed), with a leader line where
    a label moved; hovering names every line (modes, isotropic reference, excitation orders)."""

    #: pixels of a figure's height outside its plot area (title, x axis and its title)
    AXES_PX = 70
    #: the key of the isotropic reference, and its text while none is drawn (a blank line)
    KEY = "grey dashed lines: isotropic reference"
    NO_KEY = " "

    def __init__(self, name: str, title: str, y_title: str, height: int = 360, rays: bool = False,
                 unstable: bool = False):
        self.name = name
        #: height of the plot area in pixels (fixed, so that the labels can be placed in pixels)
        self.frame_height = height - self.AXES_PX
        self.fig = figure(title=title, frame_height=self.frame_height, sizing_mode="stretch_width",
                          x_range=Range1d(0, 30),
                          y_range=Range1d(0, 2), tools="pan,wheel_zoom,box_zoom,reset,save", name=f"{name}_figure",
                          x_axis_label="rotor speed (rpm)", y_axis_label=y_title)
        self.sources = {}

        def src(key, *cols):
            s = ColumnDataSource(_empty(*cols), name=f"{name}_{key}")
            self.sources[key] = s
            return s

        if unstable:
            self.fig.add_layout(BoxAnnotation(top=0, fill_color="red", fill_alpha=0.06))
            self.fig.add_layout(Span(location=0, dimension="width", line_color="red", line_width=1))
        hovers = []
        if rays:
            ray_lines = self.fig.multi_line("xs", "ys", source=src("rays", "xs", "ys", "text"), line_color="#aaaaaa",
                                            line_dash="dotted", line_width=1.5)
            hovers.append(HoverTool(renderers=[ray_lines], tooltips=[("excitation", "@text")], line_policy="nearest"))
            self.fig.text("x", "y", "text", source=src("ray_labels", "x", "y", "text"), text_font_size=LABEL_FONT,
                          text_color=RAY_COLOR, text_baseline="top", text_align="right", x_offset=-2,
                          name=f"{name}_ray_label_glyph")
        # the key of the isotropic reference above the plot area (it never covers a line): a title
        # drawn on the canvas whose text is a blank while no reference is drawn, so the plot's
        # layout never changes with it (a Bokeh Legend is page markup: showing or hiding it re-laid
        # out the whole page in the browser, and it was measured on every repaint)
        self.key = Title(text=self.NO_KEY, align="right", text_font_size=LABEL_FONT, text_font_style="normal",
                         text_color="#666666", name=f"{name}_key")
        self.fig.add_layout(self.key, "above")
        reference = self.fig.multi_line("xs", "ys", source=src("reference", "xs", "ys", "color", "mode"),
                                        line_color="#888888", line_dash="dashed", line_width=1.5)
        hovers.append(HoverTool(renderers=[reference], tooltips=[("isotropic reference", "@mode")],
                                line_policy="nearest"))
        lines = self.fig.multi_line("xs", "ys", source=src("lines", "xs", "ys", "color", "mode"), line_color="color",
                                    line_width=2.5)
        self.fig.multi_line("xs", "ys", source=src("leaders", "xs", "ys", "color"), line_color="color",
                            line_width=1)
        self.fig.text("x", "y", "text", source=src("labels", "x", "y", "y0", "text", "color"),
                      text_font_size=LABEL_FONT, text_align="right", text_baseline="middle", text_color="color",
                      x_offset=-LABEL_OFFSET_PX, background_fill_color="white", background_fill_alpha=0.75,
                      name=f"{name}_label_glyph")
        if unstable:
            self.fig.scatter("x", "y", source=src("unstable", "x", "y", "mode"), marker="x", size=10,
                             line_color="red", line_width=2)
        # the operating point on the overlay canvas (see update)
        self.marker = Span(location=0, dimension="height", line_color="black", line_dash="dashed", line_width=1.5,
                           name=f"{name}_marker", level="overlay")
        self.fig.add_layout(self.marker)
        pts = self.fig.scatter("x", "y", source=src("points", "x", "y", "mode"), size=7, color="black",
                               level="overlay")
        self.fig.scatter("x", "y", source=src("selected", "x", "y", "mode"), size=17, fill_alpha=0,
                         line_color="red", line_width=3, level="overlay")
        self.fig.add_tools(*hovers,
                           HoverTool(renderers=[lines], tooltips=[("mode", "@mode")], line_policy="nearest"),
                           HoverTool(renderers=[pts], tooltips=[("mode", "@mode"), ("value", "@y{0.0000}")]),
                           TapTool(renderers=[lines, pts]))
        self.note = Title(text="", text_font_size="9pt", text_font_style="italic", text_color="#444444",
                          visible=False, name=f"{name}_note")
        self.fig.add_layout(self.note, "above")

    def on_tap(self, callback):
        """``callback(x, y)`` in data coordinates when the user clicks the plot."""
        self.fig.on_event(Tap, lambda event: callback(event.x, event.y))

    def update(self, data: dict):
        """Show ``data`` (:func:`app.plots.campbell_data` or :func:`app.plots.damping_data`).

        The operating point's renderers (its marker, modes and selected mode) are drawn on the
        plot's overlay canvas (Bokeh level "overlay"): when only they change (a new operating point
        along the sweep's schedule) the browser repaints just that layer, not the tracks. Any other
        change repaints the plot once (:func:`app.bokeh_sync.held_render`)."""
        changes = {key: source_changes(s, data[key]) for key, s in self.sources.items() if key in data}
        settings = [(model, name, value) for model, name, value in self._settings(data)
                    if getattr(model, name) != value]
        primary = settings or any(c is not None for key, c in changes.items() if key not in self.OVERLAY)
        with held_render(self.fig) if primary else nullcontext():
            for key, c in changes.items():
                apply_changes(self.sources[key], c)
            m = data.get("marker")
            self.marker.location = float(m) if m is not None and m == m else None
            self.marker.visible = m is not None and m == m
            for model, name, value in settings:
                setattr(model, name, value)

    #: sources of the overlay-level renderers (the operating point)
    OVERLAY = ("points", "selected")

    def _settings(self, data: dict) -> list:
        """``(model, property, value)`` of the plot's ranges, axis titles, reference key and note."""
        (x0, x1), (y0, y1) = data["x_range"], data["y_range"]
        xr, yr = self.fig.x_range, self.fig.y_range
        note = data.get("note", "")
        out = [(xr, "start", x0), (xr, "end", x1), (yr, "start", y0), (yr, "end", y1),
               (self.key, "text", self.KEY if data.get("reference", {}).get("xs") else self.NO_KEY),
               (self.note, "text", note), (self.note, "visible", bool(note))]
        for title, axes in (("y_title", self.fig.yaxis), ("x_title", self.fig.xaxis)):
            if title in data:
                out += [(axis, "axis_label", data[title]) for axis in axes]
        return out


class SpectrumFigures:
    """Amplitude (log) and phase of the harmonics of the selected mode, per coordinate (named in
    a legend below the amplitude plot)."""

    #: columns of the coordinate legend
    LEGEND_COLUMNS = 4

    def __init__(self, height: int = 260):
        self.source = ColumnDataSource(_empty("x", "amplitude", "phase", "coordinate", "color", "j", "response_hz"),
                                       name="spectrum_rows")
        tips = [("coordinate", "@coordinate"), ("j", "@j"), ("response", "@response_hz{0.000} Hz"),
                ("amplitude", "@amplitude{0.0000e}"), ("phase", "@phase{0.0} deg")]
        # the legend below the plot area, in columns: every coordinate listed (the physical
        # coordinates of the turbine are 14), none covering the data; it must exist before the
        # renderer that fills it (legend_field)
        self.amp = figure(title="Harmonic spectrum", frame_height=int(height * 0.65), sizing_mode="stretch_width",
                          y_axis_type="log", x_range=Range1d(-1.0, 2.0), y_range=Range1d(1e-6, 2.0),
                          tools="pan,wheel_zoom,box_zoom,reset,save,hover",
                          tooltips=tips, name="spectrum_amplitude", y_axis_label="relative amplitude |U_j|")
        self.legend = Legend(location="top_left", orientation="horizontal", ncols=self.LEGEND_COLUMNS,
                             label_text_font_size="8pt", glyph_height=12, glyph_width=12, spacing=2, padding=4,
                             margin=2, border_line_alpha=0, name="spectrum_legend")
        self.amp.add_layout(self.legend, "below")
        self.amp.segment("x", 1e-6, "x", "amplitude", source=self.source, line_color="color", line_alpha=0.35,
                         line_width=2)
        self.amp.scatter("x", "amplitude", source=self.source, color="color", size=9, legend_field="coordinate",
                         legend_name="spectrum_legend")
        self.phase = figure(title="Phase of each harmonic", height=int(height * 0.75), sizing_mode="stretch_width",
                            x_range=self.amp.x_range, y_range=Range1d(-190, 190),
                            tools="pan,wheel_zoom,box_zoom,reset,save,hover", tooltips=tips, name="spectrum_phase",
                            y_axis_label="phase (deg)")
        self.phase.scatter("x", "phase", source=self.source, color="color", size=9)
        for f in (self.amp, self.phase):
            f.xaxis.axis_label = "response frequency (Hz)"
        self.note = Label(x=10, y=10, x_units="screen", y_units="screen", text="", text_font_size="9pt")
        self.amp.add_layout(self.note)

    def update(self, data: dict):
        with held_render(self.amp, self.phase):
            self._update(data)

    def _update(self, data: dict):
        update_source(self.source, data["rows"])
        self.amp.title.text = "Harmonic spectrum: " + data["title"]
        for f in (self.amp, self.phase):
            f.xaxis.axis_label = data["x_title"]
        xs = data["rows"]["x"]
        if xs:
            lo, hi = min(xs), max(xs)
            pad = max(0.08 * (hi - lo), 0.5 if data["x_title"] == "harmonic j" else 0.05)
            self.amp.x_range.update(start=lo - pad, end=hi + pad)
