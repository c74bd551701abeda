"""Controls named by their visible labels, for assistive technology and tests (no physics).

Bokeh renders a checkbox as an ``<input>`` next to a ``<div>`` holding its label (not associated)
and a slider as a title ``<div>`` above a ``role="slider"`` handle without a name, so a screen
reader announces "checkbox" and "slider" and ``get_by_label("Gravity")`` finds nothing. Text
inputs and selects are fine (Bokeh renders ``<label for="input">`` and the input's id).

:data:`LABEL_CONTROLS_JS` runs once per page (on the document's ``document_ready`` event): it
wraps the ``render`` of Bokeh's checkbox and slider views so that every rendered control gets an
``aria-label`` with its label text (the slider's title without its value), and labels the views
already on the page; Escape closes open tooltips. It costs one attribute per control per render
and one key listener: no timers, no observers.
"""
from __future__ import annotations

from bokeh.models import CustomJS

__all__ = ["LABEL_CONTROLS_JS", "label_controls"]

LABEL_CONTROLS_JS = r"""
if (!window.__rotormodes_labelled) {
  window.__rotormodes_labelled = true;
  const name_of = (view) => {
    const m = view.model;
    if (m == null) return null;
    if (typeof m.label === "string" && m.label.length) return m.label;
    if (typeof m.title === "string" && m.title.length) return m.title;
    return null;
  };
  const label = (view) => {
    const name = name_of(view);
    if (name == null) return;
    const root = view.shadow_el ?? view.el;
    if (root == null) return;
    for (const el of root.querySelectorAll("input[type=checkbox], .noUi-handle")) {
      el.setAttribute("aria-label", name);
    }
  };
  const registry = Bokeh.Models;
  for (const kind of ["Checkbox", "Switch", "Slider", "RangeSlider", "DateSlider", "DateRangeSlider"]) {
    const model = registry.get != null ? registry.get(kind) : null;
    const view = model?.prototype?.default_view;
    if (view == null || view.prototype.__labelled) continue;
    const render = view.prototype.render;
    view.prototype.render = function (...args) {
      const out = render.apply(this, args);
      try { label(this); } catch (e) { /* a control without a label */ }
      return out;
    };
    view.prototype.__labelled = true;
  }
  // Escape closes every open tooltip (a hover text must be dismissible without moving the mouse)
  document.addEventListener("keydown", (event) => {
    if (event.key !== "Escape" || Bokeh.index == null) return;
    for (const view of Bokeh.index.all_views()) {
      if (view.model?.type === "Tooltip" && view.model.visible) view.model.visible = false;
    }
  });
  if (Bokeh.index != null && typeof Bokeh.index.all_views === "function") {
    for (const view of Bokeh.index.all_views()) {
      try { label(view); } catch (e) { /* not a control */ }
    }
  }
}
"""


def label_controls(doc) -> None:
    """Run :data:`LABEL_CONTROLS_JS` when ``doc`` (a Bokeh document) is ready in the browser."""
    doc.js_on_event("document_ready", CustomJS(code=LABEL_CONTROLS_JS))
