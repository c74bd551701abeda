"""One self-contained HTML report of the page's current analysis: settings, notes, the mode table,
the whirl table of the selected mode, and the Campbell, damping and spectrum figures.

The report only formats what the page already has (the session's :class:`app.state.AppState`:
its results, the tables of :mod:`app.tables`, the plot data of :mod:`app.plots`): nothing is
computed. The figures are new Bokeh figures of :mod:`app.figures` filled with the same data as
the page's, embedded with BokehJS inline (``bokeh.resources.Resources(mode="inline")``), so the
file opens without a network and the figures keep their zoom, hover and PNG/SVG export. Every
text that comes from a user or a file (file names, mode names, settings) is escaped
(``html.escape``, quotes included, in the tables too).
"""
from __future__ import annotations

import datetime as _dt
import html
import io
from dataclasses import dataclass, field

import pandas as pd
import panel as pn
from bokeh.embed import components
from bokeh.resources import Resources

from engine.core.units import rad_s_to_rpm

from . import plots, tables
from .export import add_export_tools
from .figures import SpectrumFigures, TrackFigure
from .models import axis_title
from .state import METHOD_TITLES
from .text import with_unit

__all__ = ["ReportContent", "report_content", "report_html", "report_figures", "report_download", "REPORT_FILENAME"]

REPORT_FILENAME = "rotormodes-report.html"


@dataclass(frozen=True)
class ReportContent:
    """What the report shows, as text and tables (figures separately: :func:`report_figures`)."""

    title: str
    generated: str
    settings: list = field(default_factory=list)      # (name, value) pairs, plain text
    notes: list = field(default_factory=list)         # plain-text paragraphs (approximation, errors)
    details: list = field(default_factory=list)       # (name, value) of the operating state
    mode_table: pd.DataFrame = field(default_factory=pd.DataFrame)
    selected: str = ""
    whirl_table: pd.DataFrame = field(default_factory=pd.DataFrame)
    method_note: str = ""                              # what the method computes (plain text)
    campbell_table: pd.DataFrame = field(default_factory=pd.DataFrame)


def _value(v) -> str:
    if isinstance(v, bool):
        return "yes" if v else "no"
    if isinstance(v, float):
        return f"{v:.6g}"
    if isinstance(v, (tuple, list)):
        return ", ".join(_value(x) for x in v)
    return str(v)


def _settings(state, choices: dict) -> list:
    """(title, value) of the model's settings shown on the page, then the page's own (a method or
    axis shown by its title in ``choices``, as on the page's buttons)."""
    out = [("Model", state.entry.title)]
    cur = state.current
    if cur is not None:
        relevant = cur.relevance()
        for name in cur.setting_names():
            if relevant.get(name, True):
                out.append((cur.param[name].label or name, _value(getattr(cur, name))))
    upload = getattr(state, "upload", None)
    if state.entry.needs_source and upload is not None:
        out.append(("Uploaded cases", ", ".join(upload.names)))
        titles = upload.point_titles()
        if 0 <= state.upload_point < len(titles):
            out.append(("Operating point", titles[state.upload_point]))
    unit = axis_title(state.sweep_axis)[1]
    out += [(state.param.method.label, choices.get(state.method, state.method)),
            (state.param.sweep_axis.label, choices.get(state.sweep_axis, state.sweep_axis)),
            (with_unit(state.param.sweep_min.label, unit), _value(state.sweep_min)),
            (with_unit(state.param.sweep_max.label, unit), _value(state.sweep_max))]
    for name in ("sweep_points", "damping_measure", "show_reference"):
        out.append((state.param[name].label or name, _value(getattr(state, name))))
    r = state.result
    if r is not None:
        out.append(("Rotor speed of the result", f"{rad_s_to_rpm(r.rotor_speed):.3f} rpm ({r.rotor_speed:.4f} rad/s)"))
        out.append(("Rotor", "isotropic" if r.isotropic else "anisotropic"))
    return out


def report_content(state, now: _dt.datetime | None = None, choices: dict | None = None) -> ReportContent:
    """The report's text and tables from the page state (an :class:`app.state.AppState`);
    ``choices``: page titles of the method and sweep-axis values (``{"floquet": "Floquet"}``)."""
    now = now or _dt.datetime.now(_dt.timezone.utc)
    notes = [n for n in (state.point_error, state.sweep_error, state.approximation_note, state.anisotropy_note,
                         state.sweep_note) if n]
    r = state.result
    idx = state.selected_index
    return ReportContent(
        title=f"Modal analysis: {state.entry.title}",
        generated=now.strftime("%Y-%m-%d %H:%M UTC"),
        settings=_settings(state, choices or {}), notes=[str(n) for n in notes],
        details=[(str(k), str(v)) for k, v in state.details.items()],
        mode_table=tables.mode_table(r, state.reference, state.reference_matches()),
        selected=r.modes[idx].label if r is not None and idx is not None else "",
        whirl_table=tables.whirl_table(r, state.point.system if state.point else None, idx, state.max_harmonic),
        method_note=METHOD_TITLES.get(state.method, ""),
        campbell_table=tables.campbell_frame(state.campbell, state.campbell_reference))


