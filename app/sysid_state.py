"""State of the system-identification tab: settings, one background run, its result (no panel).

:class:`SysIdState` holds the settings of one identification run of the edgewise model
(MODELS.md section 2: the excitation protocol f0 cos(3 psi) for 16 revolutions, then free decay)
as ``param`` parameters, and the latest :class:`engine.sysid.IdentificationStudy`. All numbers come
from :mod:`engine.sysid` (:func:`engine.sysid.edgewise_study`); this module only chooses the
arguments, checks that the ranks fit the records (with the engine's own Hankel sizing), caches
simulations and schedules the run through a runner (:mod:`app.runners`): :class:`SyncRunner` in
tests, the session's runner in the served app (a newer Run supersedes an older one).

The run is a :class:`SysIdJob`, a picklable top-level job whose only field is the settings, so the
served app computes it in its worker processes, never in the server's own. The figures of a study
(the ``render`` hook) are Bokeh models of the server's documents: they are drawn in the server,
after the study arrived, by ``render_runner`` (a thread off the event loop when served).
"""
from __future__ import annotations

import functools
import time
from dataclasses import dataclass, replace
from typing import Optional

import param

from engine.models import EdgewiseModel
from engine.sysid import EDGEWISE_PROTOCOL, IDENTIFICATION_METHODS, IdentificationStudy, edgewise_study
from engine.sysid import simulate_edgewise
from engine.sysid.pfa import default_block_rows
from engine.core.validation import InputError
from .runners import SyncRunner, ThreadRunner  # noqa: F401  (re-exported for the views and tests)

__all__ = ["SysIdState", "SysIdJob", "SyncRunner", "ThreadRunner", "StudyOutcome", "CASES", "METHODS",
           "compute_study", "max_rank", "DECAY_REVOLUTIONS", "clear_simulation_cache"]


@dataclass(frozen=True)
class Case:
    """One model case of MODELS.md section 2 (cubic damping g_t, g_b and stiffness d_t, d_b)."""

    title: str
    g_t: float = 0.0
    g_b: float = 0.0
    d_t: float = 0.0
    d_b: float = 0.0

    @property
    def coefficients(self) -> dict:
        return {"g_t": self.g_t, "g_b": self.g_b, "d_t": self.d_t, "d_b": self.d_b}

    @property
    def linear(self) -> bool:
        return not any(self.coefficients.values())


#: MODELS.md section 2, "Cases of interest"
CASES = {
    "linear": Case("Linear"),
    "damping+": Case("Nonlinear damping (g_t, g_b) = (0.01, 0.04)", g_t=0.01, g_b=0.04),
    "damping-": Case("Nonlinear damping (g_t, g_b) = (-0.002, -0.01)", g_t=-0.002, g_b=-0.01),
    "softening": Case("Softening stiffness (d_t, d_b) = (-0.01, -0.03)", d_t=-0.01, d_b=-0.03),
    "stiffening": Case("Stiffening (d_t, d_b) = (0.01, 0.04)", d_t=0.01, d_b=0.04),
}

#: method -> short description (the engine's IDENTIFICATION_METHODS)
METHODS = {
    "pfa-cpp": "PFA with Coleman post-processing (blade signals to a0, a1, b1; one Hankel column per sample)",
    "pfa": "Periodic PFA of the raw signals (one Hankel column per revolution)",
    "pfa-lti": "Raw signals treated as time-invariant (naive: the energy spreads over more singular values)",
}
assert set(METHODS) == set(IDENTIFICATION_METHODS)

#: free decay simulated after the excitation, revolutions
DECAY_REVOLUTIONS = 16.0
#: ranks of the stabilisation data (capped by what the analysed record supports)
STABILISATION_RANKS = tuple(range(2, 21, 2))
#: recorded signals of the edgewise model: theta_1..3 and the tower
_N_SIGNALS = 4


