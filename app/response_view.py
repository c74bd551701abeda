"""The "Frequency response" tab: input and output choice, the RMS response over the excitation
frequency (log scale) with the excited modal frequencies and side bands marked and labelled, the
per-harmonic amplitudes in the hover, and the table of attributed peaks.

The result is the engine's (:class:`app.response_jobs.ResponseJob` on the session's runner); this
module only lays it out. Figure and source names (``response_rms``, ``response_curve_<i>``,
``response_markers``, ``response_peaks``) let the browser tests read the plotted data.
"""
from __future__ import annotations

import panel as pn
import param
from bokeh.models import ColumnDataSource, HoverTool
from bokeh.plotting import figure

from . import response_plots as rp
from .export import add_export_tools
from .plots import track_color
from .response_state import MAX_OUTPUTS_SHOWN, ResponseState
from .text import plain

__all__ = ["ResponseView", "ResponseFigure"]

_NOTE = """
A harmonic force cos(2πft) on a periodic system (a rotating rotor) produces a steady response at
**f + jΩ/2π for every harmonic j**, not at f alone. The curve is the RMS of that multi-harmonic
response per unit force; the hover lists the amplitude |Y_j| of each harmonic. The response is
computed from the periodic modes (the diagonalised Hill matrix: one eigen-decomposition, then every
frequency at once), not by time simulation.

Peaks sit where the excitation meets a mode: at its modal frequency (grey dashed lines) and, for
an **anisotropic** rotor, at **side bands** f_k ± nΩ/2π (red dotted lines, e.g. "1st FW flap - 2P").
An isotropic rotor driven on a tower or nacelle coordinate shows only the modal peaks (its
multi-blade equations are time-invariant); a force on one blade is seen by the tower at f ± Ω/2π
(the blade rotates), so its peaks appear shifted by one rotor speed. Each peak in the table is
attributed to the mode and harmonic whose resonance produces it, each resonance to one peak;
"off resonance" is its distance from that resonance in half-bandwidths (the half-width of the
resonance at half power; well above 1: a maximum shaped by several modes). Where there are more
maxima than resonances, a peak names both candidates with their distances ("≈ ... or ...").
"""


def _empty(data: dict) -> dict:
    return {k: [] for k in data}


class ResponseFigure:
    """The RMS figure: one line per output (hover: the harmonics), marker segments with labels,
    peak points."""

    def __init__(self):
        self.fig = figure(title="Steady RMS response per unit force", height=430, sizing_mode="stretch_width",
                          y_axis_type="log", tools="pan,wheel_zoom,box_zoom,reset,save", name="response_rms",
                          x_axis_label="excitation frequency (Hz)", y_axis_label="RMS response per unit force")
        add_export_tools(self.fig)  # PNG and SVG from the toolbar (app.export)
        cols = rp.curve_data(None, 0)
        self.curves = [ColumnDataSource(_empty(cols), name=f"response_curve_{i}") for i in range(MAX_OUTPUTS_SHOWN)]
        self.markers = ColumnDataSource({"x": [], "y0": [], "y1": [], "text": [], "color": [], "dash": [],
                                         "kind": []}, name="response_markers")
        self.peaks = ColumnDataSource(rp.peak_data(None), name="response_peaks")
        self.fig.segment("x", "y0", "x", "y1", source=self.markers, line_color="color", line_dash="dash",
                         line_width=1.2, line_alpha=0.8)
        self.fig.text("x", "y1", "text", source=self.markers, angle=1.5708, text_font_size="8pt",
                      text_color="color", text_align="right", text_baseline="bottom", x_offset=-2)
        lines = [self.fig.line("f", "rms", source=s, line_width=2, line_color=track_color(i))
                 for i, s in enumerate(self.curves)]
        tips = [("output", "@output"), ("f", "@f{0.0000} Hz"), ("RMS", "@rms{0.000e}")]
        tips += [(f"|Y_{j}| at f{'+' if j >= 0 else '−'}{abs(j)}P", f"@{rp.harmonic_column(j)}{{0.000e}}")
                 for j in range(-rp.HOVER_HARMONICS, rp.HOVER_HARMONICS + 1)]
        self.fig.add_tools(HoverTool(renderers=lines, tooltips=tips, mode="vline", line_policy="nearest"))
        pts = self.fig.scatter("f", "rms", source=self.peaks, size=8, color="color", line_color="black")
        self.fig.add_tools(HoverTool(renderers=[pts], tooltips=[("peak", "@text"), ("output", "@output")]))

    def update(self, result, words: dict | None = None):
        """Draw ``result`` (outputs named by ``words``: coordinate name -> words)."""
        n = len(result.outputs) if result is not None else 0
        top, bottom = 0.0, None
        for i, src in enumerate(self.curves):
            data = rp.curve_data(result, i, words) if i < n else _empty(rp.curve_data(None, 0))
            src.data = dict(data)
            if i < n and len(data["rms"]):
                top = max(top, float(max(data["rms"])))
                low = float(min(data["rms"]))
                bottom = low if bottom is None else min(bottom, low)
        m = rp.marker_data(result)
        y0 = bottom if bottom else 1e-12
        y1 = top * 3 if top else 1.0
        self.markers.data = {**m, "y0": [y0] * len(m["x"]), "y1": [y1] * len(m["x"])}
        self.peaks.data = rp.peak_data(result, words)


