"""Browser-side animation of a mode shape: Bokeh figures driven by a JavaScript timer.

All frames of the selected mode live in one ``ColumnDataSource`` (``mode_frames``); a
``setInterval`` timer started by the play toggle (CustomJS) copies frame k, scaled by the amplitude
slider, into the drawn sources. The server only sends new frames when the mode or operating point
changes: no round trip per frame. The drawn frame stays in the browser (BokehJS ``setv`` with
``sync: false``): synchronised, every tick of a playing animation sent the server two sources and
the caption (75 messages a second per page), and every new mode or operating point two sources,
each a message the server had to apply and answer before the page's next slider value.

The frame caption is a label drawn in the front view's canvas, and the title a Panel pane outside
the Bokeh layout: a text change of a Bokeh ``Div`` inside a Bokeh layout makes the browser
recompute the layout of the whole page (BokehJS ``compute_layout`` walks up to the root), which
for the caption meant 25 page layouts a second while the animation plays.
"""
from __future__ import annotations

import html

import numpy as np
import panel as pn
from bokeh.layouts import column, row
from bokeh.models import ColumnDataSource, CustomJS, Label, Range1d, Slider, Toggle
from bokeh.plotting import figure

from .animation import AnimationFrames
from .bokeh_sync import held_render, update_source

__all__ = ["ModeAnimation"]

_SEGMENT_COLORS = ["#555555", "#333333", "#d62728", "#1f77b4", "#2ca02c", "#9467bd", "#8c564b"]

_DRAW_JS = """
function draw(k) {
  const F = meta.data.psi.length;
  if (!F) { return; }
  k = ((k % F) + F) % F;
  const P = frames.data.rf_x.length / F;
  const a = amp.value;
  const seg = segments.data.n;
  const o = k * P;
  const views = [[front, 'rf_x', 'rf_y', 'df_x', 'df_y', front_rest],
                 [side, 'rs_x', 'rs_y', 'ds_x', 'ds_y', side_rest]];
  for (const [src, rx, ry, dx, dy, ghost] of views) {
    const RX = frames.data[rx], RY = frames.data[ry], DX = frames.data[dx], DY = frames.data[dy];
    const xs = [], ys = [], gx = [], gy = [];
    let start = 0;
    for (const n of seg) {
      const X = new Array(n), Y = new Array(n), GX = new Array(n), GY = new Array(n);
      for (let i = 0; i < n; i++) {
        const q = o + start + i;
        GX[i] = RX[q]; GY[i] = RY[q];
        X[i] = RX[q] + a * DX[q]; Y[i] = RY[q] + a * DY[q];
      }
      xs.push(X); ys.push(Y); gx.push(GX); gy.push(GY);
      start += n;
    }
    src.setv({data: {xs: xs, ys: ys, color: segments.data.color}}, {sync: false});
    ghost.setv({data: {xs: gx, ys: gy}}, {sync: false});
  }
  label.setv({text: `frame ${k + 1}/${F}   blade-1 azimuth ψ = ${meta.data.psi[k].toFixed(0)}°   ` +
                    `t = ${meta.data.time[k].toFixed(2)} s`}, {sync: false});
}
"""

_TICK_JS = _DRAW_JS + """
const st = play._rm_anim || (play._rm_anim = {k: 0, timer: null});
if (st.timer !== null) { clearInterval(st.timer); st.timer = null; }
if (play.active) {
  play.label = '❚❚ Pause';
  st.timer = setInterval(() => { st.k += speed.value; draw(Math.floor(st.k)); }, 40);
} else {
  play.label = '▶ Play';
}
"""

_REDRAW_JS = _DRAW_JS + """
const st = play._rm_anim || (play._rm_anim = {k: 0, timer: null});
draw(Math.floor(st.k));
"""