def max_rank(n_samples: int, n_signals: int, samples_per_revolution: int, method: str, limit: int = 64) -> int:
    """Largest rank (<= ``limit``) the partial Floquet analysis of :mod:`engine.sysid.pfa` accepts for
    a record of ``n_samples``: H_0 needs at least ``rank`` columns and rows, with the engine's
    default block size (:func:`engine.sysid.pfa.default_block_rows`). 0 if none."""
    sampling = IDENTIFICATION_METHODS[method][1]
    step = samples_per_revolution if sampling == "periodic" else 1
    for r in range(limit, 0, -1):
        m = default_block_rows(n_samples, n_signals, r, sampling, samples_per_revolution)
        if (n_samples - m) // step >= r and m * n_signals >= r:
            return r
    return 0


@dataclass(frozen=True)
class StudyOutcome:
    """One run: the study (None on error), the error text, wall time, whether the simulation came
    from the cache, and what the GUI's ``render`` hook made of the study (e.g. figures)."""

    study: Optional[IdentificationStudy] = None
    error: str = ""
    seconds: float = 0.0
    cached_simulation: bool = False
    rendered: object = None


@functools.lru_cache(maxsize=16)
def _simulation(g_t: float, g_b: float, d_t: float, d_b: float, excitation_scale: float, rotor_speed: float):
    """Noise-free simulation of one case (shared by all sessions; results are immutable)."""
    model = EdgewiseModel(g_t=g_t, g_b=g_b, d_t=d_t, d_b=d_b)
    return simulate_edgewise(model, rotor_speed=rotor_speed,
                             excitation=replace(EDGEWISE_PROTOCOL, scale=excitation_scale),
                             decay_revolutions=DECAY_REVOLUTIONS)


def _samples(revolutions: float, spr: int) -> int:
    return int(round(revolutions * spr))


def compute_study(settings: dict, progress=None) -> StudyOutcome:
    """Run :func:`engine.sysid.edgewise_study` for ``settings`` (the keys of
    :attr:`SysIdState.SETTINGS`). Never raises: errors come back in ``StudyOutcome.error``.
    ``progress(fraction)`` is called after the simulation (0.5) and after the identification (0.8)."""
    t0 = time.perf_counter()
    progress = progress or (lambda f: None)
    try:
        case = CASES[settings["case"]]
        method, rank = settings["method"], int(settings["rank"])
        om = float(settings["rotor_speed"])
        scale = float(settings["excitation_scale"])
        key = (*case.coefficients.values(), scale, om)
        hits = _simulation.cache_info().hits
        sim = _simulation(*key)
        cached = _simulation.cache_info().hits > hits  # informative only (other sessions may race)
        progress(0.5)
        spr = int(round(sim.record.samples_per_revolution))
        record_revs = float(settings["record_revolutions"])
        window_revs = float(settings["window_revolutions"])
        n_record = _samples(record_revs, spr)
        r_record = max_rank(n_record, _N_SIGNALS, spr, method)
        if rank > r_record:
            raise InputError(f"rank {rank} is too large for an analysed record of {record_revs:g} revolutions with "
                             f"method {method} (at most {r_record}): lower the rank or lengthen the record")
        r_window = max_rank(_samples(window_revs, spr), _N_SIGNALS, spr, method)
        if rank > r_window:
            raise InputError(f"window length {window_revs:g} revolutions supports at most rank {r_window} with method "
                             f"{method}: lengthen the window or lower the rank")
        ranks = sorted({r for r in STABILISATION_RANKS if r <= r_record} | {rank})
        study = edgewise_study(**case.coefficients, excitation_scale=scale,
                               noise=float(settings["noise_percent"]) / 100.0, seed=int(settings["seed"]),
                               rotor_speed=om, method=method, rank=rank, record_revolutions=record_revs,
                               decay_revolutions=DECAY_REVOLUTIONS, window_revolutions=window_revs,
                               stabilisation_ranks=ranks, simulation=sim)
    except InputError as exc:
        return StudyOutcome(error=f"Invalid input: {exc}", seconds=time.perf_counter() - t0)
    except Exception as exc:  # shown in the page; the app keeps working
        return StudyOutcome(error=f"Identification failed ({type(exc).__name__}): {exc}",
                            seconds=time.perf_counter() - t0)
    progress(0.8)
    return StudyOutcome(study, "", time.perf_counter() - t0, cached)


