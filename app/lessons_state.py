"""State of the Lessons page: which lesson is shown, which view the page opens, the lesson's
comparison computed in a worker (param objects, no panel).

A lesson (:mod:`engine.lessons`) is a set of page settings: the page's own (:attr:`AppState.SETTINGS`:
model, method, selected mode, display), the current model's settings (the names of
:meth:`ModelSettings.setting_names`: rotor speed in rpm, one number per blade, "from the schedule"
toggles) and the view (tab) it opens. :func:`lesson_query` writes them as the page's URL query, in
the serialisation ``pn.state.location.sync`` uses, so a lesson is a shareable link, and
:meth:`LessonsState.load` applies that query to the page the way opening the link does: through the
location's URL synchronisation when the page is served, else by setting the same values in the same
order (model first, then its settings). Afterwards every control is the user's again.

The comparison (published or reference value, computed value, difference, tolerance) is the
engine's :func:`engine.lessons.check_lesson`, run as a :class:`LessonJob` through the session's
runner (a worker process when served), cached server-wide per lesson.

A lesson of a view computed on request (frequency response, identification, stability map:
:data:`VIEW_RUNS`) starts that view's own job when it is loaded, the one its Run button starts
(worker processes, progress, Cancel), and once the result arrives compares *that result* with the
lesson's values (``LessonJob(lesson, result)``; :attr:`LessonsState.view_outcome`, shown above the
view). A link does the same only when it says ``run=true``, which a lesson's link does: the
address the page writes as settings move keeps the flag of the link it was opened with, and a
plain settings link (without it) opens the tab without computing, so following a shared address
never starts a long computation (a map on the shared workers) the link did not ask for.
"""
from __future__ import annotations

import json
import threading
import time
import urllib.parse
from dataclasses import dataclass
from typing import Optional

import param

from engine.core.units import rad_s_to_rpm
from engine.lessons import LESSONS, LessonCheck, lesson as find_lesson
from engine.models.parameters import parameters_of

from .jobs import error_text
from .map_state import MapState
from .models import MODELS
from .response_state import ResponseState
from .runners import SyncRunner
from .settings import SCHEDULED_SUFFIX
from .state import AppState
from .sysid_state import SysIdState
from .url_sync import apply_query, url_keys

__all__ = ["LessonsState", "LessonJob", "LessonOutcome", "VIEW_TITLES", "PAGE_VIEWS", "VIEW_URL_KEYS", "VIEW_STATES",
           "VIEW_RUNS",
           "app_model_key", "model_settings", "page_settings", "view_settings", "lesson_query", "lesson_link",
           "settings_match", "clear_cache"]

#: the lesson views and the titles of the page's tabs that show them
VIEW_TITLES = {"modes": "Modal analysis", "response": "Frequency response", "identification": "System identification",
               "map": "Stability map"}

#: every view of the page (the URL's ``view``): the lesson views and the Lessons page itself
PAGE_VIEWS = (*VIEW_TITLES, "lessons")


def app_model_key(lesson) -> str:
    """The page's model (:data:`app.models.MODELS` key) of ``lesson``: the entry of the lesson's
    engine model class whose fixed arguments the lesson's parameters satisfy, the most specific one
    (``TurbineModel(aero=False)`` is the structure-only turbine)."""
    cls = lesson.model_class()
    defaults = {p.name: p.default for p in parameters_of(cls)}
    values = {**defaults, **lesson.parameters}
    fits = [m for m in MODELS.values() if m.model_class is cls and all(values.get(k) == v for k, v in m.fixed.items())]
    if not fits:
        raise ValueError(f"lesson {lesson.id!r}: no page model shows {cls.__name__} with {lesson.parameters}")
    return max(fits, key=lambda m: len(m.fixed)).key


