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
from engine.lessons import lesson as find_lesson

from .lessons_state import (PAGE_VIEWS, VIEW_TITLES, VIEW_URL_KEYS, LessonsState, lesson_link, model_settings,
                            page_settings, view_settings)
from .page_order import in_order
from .text import plain
from .url_sync import sync_settings, url_notes

__all__ = ["LessonsView", "LessonCard", "comparison_frame", "connect_tabs", "lessons_page", "synced_view",
           "link_notes"]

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


#: what happens in a view that computes on request when a lesson is loaded into it
_VIEW_HINTS = {"identification": "Its tab runs the identification now and compares the result with the lesson's "
                                 "values. ",
               "map": "Its tab computes the map now (Cancel stops it) and compares the result with the lesson's "
                      "values. ",
               "response": "Its tab computes the response now and compares the result with the lesson's values. "}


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
        self.load_button.on_click(self._on_load)
        state.param.watch(self._refresh, ["lesson", "outcome", "running", "loaded"])
        if state.lesson is None:
            state.lesson = self.choice.value
        self._refresh()

    @in_order()
    def _on_load(self, event):
        self.state.load(self.choice.value)  # (a switch of model and tab: many changes at once)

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
    """The session's :class:`LessonsState`; when ``served``, its ``lesson``, ``view`` and ``run``
    follow the page URL (call after the page's own settings are synchronised, so a link's model
    comes first). A link with ``run`` on starts its lesson's view computation once that tab exists."""
    location = pn.state.location if served else None
    state = LessonsState(app_state, location=location)
    if location is not None:
        sync_settings(location, state)
        state.start_link_run()
    return state


def synced_view(view, name: str, lessons: LessonsState):
    """``view`` (a tab's view with a ``state``) with its own settings in the page URL
    (:data:`VIEW_URL_KEYS`: ``fr_f_max``, ``id_case``, ``map_y_points``) when the page has a location,
    registered with the lessons (a loaded lesson, or a link with ``run``, starts its computation
    now), then the view's own first computation if it has one (:meth:`first_run`). Returns the
    view under the card of the lesson loaded into it (:class:`LessonCard`)."""
    state = view.state
    if lessons.location is not None and name in VIEW_URL_KEYS:
        sync_settings(lessons.location, state, VIEW_URL_KEYS[name])
    started = lessons.register_view(name, state)
    first_run = getattr(view, "first_run", None)
    if not started and callable(first_run):
        first_run()
    return pn.Column(LessonCard(lessons, name, state), view, sizing_mode="stretch_width")


class LessonCard(pn.viewable.Viewer):
    """Above a view: the lesson loaded into it, its view's run and then the comparison of that
    run's result with the lesson's published or reference values (hidden without a lesson)."""

    def __init__(self, lessons: LessonsState, view: str, state=None, **params):
        """``state``: the view's state; a setting moved after the lesson's run marks the comparison
        as the lesson's, not the tab's current settings'."""
        super().__init__(**params)
        self.lessons, self.view = lessons, view
        self._moved = False
        self.title = pn.pane.Markdown("", name="lesson_view_title")
        self.status = pn.pane.Markdown("", name="lesson_view_status")
        self.table = pn.pane.DataFrame(comparison_frame(LESSONS[0]), index=False, escape=True,
                                       sizing_mode="stretch_width", name="lesson_view_table",
                                       classes=["lesson-view"])
        self.box = pn.Column(self.title, self.status, self.table, visible=False, sizing_mode="stretch_width",
                             styles={"border": "1px solid #c8d3e0", "border-radius": "4px", "padding": "0 10px"},
                             css_classes=["lesson-card"])
        lessons.param.watch(self._on_lesson, ["loaded", "view_status"])
        lessons.param.watch(self._refresh, ["view_outcome"])
        if state is not None and hasattr(state, "SETTINGS"):
            state.param.watch(self._on_setting, list(state.SETTINGS))
        self._refresh()

    def _on_lesson(self, *events):
        if self.lessons.view_status == "running":
            self._moved = False
        self._refresh()

    def _on_setting(self, *events):
        if self.lessons.view_status in ("done", "failed") and not self._moved:
            self._moved = True
            self._refresh()

    def _lesson(self):
        s = self.lessons
        if not s.loaded:
            return None
        lesson = find_lesson(s.loaded)
        return lesson if lesson.view == self.view else None

    def _refresh(self, *events):
        lesson = self._lesson()
        self.box.visible = lesson is not None
        if lesson is None:
            return
        s = self.lessons
        self.title.object = f"#### Lesson: {plain(lesson.title)}"
        outcome = s.view_outcome
        check = outcome.check if outcome is not None and outcome.check is not None and \
            outcome.check.lesson == lesson.id else None
        if check is not None:
            n_ok = sum(v.passed for v in check.values)
            self.status.object = (f"This tab's result compared with the lesson's values: {n_ok} of "
                                  f"{len(check.values)} within the lesson's tolerance.")
            if self._moved:
                self.status.object += (" The tab's settings moved since: the comparison is of the lesson's "
                                       "settings (load the lesson again to restore them).")
        elif outcome is not None and outcome.error:
            self.status.object = "The lesson's values could not be compared: " + plain(outcome.error)
        elif s.view_status == "comparing":
            self.status.object = "Comparing this tab's result with the lesson's values…"
        else:
            self.status.object = "Computing this tab's result with the lesson's settings…"
        self.table.object = comparison_frame(lesson, check)
        self.table.visible = check is not None

    def __panel__(self):
        return self.box


def link_notes(location) -> pn.pane.Alert:
    """The page's message about link values it could not apply (:func:`app.url_sync.url_notes`):
    hidden while there are none."""
    notes = url_notes(location)
    alert = pn.pane.Alert("", alert_type="warning", visible=False, name="link_notes", sizing_mode="stretch_width")

    def show(*events):
        alert.object = "\n".join(f"- {plain(x)}" for x in notes.message.split("\n") if x)
        alert.visible = bool(notes.message)

    doc = pn.state.curdoc

    def queue(*events):
        # a value refused while a tab is being built: shown on the next tick of the session
        if doc is not None and doc.session_context is not None:
            doc.add_next_tick_callback(show)
        else:
            show()

    notes.param.watch(queue, "message")
    show()
    return alert
