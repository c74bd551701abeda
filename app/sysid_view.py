"""The system-identification tab: controls, Run button, progress, errors, result table, plots, notes.

The computation (simulation, identification, stabilisation, moving window: :mod:`engine.sysid`)
*and* the rendering of the HoloViews elements of :mod:`app.sysid_plots` into Bokeh figures run in a
worker thread (:class:`app.sysid_state.ThreadRunner`, one per session), so the session's event loop only
swaps finished figures in; a second Run supersedes a running one.
"""
from __future__ import annotations

import threading

import holoviews as hv
import panel as pn
import param

from . import sysid_plots as plots
from .session import is_served, session_runner
from .sysid_state import CASES, DECAY_REVOLUTIONS, METHODS, SysIdState
from .text import plain

__all__ = ["SysIdView", "render_figures", "FIGURES"]

#: figure name (Bokeh model name, used by the browser tests) -> plot function
FIGURES = {
    "sysid_singular_values": plots.singular_values_plot,
    "sysid_stabilisation": plots.stabilisation_plot,
    "sysid_signals": plots.signals_plot,
    "sysid_damping_time": plots.damping_time_plot,
    "sysid_damping_amplitude": plots.damping_amplitude_plot,
    "sysid_frequency_time": plots.frequency_time_plot,
}

# HoloViews' option and renderer machinery is global: sessions render one at a time (in their
# worker threads, never on the event loop)
_RENDER_LOCK = threading.Lock()

_NOTES = {
    "pfa": ("What does partial Floquet analysis do?", """
The free decay of a linear system is a sum of damped exponentials e^{λt}. Partial Floquet analysis
stacks the measured signals into a **Hankel matrix** H₀ (each column: a short stretch of all signals)
and the same matrix one step later, H₁ ≈ Q H₀. The **singular values** of H₀ show how many
independent exponentials the data contain (two per oscillating mode); keeping the r largest gives
a small r × r matrix Q whose eigenvalues ρ give λ = ln(ρ)/Δt: frequency and damping of every mode.
A **signal synthesis** then fits the amplitude of every mode in every signal (least squares) and
reconstructs the signals (dashed red lines) as a check. The stabilisation diagram repeats the
analysis for increasing r: physical modes stay put (filled green), noise-fitting ones wander."""),
    "cpp": ("Why does Coleman post-processing need shorter records?", """
The blade signals of a rotor are periodic in azimuth, so a mode shows up in the rotating frame at
several frequencies (ω ± Ω). **Coleman post-processing** turns the three blade signals into the
multi-blade signals a₀, a₁, b₁ (collective, cosine and sine cyclic). For an isotropic rotor these
obey a **time-invariant** system: the step matrix Q is the same at every sample, so a Hankel column
can start at every sample and a fraction of a revolution already identifies all modes (try an
analysed record of 0.5 revolutions). Without it, the system is only periodic: Q is constant only
over a **whole revolution** (the monodromy matrix), so the periodic PFA needs one column per
revolution, i.e. at least r + 1 revolutions of data, and the frequency is known only up to
multiples of Ω (the harmonic index j is identified from the mode shape). Treating the raw blade
signals as time-invariant (``pfa-lti``) spreads each mode's energy over several singular values and
gives wrong modes at rank 8."""),
    "amplitude": ("What does damping versus amplitude reveal?", """
The **moving window** repeats the identification on short windows sliding along the decay. A linear
system gives the same frequency and damping in every window while the amplitude decays: flat lines
on the linear reference (dashed). A cubic damper c·g·u̇³ acts like an amplitude-dependent linear
damper, c_eq ≈ c (1 + ¾ g ω² A²) (harmonic balance), so with g > 0 the damping is **higher at large
amplitude** and falls to the linear value as the motion decays (g < 0: the reverse, a route to
limit cycles). A cubic spring k·d·u³ similarly gives k_eq ≈ k (1 + ¾ d A²): **stiffening** (d > 0)
raises the frequency at large amplitude, **softening** lowers it. A linearised modal analysis
(Coleman/Floquet) only sees the small-amplitude limit."""),
    "reading": ("Reading the plots", """
- **Signals**: grey, the recorded blade angles θ₁..θ₃ (rad) and the tower-top displacement u_t/H during
  the 3P excitation and the free decay (dotted line: excitation off); red dashed, the
  reconstruction from the identified modes over the analysed record (green band).
- **Singular values** (log scale): a clear drop after the r-th value means r is the right rank;
  noise fills the floor.
- **Stabilisation**: frequency of every identified mode at every rank; dashed verticals are the
  linear reference frequencies.
- **Moving window**: damping ratio (%) and frequency versus the window start, and damping versus
  the mode amplitude at the window start (log axis)."""),
}


