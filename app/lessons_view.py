"""The Lessons page: the published results as one-click scenarios (layout only; the state is
:mod:`app.lessons_state`, the numbers are the engine's :mod:`engine.lessons`).

For the chosen lesson the page shows its question, the settings it loads, its shareable link, the
button that loads it into the page, the comparison table (published or reference value, computed
value, difference, tolerance; computed in a worker) and what to notice and try next. Lesson texts
are shown as text (:func:`app.text.plain`).
"""
from __future__ import annotations

import pandas as pd
import panel as pn
import param

from engine.lessons import LESSONS

from .lessons_state import (PAGE_VIEWS, VIEW_TITLES, VIEW_URL_KEYS, LessonsState, lesson_link, model_settings,
                            page_settings, view_settings)
from .text import plain

__all__ = ["LessonsView", "comparison_frame", "connect_tabs", "lessons_page", "synced_view"]

_COLUMNS = ["quantity", "published / reference", "computed", "difference", "tolerance", "within", "source"]


def _number(value: float, unit: str) -> str:
    text = f"{value:.6g}"
    return f"{text} {unit}" if unit and unit != "-" else text


def comparison_frame(lesson, check=None) -> pd.DataFrame:
    """The comparison table of ``lesson``: one row per expected value; the computed columns from
    ``check`` (:class:`engine.lessons.LessonCheck`), empty before it arrives."""
    rows = []
    computed = {v.expected.key: v for v in check.values} if check is not None else {}
    for e in lesson.expected:
        v = computed.get(e.key)
        if v is not None:
            ref = _number(v.reference, e.unit)
        elif e.value is not None:
            ref = _number(e.value, e.unit)
        else:
            ref = "computed"
        if e.relation == "at_least":
            ref = "≥ " + ref
        elif e.relation == "at_most":
            ref = "≤ " + ref
        rows.append({"quantity": e.name,
                     "published / reference": ref,
                     "computed": _number(v.computed, e.unit) if v is not None else "…",
                     "difference": (f"{v.difference:+.3g}" + (f" ({100 * v.relative_difference:+.2g} %)"
                                                              if e.tolerance_kind == "relative" and v.reference
                                                              else "")) if v is not None else "",
                     "tolerance": e.tolerance_text(),
                     "within": ("yes" if v.passed else "NO") if v is not None else "",
                     "source": ("published: " if e.kind == "published" else "reference: ") + e.source})
    return pd.DataFrame(rows, columns=_COLUMNS)


#: what to press in a view that computes on request
_VIEW_HINTS = {"identification": "Press **Run identification** in its tab to simulate and identify. ",
               "map": "Press **Compute map** in its tab. ",
               "response": "Press **Compute response** in its tab when it shows an earlier result. "}


def _settings_text(lesson) -> str:
    """The settings a lesson loads, in words (Markdown of plain text)."""
    page = page_settings(lesson)
    model = model_settings(lesson)
    lines = [f"Model: {page['model']}; method: {lesson.method}; view: {VIEW_TITLES.get(lesson.view, lesson.view)}"]
    if lesson.selected_mode:
        lines.append(f"Selected mode: {lesson.selected_mode}")
    if model:
        lines.append("Settings: " + ", ".join(f"{k} = {v:g}" if isinstance(v, float) else f"{k} = {v}"
                                             for k, v in model.items()))
    shown = view_settings(lesson)
    if shown:
        lines.append("In the view: " + ", ".join(f"{k} = {v:g}" if isinstance(v, float) else f"{k} = {v}"
                                                 for k, v in shown.items()))
    return "\n".join(f"- {plain(x)}" for x in lines)


