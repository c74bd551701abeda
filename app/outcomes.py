"""What the dashboard's jobs share (no panel): the message of a failure, the outcome of a job that
raised (cancelled or failed, timed), the runner fields of a job whose points run on the session's
pool (:class:`PooledJob`), and the job that supersedes a running one.

A job (:mod:`app.jobs`, :mod:`app.map_jobs`, :mod:`app.response_jobs`) never raises: its outcome
dataclass carries ``error`` (the text the page shows), ``cancelled`` (superseded: the runner's
``should_stop`` became true, the engine raised :class:`~engine.sweep.runner.SweepCancelled`) and
``seconds``.
"""
from __future__ import annotations

import time
from dataclasses import dataclass, field

from engine.core.validation import InputError
from engine.sweep.runner import SweepCancelled

__all__ = ["error_text", "failed_outcome", "PooledJob", "Supersede"]


def error_text(exc: BaseException) -> str:
    """The message the page shows for an exception (bad input or a failed computation)."""
    if isinstance(exc, InputError):
        return f"Invalid input: {exc}"
    return f"Computation failed ({type(exc).__name__}): {exc}"


def failed_outcome(outcome: type, exc: BaseException, t0: float):
    """``outcome`` (an outcome dataclass with ``error``, ``seconds`` and, for a cancellable job,
    ``cancelled``) of a computation started at ``time.perf_counter() == t0`` that raised ``exc``:
    cancelled when it was superseded, else the error text."""
    seconds = time.perf_counter() - t0
    if isinstance(exc, SweepCancelled):
        return outcome(cancelled=True, seconds=seconds)
    return outcome(error=error_text(exc), seconds=seconds)


@dataclass(frozen=True)
class PooledJob:
    """The runner fields (keywords) of a job whose points run on the session's pool (a Campbell
    sweep, a stability map): ``executor`` (the pool's executor for the points, or None: serially in
    the job's own process), ``max_in_flight`` (points submitted at a time) and ``partial``
    (``partial(result)`` with a callable returning the result so far, called where the job is
    coordinated: the server). ``executor`` and ``partial`` are not part of what the job computes
    (equal jobs compare equal whatever they run on)."""

    executor: object = field(default=None, compare=False, kw_only=True)
    max_in_flight: int = field(default=2, kw_only=True)
    partial: object = field(default=None, compare=False, kw_only=True)


@dataclass(frozen=True)
class Supersede:
    """A job that supersedes the running job of its kind (its queued points are cancelled) and
    does nothing: its outcome is ``outcome(cancelled=True)`` (picklable: the class by reference)."""

    outcome: type

    def __call__(self, should_stop=None, progress=None):
        return self.outcome(cancelled=True)
