"""Layout of the dashboard: widgets bound to an :class:`app.state.AppState`, plots and notes."""
from __future__ import annotations

import io
import time

import panel as pn
import param
from panel.io.state import set_curdoc

from engine.core.units import rad_s_to_rpm
from engine.core.validation import InputError

from . import plots, tables
from .accessible import label_controls
from .animation import mode_frames
from .animation_view import ModeAnimation
from .export import add_export_tools_to, install_holoviews_export
from .figures import SpectrumFigures, TrackFigure
from .in_view import Deferred, InView
from .models import axis_title
from .notes import NOTES
from .report import report_download
from .page_order import in_order
from .settings import ordered_controls
from .state import METHOD_TITLES, AppState
from .model_openfast import MAX_UPLOAD_FILE_BYTES, MAX_UPLOAD_FILES, MAX_UPLOAD_TOTAL_BYTES
from .deck_upload_view import DeckUploadBox
from .upload_guard import guard_upload
from .text import plain, with_unit
from .track_notes import manual_point_note

# the HoloViews figures of the other tabs (stability map, identification) get the PNG/SVG tools too
install_holoviews_export()

METHOD_BUTTONS = {"floquet": "Floquet", "implicit-floquet": "Implicit Floquet", "hill": "Hill", "coleman": "Coleman",
                  "mbc-average": "MBC average (OpenFAST)"}
#: short column titles of the mode table (the CSV keeps the full names; see the table's note)
TABLE_TITLES = {"frequency (Hz)": "f (Hz)", "damping ratio (%)": "ζ (%)", "log decrement": "δ",
                "Δ frequency vs isotropic (Hz)": "Δf vs iso (Hz)", "Δ damping vs isotropic (%-pt)": "Δζ vs iso (%-pt)",
                "dominant components": "dominant components"}
#: the number columns of the mode table keep these widths (px); the names and the dominant
#: components share the rest and wrap onto more lines rather than being cut
TABLE_WIDTHS = {"mode": 120, "frequency (Hz)": 80, "damping ratio (%)": 80, "log decrement": 72,
                "Δ frequency vs isotropic (Hz)": 140, "Δ damping vs isotropic (%-pt)": 160}
TABLE_WRAPPED = {"mode": {"type": "textarea"}, "dominant components": {"type": "textarea"}}
AXIS_BUTTONS = {"wind_speed": "Wind speed (schedule)", "rotor_speed": "Rotor speed",
                "operating_points": "Uploaded operating points"}

__all__ = ["Dashboard", "ModelControls"]

#: section titles of the control groups (app.settings.GROUPS)
GROUP_TITLES = {"anisotropy": "Anisotropy", "model": "Model configuration"}


def _tip(widget, text: str):
    """The widget with its tooltip: the widget's own ``description`` where it has one, else a
    tooltip icon next to it (sliders and checkboxes have no description)."""
    if "description" in widget.param:
        widget.description = text
        return widget
    return pn.Row(widget, pn.widgets.TooltipIcon(value=text, width=20, margin=(20, 0, 0, 0)),
                  sizing_mode="stretch_width")


def show(widget, shown: bool):
    """Show or hide ``widget`` in place (CSS visibility: the page layout stays as it is)."""
    value = "visible" if shown else "hidden"
    if widget.styles.get("visibility") != value:
        widget.styles = {**widget.styles, "visibility": value}


def shown(widget) -> bool:
    return widget.visible and widget.styles.get("visibility") != "hidden"


#: narrowest a plot column and the mode table get before their row wraps (px): at 1366 px the
#: table goes below the plots, at 1920 px they stand side by side
PLOT_MIN_PX = 480
TABLE_MIN_PX = 760


def _wrapping(*columns, basis):
    """A row of ``columns`` that wraps onto the next line when the window is too narrow for them
    (CSS flex-wrap, no sideways scrolling): a column with a basis grows from that width, one
    without keeps its own width."""
    for column, px in zip(columns, basis):
        column.styles = {**column.styles, "flex": f"1 1 {px}px", "min-width": "0"} if px else \
            {**column.styles, "flex": "0 0 auto"}
    return pn.FlexBox(*columns, flex_wrap="wrap", gap="10px", sizing_mode="stretch_width")


