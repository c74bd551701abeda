"""The HTML report (app/report.py) and the figure export tools (app/export.py)."""
import re

import pandas as pd
import pytest
from bokeh.models import CustomAction, SaveTool
from bokeh.plotting import figure

from app.export import SVG_ACTION, add_export_tools, add_export_tools_to, figure_filename
from app.report import ReportContent, report_content, report_figures, report_html
from app.state import AppState

HOSTILE = '<img src=x onerror="alert(1)">'


@pytest.fixture(scope="module")
def state():
    return AppState(model="flapwise", settings={"blade_stiffness_factors_1": 1.1, "blade_stiffness_factors_2": 0.95,
                                                "blade_stiffness_factors_3": 0.95})


def test_report_has_settings_tables_and_figures(state):
    from app.views import AXIS_BUTTONS, METHOD_BUTTONS
    content = report_content(state, choices={**METHOD_BUTTONS, **AXIS_BUTTONS})
    page = report_html(content, report_figures(state))
    assert page.startswith("<!DOCTYPE html>") and page.rstrip().endswith("</html>")
    settings = dict(content.settings)
    assert settings["Model"] == "Flapwise reference model (5 DOF)" and settings["Method"] == "Floquet"
    assert settings["Blade stiffness factors: blade 1"] == "1.1" and settings["Rotor"] == "anisotropic"
    assert "<td>Blade stiffness factors: blade 1</td><td>1.1</td>" in page
    assert "<td>Sweep from (rpm)</td><td>1</td>" in page
    # the mode table: every mode's name and frequency (5 decimals, as on the page)
    for m in state.result.modes:
        assert f"<td>{m.label}</td>" in page
        assert f"<td>{round(m.frequency_hz, 5)}</td>" in page
    assert "Δ frequency vs isotropic (Hz)" in page  # the anisotropic comparison columns
    assert content.selected == state.result.modes[state.selected_index].label
    assert f"Whirl direction of each blade harmonic: {content.selected}" in page
    # the approximation/anisotropy notes of the page
    assert any("isotropic" in n for n in content.notes)
    # four embedded figures, BokehJS inline: nothing loaded from a network
    for caption in ("Campbell diagram", "Damping", "Harmonic spectrum of the selected mode", "Phase of each harmonic"):
        assert f"<figcaption>{caption}</figcaption>" in page
    assert page.count('data-root-id="') == 4
    assert not re.search(r"""<(script|link)[^>]+(src|href)=["']https?:""", page)
    assert "Bokeh.embed.embed_items" in page
    # the method in words and the Campbell data behind the figures
    assert "<p>Method: Floquet" in page
    n = len(state.campbell.labels) * len(state.campbell.values) * 2  # result and isotropic reference
    assert f"<summary>Campbell data ({n} rows" in page and "<th>sigma (1/s)</th>" in page


def test_report_escapes_user_and_file_text():
    table = pd.DataFrame({"mode": [HOSTILE], "frequency (Hz)": [0.5]})
    content = ReportContent(title=f"Modal analysis: {HOSTILE}", generated="2026-01-01 00:00 UTC",
                            settings=[("Uploaded cases", HOSTILE)], notes=[f"file {HOSTILE} rejected"],
                            details=[(HOSTILE, "1")], mode_table=table, selected=HOSTILE, whirl_table=table)
    page = report_html(content)
    assert "<img" not in page and "onerror=\"" not in page
    assert page.count("&lt;img src=x onerror=&quot;alert(1)&quot;&gt;") >= 6
    assert "<script" not in page  # no figures asked for: no script at all


def test_report_of_an_empty_page():
    s = AppState(model="openfast")  # nothing uploaded: no result
    page = report_html(report_content(s), report_figures(s))
    assert "<h2>Modes at the operating point</h2><p>(none)</p>" in page


def test_export_tools_on_a_figure():
    f = figure(name="campbell_figure", tools="pan,save")
    add_export_tools(f)
    add_export_tools(f)  # idempotent
    saves = [t for t in f.tools if isinstance(t, SaveTool)]
    svg = [t for t in f.tools if isinstance(t, CustomAction) and t.description == SVG_ACTION]
    assert len(saves) == 1 and saves[0].filename == "campbell" and saves[0].description == "Save as PNG"
    assert len(svg) == 1 and svg[0].callback.args["filename"] == "campbell" and svg[0].callback.args["fig"] is f
    assert 'export("svg")' in svg[0].callback.code
    assert figure_filename(figure()) == "figure"


def test_every_dashboard_figure_exports_png_and_svg(state):
    from app.views import Dashboard
    page = Dashboard(state)
    figs = add_export_tools_to(page.campbell_fig.fig, page.damping_fig.fig, page.spectrum_figs.amp,
                               page.spectrum_figs.phase, page.animation.layout)
    assert len(figs) == 4  # Campbell, damping, spectrum amplitude and phase (the animation has no toolbar)
    for f in figs:
        assert sum(isinstance(t, SaveTool) for t in f.tools) == 1
        assert sum(isinstance(t, CustomAction) and t.description == SVG_ACTION for t in f.tools) == 1
    names = {figure_filename(f) for f in figs}
    assert {"campbell", "damping", "spectrum_amplitude", "spectrum_phase"} <= names


def test_holoviews_and_response_figures_export_png_and_svg():
    import holoviews as hv
    from bokeh.models import Plot

    from app.export import install_holoviews_export
    from app.response_view import ResponseFigure
    install_holoviews_export()
    layout = hv.Layout([(hv.Curve([1, 2, 3]) * hv.Scatter([1, 2])).opts(title="Stability map: damping ratio"),
                        hv.Curve([2, 3]).opts(title="blade 1")])
    plots = [p for p in hv.render(layout, backend="bokeh").references() if isinstance(p, Plot)]
    assert len(plots) == 2
    for p in plots:
        assert sum(isinstance(t, CustomAction) and t.description == SVG_ACTION for t in p.tools) == 1
        assert any(isinstance(t, SaveTool) for t in p.tools)
    assert {figure_filename(p) for p in plots} == {"stability_map_damping_ratio", "blade_1"}
    rms = ResponseFigure().fig
    assert sum(isinstance(t, CustomAction) and t.description == SVG_ACTION for t in rms.tools) == 1
    assert [t.filename for t in rms.tools if isinstance(t, SaveTool)] == ["response_rms"]


def test_report_of_uploaded_files_escapes_their_names():
    """A file whose name is markup: the report shows the name, never runs it."""
    from pathlib import Path
    lin = Path(__file__).resolve().parents[2] / "engine" / "data" / "openfast-lin" / "ws00_ws03"
    s = AppState(model="flapwise", autorun=True)
    files = [(f"{HOSTILE}.{k}.lin", (lin / f"ws03.0.{k}.lin").read_bytes()) for k in (1, 13, 34)]
    assert s.set_upload(files), s.upload_error
    s.request_point()
    content = report_content(s)
    assert dict(content.settings)["Uploaded cases"] == HOSTILE
    assert len(content.mode_table) >= 10 and content.mode_table["mode"].iloc[0] == "1st tower SS"
    page = report_html(content, report_figures(s))
    assert "<img" not in page and "onerror=\"" not in page
    assert "&lt;img src=x onerror=&quot;alert(1)&quot;&gt;" in page