def report_figures(state) -> list:
    """(caption, Bokeh figure) of the Campbell diagram, the damping plot and the spectrum of the
    selected mode, filled with the page's plot data (:mod:`app.plots`)."""
    s = state
    pos = s.position
    campbell = TrackFigure("campbell", "Campbell diagram", "frequency (Hz)", height=380, rays=True)
    campbell.update(plots.campbell_data(s.campbell, s.campbell_reference, s.result, s.selected_index,
                                        s.show_reference, position=pos, parameter=s.sweep_parameter))
    damping = TrackFigure("damping", "Damping (unstable below the red line)", "damping ratio (%)", height=300,
                          unstable=True)
    damping.update(plots.damping_data(s.campbell, s.campbell_reference, s.result, s.selected_index,
                                      s.damping_measure, s.show_reference, position=pos, parameter=s.sweep_parameter))
    spectrum = SpectrumFigures()
    spectrum.update(plots.spectrum_data(s.result, s.selected_index, s.spectrum_coordinates, s.spectrum_axis,
                                        s.max_harmonic))
    figs = [("Campbell diagram", campbell.fig), ("Damping", damping.fig),
            ("Harmonic spectrum of the selected mode", spectrum.amp), ("Phase of each harmonic", spectrum.phase)]
    for _, f in figs:
        f.sizing_mode = "stretch_width"
        add_export_tools(f)
    return figs


_CSS = """
body { font-family: system-ui, -apple-system, "Segoe UI", Roboto, sans-serif; margin: 2em auto; max-width: 1100px;
       color: #222; line-height: 1.4; padding: 0 1em; }
h1 { font-size: 1.6em; margin-bottom: 0.2em; } h2 { font-size: 1.25em; margin-top: 1.6em; }
.meta { color: #666; margin-top: 0; }
table { border-collapse: collapse; font-size: 0.9em; margin: 0.5em 0; }
th, td { border: 1px solid #ccc; padding: 3px 8px; text-align: left; vertical-align: top; }
th { background: #f3f3f3; } td.num { text-align: right; font-variant-numeric: tabular-nums; }
.note { background: #fff8e1; border-left: 4px solid #f0b400; padding: 0.4em 0.8em; margin: 0.4em 0; }
figure { margin: 1em 0; } figcaption { font-weight: 600; margin-bottom: 0.3em; }
@media print { .bk-toolbar, .bk-tool { display: none !important; } }
"""


def _pairs_table(rows, head=("setting", "value")) -> str:
    body = "".join(f"<tr><td>{html.escape(str(k))}</td><td>{html.escape(str(v))}</td></tr>" for k, v in rows)
    return (f"<table><thead><tr><th>{html.escape(head[0])}</th><th>{html.escape(head[1])}</th></tr></thead>"
            f"<tbody>{body}</tbody></table>")


def _frame_table(df: pd.DataFrame, digits: int = 5) -> str:
    if df is None or df.empty:
        return "<p>(none)</p>"
    # every text cell and column name escaped here (quotes too), numbers as pandas writes them
    out = df.round(digits).map(lambda v: html.escape(v) if isinstance(v, str) else v)
    out.columns = [html.escape(str(c)) for c in out.columns]
    return out.to_html(index=False, escape=False, border=0, na_rep="", classes="data")


def report_html(content: ReportContent, figures: list | None = None) -> str:
    """The report as one HTML document (figures: (caption, Bokeh model) pairs, embedded with
    BokehJS inline; none: text and tables only)."""
    e = html.escape
    parts = ["<!DOCTYPE html>", '<html lang="en"><head><meta charset="utf-8">',
             f"<title>{e(content.title)}</title>", f"<style>{_CSS}</style>"]
    fig_divs = []
    if figures:
        script, divs = components([f for _, f in figures])
        parts.append(Resources(mode="inline", components=["bokeh"]).render_js())
        parts.append(script)
        fig_divs = [(cap, div) for (cap, _), div in zip(figures, divs)]
    parts.append("</head><body>")
    parts.append(f"<h1>{e(content.title)}</h1>")
    parts.append(f'<p class="meta">Generated {e(content.generated)} by rotormodes.</p>')
    parts.append("<h2>Settings</h2>" + _pairs_table(content.settings))
    if content.method_note:
        parts.append(f"<p>Method: {e(content.method_note)}</p>")
    for n in content.notes:
        parts.append(f'<p class="note">{e(n)}</p>')
    if content.details:
        parts.append("<h2>Operating state</h2>" + _pairs_table(content.details, ("quantity", "value")))
    parts.append("<h2>Modes at the operating point</h2>" + _frame_table(content.mode_table))
    if content.selected:
        parts.append(f"<h2>Whirl direction of each blade harmonic: {e(content.selected)}</h2>"
                     + _frame_table(content.whirl_table))
    for cap, div in fig_divs:
        parts.append(f"<figure><figcaption>{e(cap)}</figcaption>{div}</figure>")
    if content.campbell_table is not None and not content.campbell_table.empty:
        n = len(content.campbell_table)
        parts.append(f"<details><summary>Campbell data ({n} rows: every tracked mode at every sweep point)</summary>"
                     + _frame_table(content.campbell_table, 6) + "</details>")
    parts.append("</body></html>")
    return "\n".join(parts)


def report_download(state, choices: dict | None = None, **params) -> pn.widgets.FileDownload:
    """The page's "Download report (HTML)" button: builds the report of ``state`` when clicked
    (``choices`` as for :func:`report_content`)."""
    def callback():
        return io.StringIO(report_html(report_content(state, choices=choices), report_figures(state)))
    params.setdefault("label", "Download report (HTML)")
    params.setdefault("button_type", "default")
    return pn.widgets.FileDownload(callback=callback, filename=REPORT_FILENAME, **params)