@dataclass(frozen=True)
class SysIdJob:
    """One identification run as a runner job (picklable: the settings only, as sorted pairs).

    ``job(should_stop, progress)`` is :func:`compute_study` of the settings (progress 0.5 after the
    simulation, 0.8 after the identification); :meth:`failed` is the outcome shown when the worker
    running it failed."""

    settings: tuple

    @classmethod
    def of(cls, settings: dict) -> "SysIdJob":
        return cls(tuple(sorted(settings.items())))

    def __call__(self, should_stop, progress) -> StudyOutcome:
        return compute_study(dict(self.settings), progress)

    def failed(self, message: str) -> StudyOutcome:
        return StudyOutcome(error=f"Identification failed: {message}")


def _render(render, outcome: StudyOutcome) -> StudyOutcome:
    """``outcome`` with the figures ``render(study)`` (the error text when drawing failed)."""
    t0 = time.perf_counter()
    try:
        rendered = render(outcome.study)
    except Exception as exc:  # shown in the page
        return replace(outcome, study=None, error=f"Plotting failed ({type(exc).__name__}): {exc}")
    return replace(outcome, rendered=rendered, seconds=outcome.seconds + time.perf_counter() - t0)


def clear_simulation_cache():
    """Forget cached simulations (benchmarks measure cold runs)."""
    _simulation.cache_clear()