class ResponseView(pn.viewable.Viewer):
    """The frequency-response tab of one session (its model and operating point: the dashboard's)."""

    state = param.ClassSelector(class_=ResponseState)

    def __init__(self, app_state=None, state: ResponseState | None = None, autorun: bool = True, **params):
        """``autorun``: compute at once (else :meth:`first_run`, once the page's link is applied)."""
        super().__init__(state=state or ResponseState(app_state), **params)
        s = self.state
        self.input_select = pn.widgets.Select.from_param(s.param.input, description=s.param.input.doc)
        self.output_select = pn.widgets.MultiChoice.from_param(
            s.param.output_coordinates, description=s.param.output_coordinates.doc, max_items=MAX_OUTPUTS_SHOWN)
        self.range_inputs = [pn.widgets.FloatInput.from_param(s.param.f_min, description=s.param.f_min.doc),
                             pn.widgets.FloatInput.from_param(s.param.f_max, description=s.param.f_max.doc),
                             pn.widgets.IntInput.from_param(s.param.n_points, description=s.param.n_points.doc)]
        self.harmonics_input = pn.widgets.IntInput.from_param(
            s.param.n_harmonics, description=s.param.n_harmonics.doc, placeholder="automatic", name="Harmonics N",
            css_classes=["response-harmonics"])
        self.compute_button = pn.widgets.Button(name="Compute response", button_type="primary",
                                                description="Frequency response of the model and operating point "
                                                            "set in the Modal analysis tab.")
        self.compute_button.on_click(lambda event: self.state.request())
        self.alert = pn.pane.Alert("", alert_type="danger", visible=False, name="response_error")
        self.status = pn.pane.Markdown("", name="response_status")
        self.stale_alert = pn.pane.Alert("The model or operating point changed since this result: press "
                                         "**Compute response**.", alert_type="info", visible=False,
                                         name="response_stale")
        self.figure = ResponseFigure()
        self.table = pn.widgets.Tabulator(rp.peak_table(None), disabled=True, show_index=False, name="response_table",
                                          sizing_mode="stretch_width", height=260, layout="fit_data_stretch")
        s.param.watch(self._refresh_result, ["result"])
        s.param.watch(self._refresh_status, ["error", "running", "seconds", "runs", "summary", "stale"])
        self._refresh_status()
        if autorun:
            self.first_run()

    def first_run(self):
        """The view computes when it opens (nothing when it holds a result already)."""
        if self.state.result is None and not self.state.running:
            self.state.request()

    def _refresh_result(self, *events):
        r = self.state.result
        # the outputs in words, as the choices show them (ResponseState: {words: name})
        words = {name: w for w, name in (self.state.param.output_coordinates.names or {}).items()}
        self.figure.update(r, words)
        self.table.value = rp.peak_table(r, words)

    def _refresh_status(self, *events):
        s = self.state
        last = "  \nThe plot shows the last result." if s.error and s.result is not None else ""
        self.alert.object = plain(s.error) + last
        self.alert.visible = bool(s.error)
        self.compute_button.loading = s.running
        self.stale_alert.visible = bool(s.stale and not s.running)
        r = s.result
        if s.running:
            self.status.object = "Computing the frequency response ..."
        elif r is not None:
            self.status.object = (f"{s.summary}: {len(r.frequencies_hz)} frequencies, harmonics |j| ≤ {r.n_harmonics} "
                                  f"(hypermatrix {r.hypermatrix_size}), peaks labelled by the {r.method} modes; "
                                  f"computed in {s.seconds:.2f} s.")
        else:
            self.status.object = "Press **Compute response**."

    def __panel__(self):
        controls = pn.Column("### Input and outputs", self.input_select, self.output_select,
                             "### Excitation frequencies", *self.range_inputs, self.harmonics_input,
                             self.compute_button,
                             pn.pane.Markdown("The model and operating point are those of the **Modal analysis** tab.",
                                              styles={"font-size": "0.85em"}),
                             width=340, name="response_controls")
        main = pn.Column(
            pn.pane.Markdown("## Frequency response (harmonic transfer function)", sizing_mode="stretch_width"),
            self.alert, self.stale_alert, self.status,
            pn.pane.Bokeh(self.figure.fig, sizing_mode="stretch_width"),
            "### Peaks and their modes", self.table,
            pn.Card(pn.pane.Markdown(_NOTE.strip(), sizing_mode="stretch_width"),
                    title="What do the peaks and side bands mean?", collapsed=True, sizing_mode="stretch_width",
                    name="response_note"),
            sizing_mode="stretch_width")
        return pn.Row(controls, main, sizing_mode="stretch_width")
