"""Figure export from the browser: every figure's toolbar saves it as PNG and as SVG.

Bokeh's SaveTool saves the canvas as PNG (here without asking for a file name); a second toolbar
action ("Save as SVG") draws the same figure into BokehJS's SVG context and downloads it:
``Bokeh.index.find_one(figure).export("svg").to_blob()`` is what the SaveTool itself does with
the figure's own backend (``PlotView.export(type)`` in BokehJS 3), so the SVG is the figure as
shown, vector text and lines, made in the browser: the server renders nothing and needs no
browser driver.
"""
from __future__ import annotations

import base64
import re

from bokeh.models import CustomAction, CustomJS, Plot, SaveTool

__all__ = ["SVG_ACTION", "add_export_tools", "add_export_tools_to", "figure_filename", "install_holoviews_export"]

#: description (tooltip, accessible name) of the SVG action in every figure's toolbar
SVG_ACTION = "Save as SVG"

_ICON = ('<svg xmlns="http://www.w3.org/2000/svg" width="24" height="24" viewBox="0 0 24 24">'
         '<rect x="1.5" y="4.5" width="21" height="15" rx="2" fill="none" stroke="#444" stroke-width="1.5"/>'
         '<text x="12" y="16" font-family="sans-serif" font-size="8.5" font-weight="bold" text-anchor="middle" '
         'fill="#444">SVG</text></svg>')
ICON = "data:image/svg+xml;base64," + base64.b64encode(_ICON.encode()).decode()

_SAVE_SVG = """
const view = Bokeh.index.find_one(fig);
if (view == null) { return; }
view.export("svg").to_blob().then((blob) => {
  const link = document.createElement("a");
  link.href = URL.createObjectURL(blob);
  link.download = filename + ".svg";
  document.body.appendChild(link);
  link.click();
  setTimeout(() => { URL.revokeObjectURL(link.href); link.remove(); }, 1000);
});
"""


def figure_filename(plot: Plot, default: str = "figure") -> str:
    """File name (without extension) of a figure: its model name without ``_figure``
    (``campbell_figure`` -> ``campbell``), else its title in lower case with ``_`` for anything
    but letters and digits, else ``default``."""
    name = (plot.name or "").removesuffix("_figure")
    if not name and plot.title is not None and getattr(plot.title, "text", ""):
        name = re.sub(r"[^A-Za-z0-9]+", "_", plot.title.text).strip("_").lower()[:60]
    return name or default


def add_export_tools(plot: Plot, filename: str | None = None) -> Plot:
    """Give ``plot`` a PNG SaveTool (``filename``.png, no prompt) and the SVG action; idempotent."""
    filename = filename or figure_filename(plot)
    saves = [t for t in plot.tools if isinstance(t, SaveTool)]
    if saves:
        for t in saves:
            t.filename = filename
    else:
        plot.add_tools(SaveTool(filename=filename, description="Save as PNG"))
    for t in saves:
        t.description = "Save as PNG"
    if not any(isinstance(t, CustomAction) and t.description == SVG_ACTION for t in plot.tools):
        plot.add_tools(CustomAction(description=SVG_ACTION, icon=ICON,
                                    callback=CustomJS(args=dict(fig=plot, filename=filename), code=_SAVE_SVG)))
    return plot


def add_export_tools_to(*roots) -> list:
    """:func:`add_export_tools` on every Bokeh figure (Plot with a toolbar) referenced by the
    Bokeh ``roots`` (figures, layouts); returns the figures."""
    plots = []
    for root in roots:
        for m in root.references():
            if isinstance(m, Plot) and m.toolbar_location is not None and m not in plots:
                plots.append(m)
    for p in plots:
        add_export_tools(p)
    return plots


_HV_ELEMENTS = ("Curve", "Scatter", "Points", "Image", "Overlay", "Spikes", "HLine", "VLine", "HLines", "VSpan",
                "Contours", "Area", "Bars", "Histogram")


def _holoviews_hook(plot, element):
    add_export_tools(plot.state)


def install_holoviews_export() -> None:
    """Every HoloViews figure drawn with Bokeh (the stability map, the identification plots) gets
    the same PNG/SVG tools, by a default ``hooks`` option of the bokeh backend's elements."""
    import holoviews as hv
    hv.renderer("bokeh")  # loads the backend and its option tree (no notebook output)
    options = [getattr(hv.opts, n)(hooks=[_holoviews_hook]) for n in _HV_ELEMENTS if hasattr(hv.opts, n)]
    hv.opts.defaults(*options, backend="bokeh")