class SysIdState(param.Parameterized):
    """Settings and result of the identification tab of one session (independent of any widget)."""

    case = param.Selector(default="linear", objects=list(CASES), label="Model case",
                          doc="Edgewise model (MODELS.md section 2): linear, or with the cubic damping "
                              "(g_t, g_b) or stiffness (d_t, d_b) factors of the cases of interest.")
    excitation_scale = param.Number(default=1.0, bounds=(0.05, 4.0), step=0.05, label="Excitation scale",
                                    doc="Factor on the protocol's force amplitudes f0 = [4, -1, 3, 100] "
                                        "(3P for 16 revolutions, then free decay). Larger amplitudes make the "
                                        "nonlinear terms matter more.")
    noise_percent = param.Number(default=0.0, bounds=(0.0, 20.0), step=0.5, label="Measurement noise (% of RMS)",
                                 doc="Standard deviation of Gaussian noise added to each recorded signal, in % "
                                     "of the signal's RMS over the free decay.")
    seed = param.Integer(default=0, bounds=(0, 10_000), label="Noise seed", doc="Seed of the noise generator.")
    method = param.Selector(default="pfa-cpp", objects=list(METHODS), label="Method",
                            doc="pfa-cpp: Coleman post-processing, then PFA (one Hankel column per sample); "
                                "pfa: periodic PFA (one column per revolution, needs a longer record); "
                                "pfa-lti: raw blade signals treated as time-invariant (naive).")
    rank = param.Integer(default=8, bounds=(1, 40), label="Rank r",
                         doc="Singular values kept in the partial Floquet analysis: 2 per oscillating mode "
                             "(8 for the four modes of the edgewise model).")
    record_revolutions = param.Number(default=DECAY_REVOLUTIONS, bounds=(0.1, DECAY_REVOLUTIONS), step=0.1,
                                      label="Analysed record (revolutions)",
                                      doc="Length of the free decay used for the identification and the "
                                          "stabilisation data, from the excitation switch-off, in rotor revolutions.")
    window_revolutions = param.Number(default=1.0, bounds=(0.1, DECAY_REVOLUTIONS), step=0.1,
                                      label="Moving window (revolutions)",
                                      doc="Length of the moving window sliding along the 16-revolution free decay "
                                          "(step: a quarter window), in rotor revolutions.")
    rotor_speed = param.Number(default=1.0, bounds=(0.1, 10.0), step=0.1, label="Rotor speed (rad/s)",
                               doc="Omega in rad/s. The edgewise model is non-dimensional (time psi = Omega t), "
                                   "so Omega only scales time and frequencies (1 rad/s as in the engine CLI).")

    # ---- results (not settings) -----------------------------------------------------------------
    study = param.Parameter(default=None, precedence=-1, doc="IdentificationStudy of the last successful run.")
    rendered = param.Parameter(default=None, precedence=-1, doc="Output of the render hook for ``study``.")
    error = param.String(default="", precedence=-1, doc="Error of the last run ('' if it succeeded).")
    running = param.Boolean(default=False, precedence=-1)
    progress = param.Number(default=0.0, bounds=(0.0, 1.0), precedence=-1)
    seconds = param.Number(default=0.0, precedence=-1, doc="Wall time of the last run, s.")
    stale = param.Boolean(default=False, precedence=-1, doc="Settings changed since the shown result.")
    runs = param.Integer(default=0, precedence=-1, doc="Completed runs (successful or not).")

    #: the settings (the run's arguments; shareable in the page URL, with :attr:`URL_PREFIX`: ``id_case=linear``)
    SETTINGS = ("case", "excitation_scale", "noise_percent", "seed", "method", "rank", "record_revolutions",
                "window_revolutions", "rotor_speed")
    URL_PREFIX = "id_"

    def __init__(self, runner=None, render=None, render_runner=None, **params):
        """``runner``: where the :class:`SysIdJob` runs (:class:`SyncRunner` by default; the served
        app's runner sends it to a worker process). ``render``: optional ``study -> object`` called
        after a successful computation (the GUI builds its figures there), through
        ``render_runner`` (default: a :class:`ThreadRunner` on the runner's ``deliver`` when it has
        one, else :class:`SyncRunner`); its output is stored in :attr:`rendered`."""
        self.runner = runner or SyncRunner()
        deliver = getattr(self.runner, "deliver", None)
        self.render_runner = render_runner or (ThreadRunner(deliver) if deliver is not None else SyncRunner())
        self.render = render
        self._run_id = 0
        super().__init__(**params)
        self.param.watch(self._on_setting, list(self.SETTINGS))

    @property
    def settings(self) -> dict:
        return {k: getattr(self, k) for k in self.SETTINGS}

    @property
    def case_info(self) -> Case:
        return CASES[self.case]

    def _on_setting(self, *events):
        if self.study is not None:
            self.stale = True

    def run(self):
        """Request a run with the current settings (supersedes a running one)."""
        self._run_id += 1
        run_id = self._run_id
        self.running = True
        self.progress = 0.0
        self.runner.submit("sysid", SysIdJob.of(self.settings), functools.partial(self._computed, run_id),
                           self._apply_progress)

    def _computed(self, run_id: int, outcome: StudyOutcome):
        """The study arrived: draw its figures (``render``), then show both."""
        if run_id != self._run_id:
            return
        render = self.render
        if outcome.study is None or render is None:
            self._apply(outcome)
            return
        self._apply_progress(0.9)
        self.render_runner.submit("sysid-render", lambda stop, progress: _render(render, outcome),
                                  functools.partial(self._rendered, run_id))

    def _rendered(self, run_id: int, outcome: StudyOutcome):
        if run_id == self._run_id:  # not superseded by a newer run meanwhile
            self._apply(outcome)

    def _apply_progress(self, fraction: float):
        if self.running:
            self.progress = float(min(max(fraction, 0.0), 1.0))

    def _apply(self, outcome: StudyOutcome):
        with param.parameterized.batch_call_watchers(self):
            self.error = outcome.error
            self.seconds = outcome.seconds
            if outcome.study is not None:
                self.rendered = outcome.rendered
                self.study = outcome.study
                self.stale = False
            self.progress = 1.0
            self.running = False
            self.runs += 1

    def shutdown(self):
        self.runner.shutdown()
        self.render_runner.shutdown()