def _settings_of(settings_cls, name, value) -> dict:
    """Settings values for declared parameter ``name`` = ``value`` (inverse of ModelSettings.arguments)."""
    p = next(q for q in parameters_of(settings_cls.model_class) if q.name == name)
    names = set(settings_cls.setting_names())
    if p.kind == "per_blade":
        return {f"{name}_{j}": float(v) for j, v in enumerate(value, start=1)}
    if p.kind == "optional_float":
        return {name + SCHEDULED_SUFFIX: True} if value is None else {name + SCHEDULED_SUFFIX: False,
                                                                       name: float(value)}
    if f"{name}_rpm" in names:
        return {f"{name}_rpm": rad_s_to_rpm(float(value))}
    if name not in names:
        raise ValueError(f"parameter {name!r} is not a setting of the page's {settings_cls.__name__}")
    return {name: value}


def model_settings(lesson, full: bool = False) -> dict:
    """The settings of the lesson's page model: its parameters (``full``: every setting, the others
    at the page's defaults)."""
    entry = MODELS[app_model_key(lesson)]
    cls = entry.settings_class
    out = {n: cls.param[n].default for n in cls.setting_names()} if full else {}
    for name, value in lesson.parameters.items():
        if name in entry.fixed:
            continue
        out.update(_settings_of(cls, name, value))
    return out


def page_settings(lesson, full: bool = False) -> dict:
    """The page settings (:attr:`AppState.SETTINGS`) of ``lesson`` (``full``: every one, the others
    at the defaults a page opened on the lesson's model has)."""
    key = app_model_key(lesson)
    entry = MODELS[key]
    out = {"model": key, "method": lesson.method}
    if lesson.selected_mode:
        out["selected_mode"] = lesson.selected_mode
    out.update(lesson.display)
    if full:
        axis = out.get("sweep_axis", entry.sweep_axes[0].name)
        lo, hi, n = entry.axis(axis).default
        base = {name: AppState.param[name].default for name in AppState.SETTINGS}
        base.update(sweep_axis=axis, sweep_min=lo, sweep_max=hi, sweep_points=n)
        out = {**base, **out}
    return out


#: the views computed on request (their own settings in the page URL, :func:`app.url_sync.url_keys`):
#: view -> its state class
VIEW_STATES = {"response": ResponseState, "identification": SysIdState, "map": MapState}

#: view -> {setting name: URL key} of its own settings (derived from the state classes' declarations)
VIEW_URL_KEYS = {view: url_keys(cls) for view, cls in VIEW_STATES.items()}

#: view -> (the state's method the view's Run button calls, the state's result it shows)
VIEW_RUNS = {"response": ("request", lambda s: s.result),
             "identification": ("run", lambda s: s.study),
             "map": ("compute", lambda s: s.map if s.outcome is not None and s.outcome.done == s.outcome.total
                     else None)}


def _case_of(settings: dict) -> str:
    """The identification case (:data:`app.sysid_state.CASES` key) with the lesson's cubic coefficients."""
    from .sysid_state import CASES
    coeffs = {k: float(settings.get(k, 0.0)) for k in ("g_t", "g_b", "d_t", "d_b")}
    for key, case in CASES.items():
        if case.coefficients == coeffs:
            return key
    raise ValueError(f"no identification case has the coefficients {coeffs}")