def _tip(widget, text: str):
    """The widget with its tooltip: its own ``description`` where it has one, else an icon."""
    if "description" in widget.param:
        widget.description = text
        return widget
    return pn.Row(widget, pn.widgets.TooltipIcon(value=text, width=20, margin=(20, 0, 0, 0)),
                  sizing_mode="stretch_width")


def _note(key: str) -> pn.Card:
    title, text = _NOTES[key]
    return pn.Card(pn.pane.Markdown(text.strip(), sizing_mode="stretch_width"), title=title, collapsed=True,
                   sizing_mode="stretch_width", name=f"sysid_note_{key}")


def render_figures(study) -> dict:
    """Bokeh figures of every plot of :data:`FIGURES` for ``study`` (None: placeholders), named by
    their key (thread-safe: one render at a time). A HoloViews layout (the signals) becomes a list of
    figures ``<key>_<i>`` sharing one time range: separate Bokeh roots lay out reliably inside
    Panel's tabs, a Bokeh GridPlot with responsive children did not."""
    out = {}
    with _RENDER_LOCK:
        for name, fn in FIGURES.items():
            element = fn(study)
            if isinstance(element, hv.Layout):
                figs = [hv.render(e, backend="bokeh") for e in element]
                for i, fig in enumerate(figs):
                    fig.name = f"{name}_{i}"
                    fig.x_range = figs[0].x_range
                out[name] = figs
            else:
                fig = hv.render(element, backend="bokeh")
                fig.name = name
                out[name] = fig
    return out


