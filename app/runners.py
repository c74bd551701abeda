"""Runners of the dashboard's sessions: jobs run off the event loop, a newer request of the same
kind supersedes an older one, and results reach the page through ``deliver``.

The interface used by app/state.py and app/sysid_state.py is ``runner.submit(kind, job, on_done,
on_progress)`` with ``job(should_stop, progress) -> outcome``; ``on_done(outcome)`` and
``on_progress(fraction)`` run through ``deliver`` (on the session's event loop) and never for a
superseded job.

- :class:`SyncRunner`: runs every job at once in the caller's thread (tests, scripts).
- :class:`ThreadRunner`: worker threads in the server process (no worker processes configured).
- :class:`ProcessRunner`: the served dashboard; jobs run in the server's worker processes
  (:class:`app.scheduler.Scheduler`, shared by all sessions, fair between them). Optional hooks of
  a job, called in the server process: ``job.cached()`` (an outcome, or None: the server-wide result
  cache is asked before anything is queued), ``job.store(outcome)`` (put a worker's outcome into
  that cache) and ``job.failed(message)`` (the outcome to show when the worker failed). Jobs of the
  kinds in :attr:`ProcessRunner.COORDINATING` (Campbell sweeps) only wait for the points they
  submit through :meth:`ProcessRunner.executor`; they run in a server thread and their points in
  the workers. A job that cannot be pickled runs in a server thread (logged).
"""
from __future__ import annotations

import logging
import threading
import time
from collections.abc import Callable
from concurrent.futures import Future, ThreadPoolExecutor

from .scheduler import POINT, SWEEP, Interruptible, NotPicklable

__all__ = ["ProcessRunner", "SessionExecutor", "SyncRunner", "ThreadRunner"]

log = logging.getLogger("rotormodes.runners")


class SyncRunner:
    """Runs every job at once in the caller's thread (tests, scripts)."""

    def submit(self, kind: str, job: Callable, on_done: Callable, on_progress: Callable | None = None):
        on_done(job(lambda: False, on_progress or (lambda f: None)))

    def shutdown(self):
        pass


def _throttled(deliver, on_progress, superseded, interval):
    """``progress(fraction)`` delivering ``on_progress`` at most every ``interval`` s (and at 1)."""
    last = [0.0]

    def progress(fraction):
        now = time.monotonic()
        if on_progress and not superseded() and (now - last[0] > interval or fraction >= 1):
            last[0] = now
            deliver(lambda: None if superseded() else on_progress(fraction))

    return progress


class ThreadRunner:
    """Worker threads per job kind (:attr:`WORKERS`); newer requests supersede older ones.

    ``deliver(callback)`` must run ``callback()`` on the session's event loop (the GUI passes a
    function scheduling it on the Bokeh document); results of superseded jobs are never delivered.
    """

    #: worker threads per job kind: a new single-point request does not wait behind a long
    #: superseded one, whose result is dropped
    WORKERS = {"point": 2}

    def __init__(self, deliver: Callable, progress_interval: float = 0.1):
        self.deliver = deliver
        self.progress_interval = progress_interval
        self._pools: dict = {}
        self._generation: dict = {}
        self._lock = threading.Lock()

    def _pool(self, kind):
        with self._lock:
            if kind not in self._pools:
                self._pools[kind] = ThreadPoolExecutor(max_workers=self.WORKERS.get(kind, 1),
                                                       thread_name_prefix=f"app-{kind}")
            return self._pools[kind]

    def current(self, kind) -> int:
        return self._generation.get(kind, 0)

    def submit(self, kind: str, job: Callable, on_done: Callable, on_progress: Callable | None = None):
        with self._lock:
            gen = self._generation.get(kind, 0) + 1
            self._generation[kind] = gen

        def superseded():
            return self._generation.get(kind) != gen

        progress = _throttled(self.deliver, on_progress, superseded, self.progress_interval)

        def work():
            if superseded():
                return  # a newer request is queued behind us
            outcome = job(superseded, progress)
            if not superseded():
                self.deliver(lambda: None if superseded() else on_done(outcome))

        self._pool(kind).submit(work)

    def shutdown(self):
        with self._lock:
            for kind in self._generation:
                self._generation[kind] += 1  # running sweeps stop at their next point
            pools, self._pools = list(self._pools.values()), {}
        for p in pools:
            p.shutdown(wait=False, cancel_futures=True)


# threads of the coordinating jobs (sweeps waiting for their points) of all sessions
_COORDINATORS = ThreadPoolExecutor(max_workers=32, thread_name_prefix="app-coordinator")
_local = threading.local()


# equal jobs (hashable, with a ``cached`` hook: pure functions of their fields) queued or running
# for any session: job -> Future
_SHARED: dict = {}
_SHARED_LOCK = threading.RLock()


def _share_key(job):
    if not callable(getattr(job, "cached", None)):
        return None
    try:
        hash(job)
    except TypeError:
        return None
    return job


def _forget_shared(key, future):
    with _SHARED_LOCK:
        if _SHARED.get(key) is future:
            del _SHARED[key]