def view_settings(lesson, full: bool = False) -> dict:
    """The lesson's settings of its view's own state, in page units (a map's rotor-speed axis in
    rpm; names of :data:`VIEW_URL_KEYS`): the frequency response's input, outputs and range, the
    identification's case and run settings, the map's axes and grid; ``full``: every setting of
    the view, the others at their defaults. Empty for the modal-analysis view."""
    v = lesson.view_settings
    if lesson.view not in VIEW_STATES:
        return {}
    if lesson.view == "identification":
        out = {"case": _case_of(v), "method": v.get("method", "pfa-cpp"), "rank": int(v.get("rank", 8)),
               "window_revolutions": float(v.get("window_revolutions", 1.0)),
               "rotor_speed": float(lesson.parameters.get("rotor_speed", 1.0))}
    elif lesson.view == "map":
        out = {}
        for a in ("x", "y"):
            axis = v[f"{a}_axis"]
            scale = rad_s_to_rpm(1.0) if axis == "rotor_speed" else 1.0
            out.update({f"{a}_axis": axis, f"{a}_min": float(v[f"{a}_min"]) * scale,
                        f"{a}_max": float(v[f"{a}_max"]) * scale, f"{a}_points": int(v[f"{a}_points"])})
    else:
        out = {"input": v["input"], "output_coordinates": list(v["outputs"]), "f_min": float(v["f_min"]),
               "f_max": float(v["f_max"]), "n_points": int(v["n_points"])}
        if "n_harmonics" in v:
            out["n_harmonics"] = v["n_harmonics"]
    if full:
        cls = VIEW_STATES[lesson.view]
        out = {**{n: cls.param[n].default for n in cls.SETTINGS}, **out}
    return out


def _serialised(owner, name, value) -> str:
    """``value`` of parameter ``name`` as ``pn.state.location`` writes it into the URL."""
    try:
        value = owner.param[name].serialize(value)
    except Exception:
        pass
    return value if isinstance(value, str) else json.dumps(value)


def lesson_query(lesson, full: bool = False) -> dict:
    """The URL query of ``lesson`` (name -> string): page settings, the model's settings, the view
    and the lesson; ``full`` with every setting (what loading it in a session sets)."""
    settings_cls = MODELS[app_model_key(lesson)].settings_class
    out = {k: _serialised(AppState, k, v) for k, v in page_settings(lesson, full).items()}
    out.update({k: _serialised(settings_cls, k, v) for k, v in model_settings(lesson, full).items()})
    if lesson.view in VIEW_STATES:
        cls, keys = VIEW_STATES[lesson.view], VIEW_URL_KEYS[lesson.view]
        out.update({keys[k]: _serialised(cls, k, v) for k, v in view_settings(lesson, full).items()})
    if lesson.view in VIEW_RUNS:
        out["run"] = "true"   # the lesson's view computes when it opens (LessonsState.run)
    elif full:
        out["run"] = "false"
    out["view"] = lesson.view
    out["lesson"] = lesson.id
    return out


def lesson_link(lesson) -> str:
    """The shareable relative link of ``lesson`` (``?model=...&view=...&lesson=...``)."""
    return "?" + urllib.parse.urlencode(lesson_query(lesson))


# --------------------------------------------------------------------------------------------------
@dataclass(frozen=True)
class LessonOutcome:
    """The engine's comparison of one lesson (None on error), an error text, the seconds it took."""

    check: Optional[LessonCheck] = None
    error: str = ""
    seconds: float = 0.0


_CACHE: dict = {}
_CACHE_LOCK = threading.Lock()


def clear_cache():
    """Forget the cached comparisons (benchmarks and tests measure cold runs)."""
    with _CACHE_LOCK:
        _CACHE.clear()


@dataclass(frozen=True)
class LessonJob:
    """Compute lesson ``lesson_id``'s compared values (runner job: ``job(should_stop, progress)``);
    with ``result``, the lesson view's own result (what its Run computed) is compared, not
    recomputed (:func:`engine.lessons.check_lesson`)."""

    lesson_id: str
    result: object = None

    def cached(self) -> Optional[LessonOutcome]:
        if self.result is not None:
            return None
        with _CACHE_LOCK:
            return _CACHE.get(self.lesson_id)

    def store(self, outcome: LessonOutcome) -> None:
        if outcome.check is not None and self.result is None:
            with _CACHE_LOCK:
                _CACHE[self.lesson_id] = outcome

    def failed(self, message: str) -> LessonOutcome:
        return LessonOutcome(error=f"Computation failed: {message}")

    def __call__(self, should_stop=None, progress=None) -> LessonOutcome:
        from engine.lessons import check_lesson
        t0 = time.perf_counter()
        try:
            check = check_lesson(find_lesson(self.lesson_id), self.result)
        except Exception as exc:  # shown on the page; the session keeps working
            return LessonOutcome(error=error_text(exc), seconds=time.perf_counter() - t0)
        return LessonOutcome(check=check, seconds=time.perf_counter() - t0)