class LessonsView(pn.viewable.Viewer):
    """The Lessons tab of one session."""

    state = param.ClassSelector(class_=LessonsState)

    def __init__(self, state: LessonsState, **params):
        super().__init__(state=state, **params)
        titles = {x.title: x.id for x in LESSONS}
        self.choice = pn.widgets.Select(name="Lesson", options=titles, value=state.lesson or LESSONS[0].id,
                                        width=420, description="Choose a scenario; its comparison is computed "
                                                               "by the engine.")
        self.load_button = pn.widgets.Button(name="Load this lesson into the page", button_type="primary", width=280)
        self.title = pn.pane.Markdown("", name="lesson_title")
        self.question = pn.pane.Markdown("", name="lesson_question")
        self.settings = pn.pane.Markdown("", name="lesson_settings", styles={"font-size": "0.9em"})
        self.link = pn.pane.Markdown("", name="lesson_link")
        self.status = pn.pane.Markdown("", name="lesson_status")
        self.table = pn.pane.DataFrame(comparison_frame(LESSONS[0]), index=False, escape=True,
                                       sizing_mode="stretch_width", name="lesson_table")
        self.notice = pn.pane.Markdown("", name="lesson_notice")
        self.loaded_note = pn.pane.Markdown("", name="lesson_loaded")
        self.choice.param.watch(self._on_choice, "value")
        self.load_button.on_click(lambda event: self.state.load(self.choice.value))
        state.param.watch(self._refresh, ["lesson", "outcome", "running", "loaded"])
        if state.lesson is None:
            state.lesson = self.choice.value
        self._refresh()

    def _on_choice(self, event):
        self.state.lesson = event.new

    def _refresh(self, *events):
        s = self.state
        lesson = s.current
        if lesson is None:
            return
        if self.choice.value != lesson.id:
            self.choice.value = lesson.id
        self.title.object = "### " + plain(lesson.title)
        self.question.object = plain(lesson.question)
        self.settings.object = _settings_text(lesson)
        link = lesson_link(lesson)
        self.link.object = f"Shareable link of this lesson: [{plain(link)}]({link})"
        outcome = s.outcome
        check = outcome.check if outcome is not None and outcome.check is not None and \
            outcome.check.lesson == lesson.id else None
        if s.running and check is None:
            self.status.object = "Computing the lesson's values with the engine…"
        elif outcome is not None and outcome.error:
            self.status.object = "The lesson's values could not be computed: " + plain(outcome.error)
        elif check is not None:
            n_ok = sum(v.passed for v in check.values)
            self.status.object = (f"Computed by the engine in {outcome.seconds:.1f} s: {n_ok} of {len(check.values)} "
                                  "values within the lesson's tolerance.")
        else:
            self.status.object = ""
        self.table.object = comparison_frame(lesson, check)
        self.notice.object = ("**What to notice.** " + plain(lesson.notice)
                              + "\n\n**Try next.** " + plain(lesson.try_next))
        hint = _VIEW_HINTS.get(lesson.view, "")
        self.loaded_note.object = (f"Loaded into the page: {plain(lesson.title)}. {hint}Every control is free to "
                                   "move; the link above brings this lesson back." if s.loaded == lesson.id else "")

    def __panel__(self):
        return pn.Column(
            pn.pane.Markdown("## Lessons\nEach lesson loads a scenario into the page (model, parameters, method, "
                             "view and selected mode) and compares what the engine computes with the published "
                             "value, or, where none exists, with the model's own reference."),
            pn.Row(self.choice, self.load_button),
            self.title, self.question, self.settings, self.link, self.loaded_note,
            self.status, self.table, self.notice,
            sizing_mode="stretch_width", max_width=1400)


def connect_tabs(tabs, state: LessonsState, views=PAGE_VIEWS):
    """Keep ``tabs.active`` and ``state.view`` together (``views``: the view id of each tab, in tab
    order): the URL's ``view`` opens its tab, a click on a tab writes it."""
    views = list(views)

    def to_tabs(*events):
        if state.view in views and tabs.active != views.index(state.view):
            tabs.active = views.index(state.view)

    def to_state(event):
        if 0 <= event.new < len(views) and state.view != views[event.new]:
            state.view = views[event.new]

    state.param.watch(to_tabs, "view")
    tabs.param.watch(to_state, "active")
    to_tabs()



def lessons_page(app_state, served: bool = False) -> LessonsState:
    """The session's :class:`LessonsState`; when ``served``, its ``lesson`` and ``view`` follow the
    page URL (call after the page's own settings are synchronised, so a link's model comes first)."""
    location = pn.state.location if served else None
    state = LessonsState(app_state, location=location)
    if location is not None:
        location.sync(state, {name: name for name in LessonsState.SETTINGS})
    return state


def synced_view(view, name: str, lessons: LessonsState):
    """``view`` (a tab's view with a ``state``) with its own settings in the page URL under the
    prefix of :data:`VIEW_URL_KEYS` (``id_case``, ``map_y_points``) when the page has a location,
    so a lesson's link sets them; registered for loading without a location. Returns ``view``."""
    state = view.state
    lessons.view_states[name] = state
    if lessons.location is not None and name in VIEW_URL_KEYS:
        prefix, names = VIEW_URL_KEYS[name]
        lessons.location.sync(state, {n: prefix + n for n in names})
    return view