class ProcessRunner:
    """One session's runner on the server's :class:`app.scheduler.Scheduler` (module docstring).

    A newer submission of a kind cancels the session's queued and running work of that kind
    (queued tasks never start; a running one's result is dropped and its worker stopped or
    replaced, see the scheduler), including the points of a superseded sweep. ``debounce``: kind ->
    seconds a job of that kind waits in the queue before it may start, so the steps of one slider
    movement (key presses, drag steps) cost one computation, not one each.
    """

    COORDINATING = frozenset({"sweep", "map"})

    def __init__(self, scheduler, deliver: Callable, progress_interval: float = 0.1, debounce: dict | None = None):
        self.scheduler = scheduler
        #: kind -> seconds a job waits before it starts (a newer one of the same kind replaces it)
        self.debounce = dict(debounce or {})
        self.sid = scheduler.open_session()
        self.deliver = deliver
        self.progress_interval = progress_interval
        self._generation: dict = {}
        self._lock = threading.Lock()
        self._closed = False
        self._fallback: ThreadRunner | None = None

    def current(self, kind) -> int:
        return self._generation.get(kind, 0)

    def executor(self, kind: str = "sweep") -> SessionExecutor:
        """A ``concurrent.futures``-like executor for the points of this session's ``kind`` jobs."""
        return SessionExecutor(self, kind)

    def submit(self, kind: str, job: Callable, on_done: Callable, on_progress: Callable | None = None):
        with self._lock:
            gen = self._generation.get(kind, 0) + 1
            self._generation[kind] = gen
        self.scheduler.cancel(self.sid, kind, gen)

        def superseded():
            return self._closed or self._generation.get(kind) != gen

        def finish(outcome):
            if not superseded():
                self.deliver(lambda: None if superseded() else on_done(outcome))

        cached = getattr(job, "cached", None)
        if callable(cached):
            hit = cached()
            if hit is not None:
                finish(hit)
                return
        progress = _throttled(self.deliver, on_progress, superseded, self.progress_interval)
        if kind in self.COORDINATING:
            _COORDINATORS.submit(self._coordinate, kind, gen, job, progress, finish, superseded)
            return
        self._remote(kind, gen, job, progress, finish, superseded, on_progress)

    def _remote(self, kind, gen, job, progress, finish, superseded, on_progress):
        """Run ``job`` in a worker; an equal job already queued or running for another session is
        joined instead of computed twice (when that session moves on first, it is submitted anew)."""
        key = _share_key(job)
        with _SHARED_LOCK:  # never held while waiting for the scheduler (its callbacks take it)
            future = _SHARED.get(key) if key is not None else None
        joined = future is not None and not future.done()
        if not joined:
            try:
                future = self.scheduler.submit(self.sid, kind, gen, job, with_context=True, priority=POINT,
                                               on_progress=progress, delay=self.debounce.get(kind, 0.0))
            except NotPicklable as exc:
                log.warning("a %r job (%s) cannot be sent to a worker process (%s); it runs in a server thread",
                            kind, type(job).__name__, exc)
                self._threads().submit(kind, job, finish, on_progress)
                return
            if key is not None:
                with _SHARED_LOCK:
                    _SHARED[key] = future
                future.add_done_callback(lambda f, key=key: _forget_shared(key, f))

        def done(f: Future):
            if superseded():
                return
            if f.cancelled():
                if joined:  # the session that submitted it moved on: this one still wants it
                    self._remote(kind, gen, job, progress, finish, superseded, on_progress)
                return
            exc = f.exception()
            if exc is None:
                outcome = f.result()
                store = getattr(job, "store", None)
                if callable(store):
                    try:
                        store(outcome)
                    except Exception:
                        log.exception("storing a %r outcome failed", kind)
            else:
                failed = getattr(job, "failed", None)
                if not callable(failed):
                    log.error("a %r job failed in a worker: %s", kind, exc)
                    return
                outcome = failed(str(exc))
            finish(outcome)

        future.add_done_callback(done)

    def _coordinate(self, kind, gen, job, progress, finish, superseded):
        if superseded():
            return
        _local.owner = (self, kind, gen)
        try:
            outcome = job(superseded, progress)
        except Exception:
            log.exception("a %r job failed", kind)
            return
        finally:
            _local.owner = None
        finish(outcome)

    def _threads(self) -> ThreadRunner:
        with self._lock:
            if self._fallback is None:
                self._fallback = ThreadRunner(self.deliver, self.progress_interval)
            return self._fallback

    def shutdown(self):
        """The session closed: cancel all its work and forget it in the scheduler."""
        self._closed = True
        self.scheduler.close_session(self.sid)
        if self._fallback is not None:
            self._fallback.shutdown()


class SessionExecutor:
    """``submit(fn, *args) -> Future``: points of a session's sweep as low-priority tasks of the
    scheduler (after every session's single points; at most ``max_queued`` queued per session,
    further submissions wait). Points submitted by a superseded sweep are cancelled."""

    def __init__(self, runner: ProcessRunner, kind: str = "sweep"):
        self.runner = runner
        self.kind = kind

    def submit(self, fn: Callable, *args) -> Future:
        owner = getattr(_local, "owner", None)
        if owner is not None and owner[0] is self.runner and owner[1] == self.kind:
            gen = owner[2]
        else:
            gen = self.runner.current(self.kind)
        try:
            # the points are pure computations: a superseded one is interrupted where it is
            return self.runner.scheduler.submit(self.runner.sid, self.kind, gen, Interruptible(fn), args,
                                                priority=SWEEP, block=True)
        except NotPicklable as exc:
            log.warning("a %r point (%s) cannot be sent to a worker process (%s); it runs in a server thread",
                        self.kind, type(fn).__name__, exc)
            return _COORDINATORS.submit(fn, *args)

    def map(self, fn: Callable, *iterables):
        """``fn`` over ``zip(*iterables)`` in the workers, results in order (like ``Executor.map``)."""
        futures = [self.submit(fn, *args) for args in zip(*iterables)]
        return (f.result() for f in futures)