class ModeAnimation:
    """Front and side view of the turbine with play/pause, speed and amplitude (one per session)."""

    def __init__(self, height: int = 330):
        self.frames = ColumnDataSource(data={k: [] for k in ("rf_x", "rf_y", "df_x", "df_y",
                                                             "rs_x", "rs_y", "ds_x", "ds_y")},
                                       name="mode_frames")
        self.meta = ColumnDataSource(data={"psi": [], "time": []}, name="mode_frames_meta")
        self.segments = ColumnDataSource(data={"n": [], "color": []}, name="mode_segments")
        self.front = ColumnDataSource(data={"xs": [], "ys": [], "color": []}, name="mode_front")
        self.side = ColumnDataSource(data={"xs": [], "ys": [], "color": []}, name="mode_side")
        self.front_rest = ColumnDataSource(data={"xs": [], "ys": []}, name="mode_front_rest")
        self.side_rest = ColumnDataSource(data={"xs": [], "ys": []}, name="mode_side_rest")
        y_range = Range1d(-0.05, 1.95)
        figs = []
        for title, src, ghost, xr in (("Front view (looking downwind)", self.front, self.front_rest, (-0.95, 0.95)),
                                      ("Side view (wind from the left)", self.side, self.side_rest, (-0.75, 0.75))):
            fig = figure(title=title, height=height, width=int(height * (xr[1] - xr[0]) / 2.0) + 40,
                         x_range=Range1d(*xr), y_range=y_range, match_aspect=True, toolbar_location=None,
                         tools="", name="mode_view")
            fig.multi_line("xs", "ys", source=ghost, color="#cccccc", line_width=2, line_dash="dashed")
            fig.multi_line("xs", "ys", source=src, color="color", line_width=4)
            fig.axis.visible = False
            fig.grid.visible = False
            figs.append(fig)
        self.figures = tuple(figs)
        self.play = Toggle(label="▶ Play", active=False, width=110, name="mode_play")
        self.speed = Slider(title="Speed (frames per tick)", start=0.1, end=4.0, step=0.1, value=1.0, width=200,
                            tooltips=False, name="mode_speed")
        self.amplitude = Slider(title="Amplitude scale", start=0.0, end=3.0, step=0.05, value=1.0, width=200,
                                tooltips=False, name="mode_amplitude")
        self.label = Label(x=4, y=2, x_units="screen", y_units="screen", text="", text_font_size="8pt",
                           text_color="#444444", name="mode_frame_label")
        figs[0].add_layout(self.label)
        #: the title above the figures (a Panel pane: see the module docstring)
        self.title = pn.pane.HTML("", name="mode_title", css_classes=["mode-title"], width=420, height=54,
                                 margin=(0, 5))
        args = dict(frames=self.frames, meta=self.meta, segments=self.segments, front=self.front, side=self.side,
                    front_rest=self.front_rest, side_rest=self.side_rest, amp=self.amplitude, speed=self.speed,
                    label=self.label, play=self.play)
        self.play.js_on_change("active", CustomJS(args=args, code=_TICK_JS))
        redraw = CustomJS(args=args, code=_REDRAW_JS)
        self.amplitude.js_on_change("value", redraw)
        self.meta.js_on_change("data", redraw)
        self.layout = column(row(*figs), row(self.play, self.speed, self.amplitude), name="mode_animation")

    def update(self, frames: AnimationFrames | None):
        """Send the frames of a new mode (one server message); frame 0 is drawn at once."""
        with held_render(*self.figures):
            self._update(frames)

    def _update(self, frames: AnimationFrames | None):
        if frames is None:
            self.frames.data = {k: [] for k in self.frames.data}
            self.meta.data = {"psi": [], "time": []}
            self.front.data = {"xs": [], "ys": [], "color": []}
            self.side.data = {"xs": [], "ys": [], "color": []}
            self.title.object = "<b>No mode selected</b>"
            return
        segs = list(frames.segments)
        colors = [_SEGMENT_COLORS[min(i, len(_SEGMENT_COLORS) - 1)] for i in range(len(segs))]
        update_source(self.segments, {"n": segs, "color": colors})
        # float32 halves what the browser receives (drawing needs far less than 7 digits); only the
        # changed arrays are sent (the undeformed positions stay when the frame times do)
        flat = lambda a: np.ascontiguousarray(a, dtype=np.float32).ravel()  # noqa: E731
        update_source(self.frames, {"rf_x": flat(frames.rest_front_x), "rf_y": flat(frames.rest_front_y),
                                    "df_x": flat(frames.delta_front_x), "df_y": flat(frames.delta_front_y),
                                    "rs_x": flat(frames.rest_side_x), "rs_y": flat(frames.rest_side_y),
                                    "ds_x": flat(frames.delta_side_x), "ds_y": flat(frames.delta_side_y)})
        # first frame drawn on the server side too (correct before any JavaScript runs)
        a = self.amplitude.value
        for src, ghost, view in ((self.front, self.front_rest, "front"), (self.side, self.side_rest, "side")):
            x, y = frames.points(0, a, view)
            x0, y0 = frames.points(0, 0.0, view)
            bounds = np.cumsum([0] + segs)
            update_source(src, {"xs": [x[i:j] for i, j in zip(bounds[:-1], bounds[1:])],
                                "ys": [y[i:j] for i, j in zip(bounds[:-1], bounds[1:])], "color": colors})
            update_source(ghost, {"xs": [x0[i:j] for i, j in zip(bounds[:-1], bounds[1:])],
                                  "ys": [y0[i:j] for i, j in zip(bounds[:-1], bounds[1:])]})
        self.meta.data = {"psi": frames.psi_deg, "time": frames.time_s}  # always sent: triggers the browser redraw
        note = f"<br><small>{html.escape(frames.note)}</small>" if frames.note else ""
        self.title.object = (f"<b>Mode shape: {html.escape(frames.title)}</b> &nbsp; (blade 1 red, blade 2 blue, "
                             f"blade 3 green; dashed: undeformed; decay not shown){note}")
