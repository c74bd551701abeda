"""State of the frequency-response view of one session (param, no panel): the chosen input and
outputs, the frequency range, the latest result. The model and operating point are the dashboard's
(:meth:`app.state.AppState.engine_model`); the computation is a :class:`app.response_jobs.ResponseJob`
on the session's runner (worker processes when served)."""
from __future__ import annotations

import param

from engine.core.validation import InputError
from engine.methods.forced_response import MAX_HARMONICS, check_harmonics
from engine.methods.frequency_response import MAX_FREQUENCIES, frequency_grid
from engine.modal.labels import coordinate_label

from .outcomes import error_text
from .response_jobs import ResponseJob, ResponseOutcome, defaults_for

__all__ = ["ResponseState", "MAX_OUTPUTS_SHOWN"]

#: outputs drawn at once
MAX_OUTPUTS_SHOWN = 6


class ResponseState(param.Parameterized):
    """``ResponseState(app_state)``; :meth:`request` computes for the dashboard's current model."""

    app_state = param.Parameter(precedence=-1)
    input = param.Selector(default=None, objects=[], check_on_set=False, label="Input",
                           doc="Unit harmonic force cos(2 pi f t): a generalised force (N or N m) on a "
                               "coordinate, or for the turbine a point force (N) on the tower top or a blade tip.")
    output_coordinates = param.ListSelector(default=[], objects=[], check_on_set=False, label="Outputs",
                                 doc="Coordinates whose steady response is shown: states, velocities (_dot) or "
                                     "multi-blade coordinates (a0 collective, a1/b1 cyclic).")
    f_min = param.Number(default=0.2, bounds=(0.0, 50.0), step=0.05, label="From (Hz)",
                         doc="Lowest excitation frequency, Hz.")
    f_max = param.Number(default=2.3, bounds=(0.01, 50.0), step=0.05, label="To (Hz)",
                         doc="Highest excitation frequency, Hz.")
    n_points = param.Integer(default=1500, bounds=(1, MAX_FREQUENCIES), label="Frequencies",
                             doc="Number of excitation frequencies (one eigen-decomposition serves them all).")
    n_harmonics = param.Integer(default=None, allow_None=True, bounds=(0, MAX_HARMONICS), label="Harmonics",
                                doc="Truncation of the harmonic expansion: response harmonics |j| <= N (empty: "
                                    "automatic, the largest N <= 12 that keeps the Hill matrix small). More "
                                    "harmonics resolve side bands further from the excitation.")

    result = param.Parameter(default=None, precedence=-1, doc="FrequencyResponse of the last run.")
    error = param.String(default="", precedence=-1)
    running = param.Boolean(default=False, precedence=-1)
    seconds = param.Number(default=0.0, precedence=-1)
    summary = param.String(default="", precedence=-1, doc="What the result was computed for.")
    runs = param.Integer(default=0, precedence=-1)
    stale = param.Boolean(default=False, precedence=-1,
                          doc="The dashboard's model or operating point changed since the result.")

    #: the settings (shareable in the page URL, with :attr:`URL_PREFIX`: ``fr_f_max=2.3``)
    SETTINGS = ("input", "output_coordinates", "f_min", "f_max", "n_points", "n_harmonics")
    URL_PREFIX = "fr_"

    def __init__(self, app_state, **params):
        super().__init__(app_state=app_state, **params)
        self._model_name = None
        self._reset_for_model()
        app_state.param.watch(lambda *e: self._reset_for_model(), "model")
        app_state.param.watch(self._on_point, "point")
        self._computed_for = None

    def _key(self):
        from .jobs import model_key
        try:
            model = self.app_state.engine_model()
        except InputError:
            return None
        return None if model is None else model_key(model)

    def _on_point(self, *events):
        """A new operating point on the dashboard: the result shown is for another one."""
        self.stale = self.result is not None and self._key() != self._computed_for

    def _reset_for_model(self):
        """New model: its default input, output and range (the full choice lists arrive with the
        first result)."""
        try:
            model = self.app_state.engine_model()
        except InputError:
            model = None
        name = getattr(model, "NAME", None)
        if model is None or name == self._model_name:
            return
        self._model_name = name
        inp, out, lo, hi = defaults_for(model)
        with param.parameterized.batch_call_watchers(self):
            self.param.input.objects = [inp]
            self.param.output_coordinates.objects = [out]
            self.input = inp
            self.output_coordinates = [out]
            self.f_min, self.f_max = lo, hi
            self.result = None

    def request(self):
        """Compute for the dashboard's current model and operating point."""
        try:
            model = self.app_state.engine_model()
            if model is None:
                raise InputError("the frequency response needs one of the models (uploaded OpenFAST files carry "
                                 "no input matrix)")
            self._reset_for_model()
            if not self.output_coordinates:
                raise InputError("choose at least one output")
            frequency_grid(self.f_min, self.f_max, self.n_points)  # the engine's checks, before the job is sent
            check_harmonics(self.n_harmonics)
            outputs = tuple(self.output_coordinates[:MAX_OUTPUTS_SHOWN])
            job = ResponseJob(model, (self.input,), outputs, float(self.f_min), float(self.f_max), int(self.n_points),
                              self.n_harmonics)
        except InputError as exc:
            self.error = error_text(exc)
            return
        self.running = True
        self.error = ""
        self._requested_for = self._key()
        speed = getattr(model, "rotor_speed", None)
        self._pending = (f"{self.app_state.entry.title}" +
                         (f", rotor speed {float(speed):.4g} rad/s" if speed is not None else ""))
        self.app_state.runner.submit("response", job, self._apply)

    def _apply(self, outcome: ResponseOutcome):
        with param.parameterized.batch_call_watchers(self):
            # the choices are shown in words ("flap, blade 1"), the values stay the engine's names
            if outcome.inputs:
                self.param.input.objects = _named(outcome.inputs, outcome.words)
            if outcome.outputs:
                self.param.output_coordinates.objects = _named(outcome.outputs, outcome.words)
            self.running = False
            self.seconds = outcome.seconds
            self.error = outcome.error
            if outcome.result is not None:
                self.summary = getattr(self, "_pending", "")
                self._computed_for = getattr(self, "_requested_for", None)
                self.stale = False
                self.result = outcome.result
            self.runs += 1


def _named(names, words: dict):
    """Selector objects ``{words: name}`` (a name without words in ``words`` in the coordinate
    vocabulary, e.g. ``tower_top_fa`` -> ``tower top fa``; the names themselves if words repeat)."""
    shown = [words.get(n) or coordinate_label(n) for n in names]
    if len(set(shown)) != len(shown):
        return list(names)
    return dict(zip(shown, names))