class ControlsByModel(dict):
    """Model key -> the :class:`ModelControls` of its settings object in ``models`` (key ->
    settings), built on first use and again when that object was replaced (a newly uploaded
    deck's): a new page builds only the shown model's widgets, not every model's."""

    def __init__(self, models: dict):
        super().__init__()
        self._models = models

    def __getitem__(self, key):
        settings = self._models[key]
        controls = self.get(key)
        if controls is None or controls.settings is not settings:
            controls = ModelControls(settings)
            self[key] = controls
        return controls


class ModelControls:
    """Widgets of one model's settings object, built from its params (app.settings): sliders for
    bounded numbers, number boxes for the physical constants (in a collapsed "Model constants"
    card), checkboxes for booleans. A parameter whose ``relevant_when`` is false is hidden; a number
    whose "from the schedule" toggle is on is disabled (it shows the scheduled value)."""

    def __init__(self, settings):
        self.settings = settings
        self.controls = ordered_controls(type(settings))
        self.widgets = {}
        self.rows = {}
        sections: dict = {}
        for c in self.controls:
            p = settings.param[c.name]
            if c.widget == "checkbox":
                w = pn.widgets.Checkbox.from_param(p, name=p.label)
            elif c.widget in ("slider", "int_slider"):
                lo, hi = p.softbounds or p.bounds
                cls = pn.widgets.IntSlider if c.widget == "int_slider" else pn.widgets.FloatSlider
                extra = {} if c.widget == "int_slider" else {"step": p.step or (hi - lo) / 100}
                # no value bubble over the handle (the title shows the value; a bubble covers the
                # controls below while the handle has focus)
                w = cls.from_param(p, name=p.label, start=lo, end=hi, sizing_mode="stretch_width", tooltips=False,
                                   **extra)
            else:
                w = pn.widgets.FloatInput.from_param(p, name=p.label, sizing_mode="stretch_width")
            self.widgets[c.name] = w
            self.rows[c.name] = _tip(w, p.doc)
            sections.setdefault(c.parameter.group, []).append(self.rows[c.name])
        parts = []
        for group, rows in sections.items():
            if group == "constants":
                parts.append(pn.Card(*rows, title="Model constants", collapsed=True, sizing_mode="stretch_width"))
            elif group in GROUP_TITLES:
                parts.append(pn.Column(f"#### {GROUP_TITLES[group]}", *rows, sizing_mode="stretch_width"))
            else:
                parts.extend(rows)
        self.layout = pn.Column(*parts, sizing_mode="stretch_width")
        settings.param.watch(self.refresh, list(type(settings).setting_names()))
        self.refresh()

    def refresh(self, *events):
        s = self.settings
        relevance = s.relevance()
        for c in self.controls:
            self.rows[c.name].visible = relevance[c.name]
            if c.toggles:
                self.widgets[c.toggles].disabled = bool(getattr(s, c.name))