# --------------------------------------------------------------------------------------------------
class LessonsState(param.Parameterized):
    """The Lessons page of one session (independent of any widget).

    ``lesson`` and ``view`` are in the page URL (``?view=modes&lesson=iced-blade``): the lesson shown
    on the Lessons page and the view (tab) the page shows (None: the first tab).
    """

    lesson = param.Selector(default=None, objects=[x.id for x in LESSONS], allow_None=True, label="Lesson",
                            doc="The lesson shown on the Lessons page.")
    view = param.Selector(default=None, objects=list(PAGE_VIEWS), allow_None=True, label="View",
                          doc="The view (tab) the page shows.")

    run = param.Boolean(default=False, label="Compute the view",
                        doc="The view the page opens computes when it opens (a lesson's link says so).")

    outcome = param.Parameter(default=None, precedence=-1, doc="LessonOutcome of the shown lesson.")
    running = param.Boolean(default=False, precedence=-1)
    loaded = param.String(default="", precedence=-1, doc="Id of the lesson last loaded into the page.")
    view_outcome = param.Parameter(default=None, precedence=-1,
                                   doc="LessonOutcome of the loaded lesson compared with its view's own result.")
    view_status = param.String(default="", precedence=-1, doc="Where the loaded lesson's view run stands.")

    #: the URL keys of this state
    SETTINGS = ("lesson", "view", "run")

    def __init__(self, app_state: Optional[AppState] = None, runner=None, location=None, **params):
        self.app_state = app_state
        self.runner = runner or (app_state.runner if app_state is not None else SyncRunner())
        self.location = location
        #: view -> its state object (identification, map), for loading without a location
        self.view_states = {}
        #: lesson whose view run is to start once its view's state exists; the run awaited
        self._pending = None
        self._awaiting = None
        super().__init__(**params)
        self.param.watch(lambda event: self.request(), "lesson")
        if self.lesson is not None:
            self.request()

    @property
    def current(self):
        """The shown lesson (None before one is chosen)."""
        return find_lesson(self.lesson) if self.lesson is not None else None

    def request(self):
        """Compute the shown lesson's comparison (a newer request supersedes an older one)."""
        if self.lesson is None:
            self.outcome = None
            return
        self.running = True
        self.runner.submit("lesson", LessonJob(self.lesson), self._apply)

    def _apply(self, outcome: LessonOutcome):
        with param.parameterized.batch_call_watchers(self):
            self.outcome = outcome
            self.running = False

    def load(self, lesson_id: Optional[str] = None):
        """Load lesson ``lesson_id`` (default the shown one) into the page: its full query applied as
        opening its link would (through the location when served), then its view opened."""
        lesson = find_lesson(lesson_id or self.lesson)
        query = lesson_query(lesson, full=True)
        if self.location is not None:
            # the same path as a link: the location applies the query to every synced object. The
            # model first, alone: switching it swaps the model's settings in the URL (the old model's
            # keys leave it, and the models share some names), so they are applied once it is current
            if self.app_state is not None and self.app_state.model != query["model"]:
                self.location.update_query(model=query["model"])
            apply_query(self.location, query)
        else:
            self._apply_settings(lesson)
        self._settle(lesson)
        self.param.update(lesson=lesson.id, view=lesson.view, loaded=lesson.id)
        self.start_run(lesson.id)

    # ---- the loaded lesson's view: its own computation, then the comparison -----------------------
    def register_view(self, name: str, state) -> bool:
        """The state of view ``name`` exists (its tab was opened): start the run a lesson asked for;
        returns whether one started."""
        self.view_states[name] = state
        if name in VIEW_RUNS:
            state.param.watch(lambda event, name=name: self._view_done(name), "running")
        pending, self._pending = self._pending, None
        if pending is not None and find_lesson(pending).view == name:
            return self.start_run(pending)
        return False

    def start_link_run(self) -> bool:
        """A link with ``run`` on opened the page: its lesson's view computes (when the link names a
        lesson of that view; once its tab exists)."""
        if self.run and self.lesson is not None and find_lesson(self.lesson).view == self.view:
            return self.start_run(self.lesson)
        return False

    def start_run(self, lesson_id: str) -> bool:
        """Start the computation of lesson ``lesson_id``'s view (the job its Run button starts, on
        the view's state, with its progress and Cancel); the comparison follows when the result
        arrives. Nothing for a view that computes by itself (modal analysis)."""
        lesson = find_lesson(lesson_id)
        if lesson.view not in VIEW_RUNS:
            return False
        state = self.view_states.get(lesson.view)
        self.param.update(view_outcome=None, view_status="")
        if state is None:
            self._pending = lesson.id        # its tab is built when it opens
            return False
        method, _ = VIEW_RUNS[lesson.view]
        self._awaiting = lesson.id
        self.view_status = "running"
        getattr(state, method)()
        if not state.running:                 # refused before it started (its tab shows why)
            self._view_done(lesson.view)
        return True

    def _view_done(self, name: str):
        """The view's run finished: compare its result with the lesson's values (a worker job)."""
        state = self.view_states.get(name)
        lesson_id = self._awaiting
        if state is None or state.running or lesson_id is None or find_lesson(lesson_id).view != name:
            return
        self._awaiting = None
        result = VIEW_RUNS[name][1](state)
        if result is None:
            self.param.update(view_status="failed", view_outcome=LessonOutcome(
                error="the view computed no result to compare (its tab shows why)"))
            return
        self.view_status = "comparing"
        self.runner.submit("lesson-view", LessonJob(lesson_id, result), self._apply_view)

    def _apply_view(self, outcome: LessonOutcome):
        self.param.update(view_outcome=outcome, view_status="failed" if outcome.error else "done")

    def _settle(self, lesson):
        """Page settings a model change reset to the new model's defaults because they were already
        equal to the lesson's (the method when it did not change): set them again, the method first
        (a lesson names its method, so it is the user's choice, as in a link that names it)."""
        s = self.app_state
        if s is None:
            return
        wrong = {k: v for k, (_, v) in settings_match(s, lesson).items() if k in AppState.SETTINGS}
        if "method" in wrong:
            s.method = wrong.pop("method")
        if wrong:
            s.param.update(**wrong)

    def _apply_settings(self, lesson):
        """Without a location: the lesson's page settings, then its model's settings, then its
        view's (when that view's state is registered in :attr:`view_states`), in that order."""
        s = self.app_state
        if s is None:
            return
        s.param.update(**page_settings(lesson, full=True))
        cur = s.current
        if cur is not None:
            cur.param.update(**model_settings(lesson, full=True))
        target = self.view_states.get(lesson.view)
        if target is not None:
            target.param.update(**view_settings(lesson, full=True))


def settings_match(app_state: AppState, lesson) -> dict:
    """Setting name -> (page value, lesson value) of every page or model setting of ``lesson`` the
    page does not hold (empty: the page shows the lesson's settings)."""
    out = {}
    for k, v in page_settings(lesson).items():
        if getattr(app_state, k) != v:
            out[k] = (getattr(app_state, k), v)
    cur = app_state.current
    for k, v in model_settings(lesson).items():
        got = getattr(cur, k, None) if cur is not None else None
        same = got == v or (isinstance(v, float) and got is not None and abs(got - v) <= 1e-9 * max(1.0, abs(v)))
        if not same:
            out[k] = (got, v)
    return out