class SysIdView(pn.viewable.Viewer):
    """The identification tab of one session."""

    state = param.ClassSelector(class_=SysIdState)

    def __init__(self, state: SysIdState | None = None, **params):
        if state is None:
            served = is_served()
            state = SysIdState(runner=session_runner())
            if served:
                pn.state.on_session_destroyed(lambda ctx: state.shutdown())
        if state.render is None:
            state.render = render_figures
        super().__init__(state=state, **params)
        s = self.state
        # ---- controls -------------------------------------------------------------------------
        self.case_select = pn.widgets.Select.from_param(
            s.param.case, options={c.title: k for k, c in CASES.items()}, name=s.param.case.label,
            description=s.param.case.doc)
        self.method_select = pn.widgets.RadioButtonGroup.from_param(
            s.param.method, options={"PFA + Coleman": "pfa-cpp", "Periodic PFA": "pfa", "Raw as LTI": "pfa-lti"},
            button_type="primary", button_style="outline", description=s.param.method.doc)
        self.widgets = {
            "excitation_scale": _tip(pn.widgets.FloatSlider.from_param(s.param.excitation_scale, tooltips=False),
                                     s.param.excitation_scale.doc),
            "noise_percent": _tip(pn.widgets.FloatSlider.from_param(s.param.noise_percent, tooltips=False),
                                  s.param.noise_percent.doc),
            "seed": pn.widgets.IntInput.from_param(s.param.seed, description=s.param.seed.doc, width=140),
            "rank": pn.widgets.IntInput.from_param(s.param.rank, description=s.param.rank.doc, width=140),
            "record_revolutions": pn.widgets.FloatInput.from_param(s.param.record_revolutions,
                                                                   description=s.param.record_revolutions.doc),
            "window_revolutions": pn.widgets.FloatInput.from_param(s.param.window_revolutions,
                                                                   description=s.param.window_revolutions.doc),
            "rotor_speed": pn.widgets.FloatInput.from_param(s.param.rotor_speed, description=s.param.rotor_speed.doc),
        }
        self.run_button = pn.widgets.Button(name="Run identification", button_type="primary",
                                            description="Simulate the excitation and free decay, then identify "
                                                        "(takes a few seconds; runs in the background).")
        self.run_button.on_click(lambda event: self.state.run())
        # ---- status -----------------------------------------------------------------------------
        self.error_alert = pn.pane.Alert("", alert_type="danger", visible=False, name="sysid_error")
        self.stale_alert = pn.pane.Alert("Settings changed since the results below: press **Run identification**.",
                                         alert_type="info", visible=False, name="sysid_stale")
        self.progress = pn.indicators.Progress(value=0, max=100, width=240, bar_color="primary", visible=False,
                                               name="sysid_progress")
        self.status = pn.pane.Markdown("Press **Run identification** to simulate and identify.", name="sysid_status",
                                       margin=(0, 10))
        # ---- results ----------------------------------------------------------------------------
        self.table = pn.widgets.Tabulator(plots.mode_table(None), disabled=True, show_index=False, name="sysid_table",
                                          sizing_mode="stretch_width", height=180, layout="fit_data_stretch")
        figs = render_figures(None)
        self.panes = {k: pn.pane.Bokeh(fig, sizing_mode="stretch_width") for k, fig in figs.items()
                      if not isinstance(fig, list)}
        self.signal_panes = [pn.pane.Bokeh(fig, sizing_mode="stretch_width") for fig in figs["sysid_signals"]]
        self.signals_box = pn.GridBox(*self.signal_panes, ncols=2, sizing_mode="stretch_width")

        s.param.watch(self._refresh_results, ["study", "rendered"])
        s.param.watch(self._refresh_status, ["error", "running", "progress", "stale", "seconds", "runs"])
        self._refresh_status()

    # ---- refreshers -----------------------------------------------------------------------------
    def _refresh_results(self, *events):
        s = self.state
        figs = s.rendered if s.rendered is not None else render_figures(s.study)
        for k, pane in self.panes.items():
            pane.object = figs[k]
        signals = figs["sysid_signals"]
        if len(signals) == len(self.signal_panes):
            for pane, fig in zip(self.signal_panes, signals):
                pane.object = fig
        else:  # placeholder (one panel) <-> one panel per signal
            self.signal_panes = [pn.pane.Bokeh(fig, sizing_mode="stretch_width") for fig in signals]
            self.signals_box.objects = self.signal_panes
        self.table.value = plots.mode_table(s.study).round(5)

    def _refresh_status(self, *events):
        s = self.state
        self.error_alert.object = plain(s.error) + ("  \nThe results below are from the last successful run."
                                             if s.error and s.study is not None else "")
        self.error_alert.visible = bool(s.error)
        self.stale_alert.visible = bool(s.stale and s.study is not None and not s.running)
        self.progress.visible = s.running
        self.progress.value = int(round(100 * s.progress)) if s.running else 0
        if s.running:
            stage = ("simulating the excitation and free decay" if s.progress < 0.5 else
                     "identifying (PFA, stabilisation, moving window)" if s.progress < 0.8 else "drawing")
            self.status.object = f"Running: {stage} ..."
        elif s.study is not None:
            st = s.study.settings
            self.status.object = (f"Last run: {CASES[s.case].title if s.case in CASES else ''} "
                                  f"{st['method']}, rank {st['rank']}, Omega = {st['rotor_speed']:g} rad/s, "
                                  f"noise {100 * st['noise']:g} %; fit error "
                                  f"{s.study.identification.fit_error:.2e}; finished in {s.seconds:.2f} s.")
        elif s.runs:
            self.status.object = "No result yet."

    # ---- layout ---------------------------------------------------------------------------------
    def __panel__(self):
        w = self.widgets
        controls = pn.Column(
            "### Simulated record", self.case_select, w["excitation_scale"], w["noise_percent"], w["seed"],
            w["rotor_speed"],
            pn.pane.Markdown(f"Excitation f₀ cos(3ψ) for 16 revolutions, then {DECAY_REVOLUTIONS:g} revolutions of "
                             "free decay (MODELS.md, edgewise model).", styles={"font-size": "0.85em"}),
            "### Identification", self.method_select,
            pn.pane.Markdown("\n".join(f"- **{k}**: {v}" for k, v in METHODS.items()), styles={"font-size": "0.85em"}),
            w["rank"], w["record_revolutions"], w["window_revolutions"], self.run_button,
            width=340, name="sysid_controls")
        p = self.panes
        main = pn.Column(
            pn.pane.Markdown("## System identification from simulated signals\n"
                             "Excite the edgewise rotor model, let it decay freely, and identify its modes from the "
                             "signals; dashed lines are the linear modal analysis (Coleman) as reference.",
                             sizing_mode="stretch_width"),
            self.error_alert, self.stale_alert, pn.Row(self.progress, self.status),
            "### Identified modes", self.table,
            pn.Row(p["sysid_singular_values"], p["sysid_stabilisation"], sizing_mode="stretch_width"),
            self.signals_box,
            pn.Row(p["sysid_damping_time"], p["sysid_damping_amplitude"], sizing_mode="stretch_width"),
            p["sysid_frequency_time"],
            _note("pfa"), _note("cpp"), _note("amplitude"), _note("reading"), sizing_mode="stretch_width")
        return pn.Row(controls, main, sizing_mode="stretch_width")