class Dashboard(pn.viewable.Viewer):
    """The whole page for one session."""

    state = param.ClassSelector(class_=AppState)

    def __init__(self, state: AppState | None = None, **params):
        super().__init__(state=state or AppState(), **params)
        s = self.state
        self._syncing_table = False
        # ---- controls -------------------------------------------------------------------------
        self.model_select = pn.widgets.Select.from_param(
            s.param.model, options=s.model_titles(), name="Model",
            description="Model to analyse, and the turbine: the aeroelastic NREL 5-MW or IEA 15-MW turbine, your own "
                        "turbine from its zipped OpenFAST deck (upload below), the reference models of MODELS.md, "
                        "or your own OpenFAST linearisation files (upload below).")
        self.method_select = pn.widgets.RadioButtonGroup.from_param(
            s.param.method, options={METHOD_BUTTONS[m]: m for m in s.entry.methods}, name="Method",
            button_type="primary", button_style="outline",
            description="Floquet, implicit Floquet and Hill are exact for periodic systems; Coleman (and OpenFAST's "
                        "MBC average) is exact only for an isotropic rotor (otherwise the azimuth-averaged "
                        "approximation).")
        # one set of controls per model (its settings object), built when first shown: the current
        # model's is shown
        self.model_controls = ControlsByModel(s.models)
        self.controls_box = pn.Column(sizing_mode="stretch_width", name="model_controls")
        self.sweep_axis_select = pn.widgets.RadioButtonGroup.from_param(
            s.param.sweep_axis, options={AXIS_BUTTONS[a]: a for a in s.entry.axis_names}, name="Sweep versus",
            button_type="default", description=s.param.sweep_axis.doc)
        self.sweep_widgets = [
            pn.widgets.FloatInput.from_param(s.param.sweep_min, description=s.param.sweep_min.doc, width=120),
            pn.widgets.FloatInput.from_param(s.param.sweep_max, description=s.param.sweep_max.doc, width=120),
            pn.widgets.IntInput.from_param(s.param.sweep_points, description=s.param.sweep_points.doc, width=120),
        ]
        self.sweep_box = pn.Column(self.sweep_axis_select, pn.Row(*self.sweep_widgets[:2]), self.sweep_widgets[2],
                                   sizing_mode="stretch_width")
        self.hidden_modes_row = _tip(pn.widgets.Checkbox.from_param(s.param.show_hidden_modes),
                                     s.param.show_hidden_modes.doc)
        self.display_widgets = [
            pn.widgets.RadioButtonGroup.from_param(s.param.damping_measure, description=s.param.damping_measure.doc),
            _tip(pn.widgets.Checkbox.from_param(s.param.show_reference), s.param.show_reference.doc),
            self.hidden_modes_row,
        ]
        # ---- OpenFAST upload (per session) ----------------------------------------------------------
        # a plain file input: Panel's chunked FileDropper checks sizes in the browser, but its
        # extension made every page of a 10-session load benchmark 4x slower to update
        # (benchmarks/bench_load.py); one small script refuses oversized files in the browser before
        # they are sent (app.upload_guard), and the server checks them again (app.model_openfast)
        self.file_input = pn.widgets.FileInput(accept=".lin", multiple=True, name="Upload .lin files",
                                               sizing_mode="stretch_width")
        self.file_box = _tip(self.file_input, "OpenFAST .lin files (all azimuths of one or more operating points), "
                                              f"parsed in memory for this session; at most "
                                              f"{MAX_UPLOAD_FILE_BYTES // 2 ** 20} MB per file and "
                                              f"{MAX_UPLOAD_TOTAL_BYTES // 2 ** 20} MB in all.")
        guard_upload(self.file_input, MAX_UPLOAD_FILE_BYTES, MAX_UPLOAD_TOTAL_BYTES, MAX_UPLOAD_FILES)
        self.file_input.param.watch(self._on_upload, "value")
        self.deck_box = DeckUploadBox(s)
        self.upload_alert = pn.pane.Alert("", alert_type="danger", visible=False, name="upload_error")
        # which files the analysis shows (a rejected upload is cleared from the file box, so the
        # box and this line never disagree)
        self.upload_files = pn.pane.Markdown("", name="upload_files", styles={"font-size": "0.85em"},
                                             visible=False)
        self.upload_point_select = pn.widgets.Select(name="Uploaded operating point", options={}, visible=False,
                                                     description=s.param.upload_point.doc)
        self.upload_point_select.param.watch(self._on_upload_point, "value")
        self.mode_select = pn.widgets.Select(name="Selected mode", options=s.mode_labels, value=s.selected_mode or None,
                                             description="Mode shown in the spectrum and the animation (or click a "
                                                         "line in the Campbell/damping plot or a table row).")
        self.mode_select.param.watch(self._on_mode_select, "value")
        self.model_note = pn.pane.Markdown(s.entry.description, styles={"font-size": "0.9em"})
        self.method_notes = pn.pane.Markdown("", styles={"font-size": "0.85em"})
        # ---- status -----------------------------------------------------------------------------
        self.point_alert = pn.pane.Alert("", alert_type="danger", visible=False, name="point_error")
        self.sweep_alert = pn.pane.Alert("", alert_type="danger", visible=False, name="sweep_error")
        self.approx_alert = pn.pane.Alert("", alert_type="warning", visible=False, name="approximation_note")
        self.anisotropy_alert = pn.pane.Alert("", alert_type="info", visible=False, name="anisotropy_note")
        self.sweep_note_alert = pn.pane.Alert("", alert_type="info", visible=False, name="sweep_note")
        # a static bar, not an animated spinner: a CSS animation costs every browser showing the
        # page a style recalculation per frame while the point computes
        self.point_progress = pn.indicators.Progress(value=0, max=100, width=160, bar_color="info", active=False,
                                                     styles={"visibility": "hidden"}, name="point_progress")
        self._busy_since = None
        # fixed heights, and bars hidden by style rather than removed from the layout: a change of
        # their content then re-renders only themselves, not the whole page in every browser
        self.details = pn.pane.Markdown("", name="details", styles={"font-size": "0.9em", "overflow-y": "auto"},
                                        height=250, sizing_mode="stretch_width")
        self.progress = pn.indicators.Progress(value=0, max=100, width=220, bar_color="primary", active=False,
                                               styles={"visibility": "hidden"})
        self.status = pn.pane.Markdown("", name="status", margin=(0, 10), height=64, sizing_mode="stretch_width")
        # ---- plots ------------------------------------------------------------------------------
        self.campbell_fig = TrackFigure("campbell", "Campbell diagram", "frequency (Hz)", height=380, rays=True)
        self.damping_fig = TrackFigure("damping", "Damping (unstable below the red line)", "damping ratio (%)",
                                       height=300, unstable=True)
        self.campbell_fig.on_tap(lambda x, y: self._on_tap("frequency", x, y))
        self.damping_fig.on_tap(lambda x, y: self._on_tap("damping", x, y))
        self.spectrum_figs = SpectrumFigures()
        # ---- tables -----------------------------------------------------------------------------
        self.mode_table = pn.widgets.Tabulator(tables.mode_table(None), disabled=True, selectable=1, show_index=False,
                                               sizing_mode="stretch_width", height=230, name="mode_table",
                                               formatters=TABLE_WRAPPED, layout="fit_columns", titles=TABLE_TITLES,
                                               widths=TABLE_WIDTHS, frozen_columns=["mode"])
        self.mode_table.param.watch(self._on_table_selection, "selection")
        self.whirl_table = pn.widgets.Tabulator(tables.whirl_table(None, None, None), disabled=True, show_index=False,
                                                sizing_mode="stretch_width", height=260, name="whirl_table",
                                                formatters={"note": {"type": "textarea"}})  # the standstill note wraps
        self.table_download = pn.widgets.FileDownload(callback=self._table_csv, filename="modes.csv",
                                                      label="Download mode table (CSV)", button_type="default")
        self.campbell_download = pn.widgets.FileDownload(callback=self._campbell_csv, filename="campbell.csv",
                                                         label="Download Campbell data (CSV)", button_type="default")
        self.report_download = report_download(s, choices={**METHOD_BUTTONS, **AXIS_BUTTONS})
        # ---- animation --------------------------------------------------------------------------
        self.animation = ModeAnimation()
        self.animation_pane = pn.pane.Bokeh(self.animation.layout, name="animation")
        # ---- parts below the first screen: refreshed while in the browser's window, else once
        # they come into view (app.in_view)
        whirl_mark, animation_mark = (InView(height=0, margin=0, name=f"{part}_in_view")
                                      for part in ("whirl", "animation"))
        self.whirl_part = pn.Column(whirl_mark, self.whirl_table, sizing_mode="stretch_width")
        self.animation_part = pn.Column(animation_mark, self.animation.title, self.animation_pane,
                                        NOTES.card("animation"), sizing_mode="stretch_width")
        self._whirl = Deferred(whirl_mark, self._refresh_whirl, lambda: self._queue("shown"))
        self._animation = Deferred(animation_mark, self._refresh_animation, lambda: self._queue("shown"))
        # every figure's toolbar saves it as PNG and as SVG (app.export)
        add_export_tools_to(self.campbell_fig.fig, self.damping_fig.fig, self.spectrum_figs.amp,
                            self.spectrum_figs.phase, self.animation.layout)
        # ---- wiring -----------------------------------------------------------------------------
        # The refreshes are declared below with param.depends on the state's parameters. Bokeh
        # models may only change while the document is locked: widget callbacks run unlocked, so
        # every refresh is queued and flushed once on the next tick of the session's event loop
        # (which also merges bursts of changes into one update).
        self._doc = pn.state.curdoc
        if self._doc is not None:
            label_controls(self._doc)  # checkboxes and sliders named by their labels in the browser
        self._dirty: set = set()
        self._refresh_model()
        self._refresh_point()
        self._refresh_sweep(None)

    # ---- what changes what (batched by _queue) ---------------------------------------------------
    @param.depends("state.point", "state.point_error", "state.selected_mode", watch=True)
    def _point_changed(self):
        self._queue("point")

    @param.depends("state.show_hidden_modes", watch=True)
    def _hidden_modes_changed(self):
        self._queue("point", "sweep+tracks")

    @param.depends("state.sweep", watch=True)
    def _sweep_changed(self):
        self._queue("sweep+tracks")

    @param.depends("state.sweep_error", "state.sweep_progress", "state.sweep_running", "state.sweep_note",
                   watch=True)
    def _sweep_status_changed(self):
        self._queue("sweep")

    #: a point's progress is shown once it has computed this long (s); a faster point (the usual
    #: case) reaches the browser as one update with its result
    BUSY_DELAY = 0.4

    @param.depends("state.point_running", "state.point_progress", watch=True)
    def _busy_changed(self):
        if not self.state.point_running:
            self._busy_since = None
            self._queue("busy")
            return
        if self._busy_since is None:
            self._busy_since = time.monotonic()
            doc = self._doc
            if doc is not None and doc.session_context is not None:
                doc.add_timeout_callback(self._busy_check, int(1000 * self.BUSY_DELAY))
                return
        if self._show_busy():
            self._queue("busy")

    def _busy_check(self):
        if self.state.point_running:
            self._queue("busy")

    def _show_busy(self) -> bool:
        """Whether the page shows the running point's progress (at once without a served session)."""
        if not self.state.point_running or self._busy_since is None:
            return False
        doc = self._doc
        served = doc is not None and doc.session_context is not None
        return not served or time.monotonic() - self._busy_since >= self.BUSY_DELAY - 0.01

    @param.depends("state.model", "state.upload", "state.upload_error", "state.sweep_axis", "state.deck",
                   watch=True)
    def _model_changed(self):
        self._queue("model")

    @param.depends("state.damping_measure", "state.show_reference", watch=True)
    def _tracks_changed(self):
        self._queue("tracks")

    @param.depends("state.spectrum_coordinates", "state.spectrum_axis", "state.max_harmonic", watch=True)
    def _spectrum_changed(self):
        self._queue("spectrum")

    def _queue(self, *kinds):
        first = not self._dirty
        self._dirty.update(kinds)
        if not first:
            return
        doc = self._doc
        if doc is None or doc.session_context is None:
            self._flush()
        else:
            with set_curdoc(doc):
                pn.state.execute(self._flush, schedule=True)

    @in_order()
    def _flush(self):
        dirty, self._dirty = self._dirty, set()
        if "model" in dirty:
            self._refresh_model()
        if "busy" in dirty and not dirty & {"point", "sweep", "sweep+tracks"}:  # progress and status text only
            self._update_status()
        if "point" in dirty:
            self._refresh_point()  # includes tracks and spectrum
            dirty -= {"tracks", "spectrum"}
        if "sweep+tracks" in dirty:
            self._refresh_sweep(None)
        elif "sweep" in dirty:
            self._refresh_sweep()
        if "sweep+tracks" not in dirty and "tracks" in dirty and "point" not in dirty:
            self._refresh_tracks()
        if "spectrum" in dirty:
            self._refresh_spectrum()
        if "shown" in dirty:  # parts that came into view out of date
            self._whirl.catch_up()
            self._animation.catch_up()

    # ---- plot updates (data from the pure functions of app.plots) --------------------------------
    def _refresh_tracks(self, *events):
        s = self.state
        pos = s.position
        common = dict(position=pos, parameter=s.sweep_parameter, uploaded=s.entry.needs_source,
                      note=manual_point_note(s.current, s.sweep_parameter),
                      span=s.sweep.span if s.sweep is not None else None)
        self.campbell_fig.update(plots.campbell_data(s.campbell, s.campbell_reference, s.result, s.selected_index,
                                                     s.show_reference, height_px=self.campbell_fig.frame_height,
                                                     **common))
        self.damping_fig.update(plots.damping_data(s.campbell, s.campbell_reference, s.result, s.selected_index,
                                                   s.damping_measure, s.show_reference,
                                                   height_px=self.damping_fig.frame_height, **common))

    def _drawing_proportions(self):
        """The model's own drawing proportions (a turbine's rotor radius, shaft height, overhang),
        or None: the generic picture."""
        try:
            model = self.state.engine_model()
        except InputError:
            return None
        own = getattr(model, "drawing_proportions", None)
        return own() if callable(own) else None

    def _refresh_spectrum(self, *events):
        s = self.state
        self.spectrum_figs.update(plots.spectrum_data(s.result, s.selected_index, s.spectrum_coordinates,
                                                      s.spectrum_axis, s.max_harmonic))
        self._whirl()

    def _refresh_whirl(self):
        s = self.state
        self.whirl_table.value = tables.whirl_table(s.result, s.point.system if s.point else None, s.selected_index,
                                                    s.max_harmonic)

    # ---- events --------------------------------------------------------------------------------
    def _on_tap(self, quantity, x, y):
        s = self.state
        cr = s.campbell
        if cr is None or x is None:
            return
        values = cr.frequency_hz if quantity == "frequency" else plots.damping_values(cr.eigenvalues, s.damping_measure)
        t = plots.nearest_track(cr, values, x, y)
        if t is not None:
            s.select_track(t)

    def _on_upload(self, event):
        values = event.new if isinstance(event.new, list) else [event.new]
        names = self.file_input.filename
        names = names if isinstance(names, list) else [names]
        if not values or values == [None]:
            return
        if not self.state.set_upload(list(zip(names, values))):
            self.file_input.clear()  # the box shows no rejected file; the note names the analysed ones

    def _on_upload_point(self, event):
        if event.new is not None and event.new != self.state.upload_point:
            self.state.upload_point = int(event.new)

    def _on_mode_select(self, event):
        if self._syncing_table:
            return
        if event.new and event.new != self.state.selected_mode:
            self.state.selected_mode = event.new

    def _on_table_selection(self, event):
        if self._syncing_table or not event.new:
            return
        self.state.select_mode(int(event.new[0]))

    def _table_csv(self):
        s = self.state
        return io.StringIO(tables.mode_table(s.result, s.reference, s.reference_matches()).to_csv(index=False))

    def _campbell_csv(self):
        s = self.state
        return io.StringIO(tables.campbell_csv(s.campbell, s.campbell_reference))

    # ---- refreshers -------------------------------------------------------------------------------
    def _refresh_model(self, *events):
        s = self.state
        entry = s.entry
        titles = s.model_titles()
        if self.model_select.options != titles:  # an uploaded deck names its entry
            self.model_select.options = titles
        shown = [self.model_controls[s.model].layout] if s.current is not None else []
        if self.controls_box.objects != shown:  # swap only on a model change (no re-render)
            self.controls_box.objects = shown
        self.model_note.object = entry.description
        self.method_select.options = {METHOD_BUTTONS[m]: m for m in entry.methods}
        self.method_notes.object = "\n".join(f"- **{m}**: {METHOD_TITLES[m]}" for m in entry.methods)
        self.sweep_axis_select.options = {AXIS_BUTTONS[a]: a for a in entry.axis_names}
        self.sweep_box.visible = not entry.needs_source
        unit = axis_title(s.sweep_axis)[1]
        self.sweep_widgets[0].name = with_unit("Sweep from", unit)
        self.sweep_widgets[1].name = with_unit("Sweep to", unit)
        self.hidden_modes_row.visible = bool(entry.hidden_labels)
        up = s.upload
        kept = "  \nThe analysis still shows the files uploaded before." if up is not None else ""
        self.upload_alert.object = plain(s.upload_error) + kept if s.upload_error else ""
        self.upload_alert.visible = bool(s.upload_error)
        self.upload_files.object = ("Analysed: " + ", ".join(plain(t) for t in up.point_titles())
                                    if up is not None else "")
        self.upload_files.visible = up is not None
        titles = up.point_titles() if up is not None else []
        self.upload_point_select.options = {t: k for k, t in enumerate(titles)}
        self.upload_point_select.visible = entry.needs_source and len(titles) > 1
        if titles and 0 <= s.upload_point < len(titles):
            self.upload_point_select.value = s.upload_point

    def _refresh_point(self, *events):
        s = self.state
        self.point_alert.object = (plain(s.point_error)
                                   + ("  \nThe plots show the last valid result." if s.result else ""))
        self.point_alert.visible = bool(s.point_error)
        note = s.approximation_note
        self.approx_alert.object = plain(note)
        self.approx_alert.visible = bool(note)
        aniso = s.anisotropy_note
        self.anisotropy_alert.object = plain(aniso)
        self.anisotropy_alert.visible = bool(aniso)
        details = s.details
        self.details.object = ("#### Operating state\n"
                               + "\n".join(f"- **{plain(k)}**: {plain(v)}" for k, v in details.items())
                               if details else "")
        labels = s.mode_labels
        # options and value together: new options alone reset the value to the first mode, which
        # would overwrite the selected mode a link (or a lesson) set before this result arrived
        self._syncing_table = True
        try:
            if s.selected_mode in labels:
                self.mode_select.param.update(options=labels, value=s.selected_mode)
            else:
                self.mode_select.options = labels
        finally:
            self._syncing_table = False
        df = tables.mode_table(s.result, s.reference, s.reference_matches()).round(5)
        self._syncing_table = True
        try:
            self.mode_table.value = df
            idx = s.selected_index
            self.mode_table.selection = [idx] if idx is not None else []
        finally:
            self._syncing_table = False
        self._refresh_spectrum()
        self._refresh_tracks()
        self._animation()
        self._update_status()

    def _refresh_animation(self):
        s = self.state
        if s.result is not None and s.selected_index is not None:
            self.animation.update(mode_frames(s.result, s.selected_index, s.point.system, s.entry.geometry,
                                              proportions=self._drawing_proportions()))
        else:
            self.animation.update(None)

    def _refresh_sweep(self, *events):
        """Progress and errors of the sweep; also the track plots when called with ``None``."""
        s = self.state
        self.sweep_alert.object = plain(s.sweep_error)
        self.sweep_alert.visible = bool(s.sweep_error)
        self.sweep_note_alert.object = plain(s.sweep_note)
        self.sweep_note_alert.visible = bool(s.sweep_note)
        self.progress.value = int(round(100 * s.sweep_progress))
        show(self.progress, s.sweep_running)
        if events == (None,):
            self._refresh_tracks()
        self._update_status()

    def _update_status(self):
        s = self.state
        parts = []
        busy = self._show_busy()
        self.point_progress.value = int(round(100 * s.point_progress)) if busy else 0
        show(self.point_progress, busy)
        if s.result is not None:
            parts.append(f"Operating point: {rad_s_to_rpm(s.result.rotor_speed):.2f} rpm "
                         f"({s.result.rotor_speed:.3f} rad/s), method {s.result.method}, "
                         f"{'isotropic' if s.result.isotropic else 'anisotropic'} rotor; "
                         f"computed in {1000 * s.point_seconds:.0f} ms.")
        if busy:
            parts.append(f"Operating point computing (steady state, "
                         f"linearisation and {s.method}, then the isotropic reference)")
        if s.sweep_running:
            parts.append("Campbell sweep running (the bar shows its progress).")
        elif s.campbell is not None:
            parts.append(f"Campbell sweep: {len(s.campbell.values)} points in {s.sweep_seconds:.2f} s.")
        self.status.object = "  \n".join(parts)

    # ---- layout -----------------------------------------------------------------------------------
    def __panel__(self):
        s = self.state
        controls = pn.Column(
            "### Model and operating point", self.model_select, self.model_note,
            self.controls_box,
            self.deck_box.layout,
            "### OpenFAST linearisation files", self.file_box, self.upload_files, self.upload_alert,
            self.upload_point_select,
            "### Method", self.method_select,
            self.method_notes,
            "### Campbell sweep", self.sweep_box,
            "### Display", *self.display_widgets, self.mode_select,
            width=340, name="controls")
        campbell = pn.Column(
            pn.pane.Bokeh(self.campbell_fig.fig, sizing_mode="stretch_width", name="campbell"),
            pn.pane.Bokeh(self.damping_fig.fig, sizing_mode="stretch_width", name="damping"),
            pn.Row(self.campbell_download),
            NOTES.card("campbell"), NOTES.card("damping"), sizing_mode="stretch_width")
        table = pn.Column("### Modes at the operating point", self.mode_table,
                          pn.Row(self.table_download, self.report_download),
                          self.details, NOTES.card("table"), sizing_mode="stretch_width")
        spectrum = pn.Column(
            pn.Row(pn.widgets.RadioButtonGroup.from_param(s.param.spectrum_coordinates,
                                                          description=s.param.spectrum_coordinates.doc),
                   pn.widgets.RadioButtonGroup.from_param(s.param.spectrum_axis, description=s.param.spectrum_axis.doc),
                   _tip(pn.widgets.IntSlider.from_param(s.param.max_harmonic, width=200, tooltips=False),
                        s.param.max_harmonic.doc)),
            pn.pane.Bokeh(self.spectrum_figs.amp, sizing_mode="stretch_width", name="spectrum"),
            pn.pane.Bokeh(self.spectrum_figs.phase, sizing_mode="stretch_width", name="phase"),
            "#### Whirl direction of each blade harmonic", self.whirl_part,
            NOTES.card("spectrum"), NOTES.card("whirl"), sizing_mode="stretch_width")
        header = pn.pane.Markdown(
            "## Rotor modes: Campbell diagram, damping, harmonic spectra and mode shapes\n"
            "Modal analysis of a rotating three-bladed rotor with periodic coefficients "
            "(Coleman, Floquet, implicit Floquet, Hill). Settings are kept in the page address: copy it to share.",
            sizing_mode="stretch_width")
        main = pn.Column(
            header, self.point_alert, self.sweep_alert, self.approx_alert, self.anisotropy_alert, self.sweep_note_alert,
            pn.Row(self.progress, self.point_progress, self.status),
            _wrapping(campbell, pn.Column(table, sizing_mode="stretch_width"), basis=(PLOT_MIN_PX, TABLE_MIN_PX)),
            _wrapping(pn.Column("### Harmonic spectrum of the selected mode", spectrum, sizing_mode="stretch_width"),
                      pn.Column("### Mode shape animation", self.animation_part), basis=(PLOT_MIN_PX, None)),
            NOTES.card("methods"), sizing_mode="stretch_width")
        return pn.Row(controls, main, sizing_mode="stretch_width")
