"""The server's scheduler: one bounded pool of worker processes shared by all sessions (no panel).

Every computation of a served dashboard runs in a worker process, never in the server's own
process, so it neither holds the GIL of the sessions' event loops nor delays another session's
Bokeh updates. The scheduler keeps per-session queues and hands an idle worker the next task
round-robin over the sessions, single points (and other interactive jobs) before sweep points: a
session's long sweep or slow Hill analysis delays another session's slider step by at most the
time of the one task a worker is running.

Background workers: with ``background_workers`` > 0 the sweep points (Campbell diagrams, stability
maps) run only in extra worker processes at the operating system's idle priority (``SCHED_IDLE``,
else nice 19), and the interactive workers take only single points. On a machine whose cores are
busy (a classroom of sessions, or the browsers of a small machine) the sweeps then use only the
CPU that nothing else wants, instead of taking it from the slider steps of every session: a
point never waits for a sweep point, neither in a queue nor for a core. A superseded sweep point
in a background worker is never terminated: it is interrupted where it is (see Cancellation), or,
if it is not interruptible, runs to its end (its result dropped). On an idle machine the
background workers run at full speed, one point per core. Each session may have at most
:attr:`Scheduler.max_queued` sweep points queued; further submissions wait (back pressure on the
sweep, which only waits for its points).

Cancellation: :meth:`Scheduler.cancel` drops a session's queued tasks of one kind older than a
generation (they never start; their futures are cancelled) and cancels its running ones: their
results are dropped, the worker's stop flag is raised (``should_stop()`` of the job returns True),
and a worker still busy with a cancelled task after ``cancel_grace`` seconds is terminated and
replaced by a fresh process. A short superseded task (a single point of the turbine: about 1 s)
thus finishes and its worker is reused, which is cheaper than starting a process (the imports and
the warm-up: about 1 s of CPU, measured in benchmarks/bench_scheduler.py), while a long one does
not hold a worker for more than the grace time. A job that declares itself ``interruptible`` (a
class attribute) is stopped at once instead: the server signals the worker (``SIGUSR1``), whose
handler raises :class:`TaskInterrupted` in the running job, so the worker is free for the newer
task without waiting for the job's next ``should_stop()``.

Tasks are pickled when submitted (:class:`NotPicklable` if they cannot be, so the caller can run
them elsewhere). Workers are started with ``spawn`` (forking a threaded Tornado server is unsafe)
and warm up by importing the engine and loading the turbine data; a task is only handed to a worker
that has finished warming up. Progress messages of a task (``progress(fraction)`` in the worker, at
most every 0.1 s) reach ``on_progress`` in the server.
"""
from __future__ import annotations

import itertools
import logging
import math
import multiprocessing
import os
import pickle
import signal
import threading
import time
import traceback
import warnings
from collections import deque
from collections.abc import Callable
from concurrent.futures import Future
from dataclasses import dataclass, field
from multiprocessing.connection import wait as wait_for

from .timing import timing_log

__all__ = ["POINT", "STOP_SIGNAL", "SWEEP", "Interruptible", "NotPicklable", "Scheduler", "TaskInterrupted",
           "WorkerError"]

log = logging.getLogger("rotormodes.scheduler")

#: priority classes: interactive jobs (single points, identification runs) before sweep points
POINT, SWEEP = 0, 1


class NotPicklable(TypeError):
    """The task cannot be sent to a worker process."""


class WorkerError(RuntimeError):
    """The task raised in the worker, or the worker died while running it."""


# --------------------------------------------------------------------------------------------------
# worker process
def _warm_up():
    os.environ.setdefault("OMP_NUM_THREADS", "1")
    try:
        import app.jobs  # noqa: F401  (what jobs unpickle into)
        from engine.models.turbine.model import TurbineModel
        TurbineModel(wind_speed=11.4, gravity=False, tilt=False).structure  # loads the turbine data
    except Exception:  # pragma: no cover - the turbine data is optional
        pass


def lower_priority():
    """Run this process at the idle scheduling priority: ``SCHED_IDLE`` on Linux (it runs only
    when no normal process wants the core), elsewhere the lowest nice value. Returns the policy
    set (``"idle"`` or ``"nice"``), or ``""`` when neither was possible."""
    try:
        os.sched_setscheduler(0, os.SCHED_IDLE, os.sched_param(0))
        return "idle"
    except (AttributeError, OSError):
        pass
    try:
        os.nice(19)
        return "nice"
    except (AttributeError, OSError):
        return ""


#: the signal that stops an interruptible job in a worker (none where the platform has no SIGUSR1)
STOP_SIGNAL = getattr(signal, "SIGUSR1", None)


class TaskInterrupted(BaseException):
    """Raised in a worker's interruptible job whose task was cancelled (a BaseException, like
    KeyboardInterrupt, so that no ``except Exception`` of the job's own code swallows it)."""


@dataclass(frozen=True)
class Interruptible:
    """``fn`` declared interruptible (a pure computation, e.g. an engine sweep point: stopping it
    anywhere leaves nothing half done that a later task could see)."""

    fn: Callable
    interruptible = True

    def __call__(self, *args):
        return self.fn(*args)


class _ProcessSettings:
    """The process-wide settings of a worker that a job may change: the warning filters and
    hooks (saved and restored by a ``warnings.catch_warnings``, entered anew after each restore)
    and numpy's floating-point error handling. A job changes them inside ``catch_warnings`` or
    ``np.errstate`` blocks, which restore them on the way out, but an interruption inside such a
    block's own entry or exit leaves them changed for every later job of that worker (warnings
    then recorded into a finished job's list, numpy's errors ignored): after an interrupted job
    they are restored to the worker's settings at its start."""

    def __init__(self):
        import numpy as np

        self._np = np
        self._errors = np.geterr()
        self._warnings = warnings.catch_warnings()
        self._warnings.__enter__()

    def restore(self):
        self._warnings.__exit__(None, None, None)
        self._warnings = warnings.catch_warnings()
        self._warnings.__enter__()
        self._np.seterr(**self._errors)


def _worker_main(conn, stop_flag, warm_up, background=False, nice=0):
    """Loop of a worker process: receive ``(task_id, with_context, payload)``, run it, answer
    ``("done"|"error", task_id, ...)``; ``("progress", task_id, fraction)`` while it runs.
    ``background``: at the idle priority (:func:`lower_priority`), else ``nice`` added to the
    process's nice value (both before warming up).

    While an interruptible job runs (``interruptible = True`` on its class), :data:`STOP_SIGNAL`
    raises :class:`TaskInterrupted` in it if the stop flag names its task; at any other time (a
    signal that arrives late, while a message is written to the server) it does nothing."""
    if background:
        lower_priority()
    elif nice > 0:
        try:
            os.nice(nice)
        except (AttributeError, OSError):  # pragma: no cover - a platform without nice values
            pass
    running = [None]  # the id of the task an interruption may stop now, else None

    def on_stop_signal(signum, frame):
        task_id = running[0]
        if task_id is not None and stop_flag.value == task_id:
            running[0] = None  # once: the job's clean-up runs undisturbed
            raise TaskInterrupted("superseded by a newer request")

    if STOP_SIGNAL is not None:
        signal.signal(STOP_SIGNAL, on_stop_signal)
    if warm_up:
        warm_up()
    settings = _ProcessSettings()
    conn.send(("ready", os.getpid()))
    while True:
        try:
            task_id, with_context, payload = conn.recv()
        except (EOFError, OSError):
            return
        last = [0.0]

        def should_stop(task_id=task_id):
            return stop_flag.value == task_id

        def progress(fraction, task_id=task_id):
            now = time.monotonic()
            if now - last[0] >= 0.1 or fraction >= 1:
                last[0] = now
                held, running[0] = running[0], None  # a message is never cut off half-written
                try:
                    conn.send(("progress", task_id, float(fraction)))
                finally:
                    running[0] = held
                if held is not None and should_stop():  # a stop signal that came while writing
                    running[0] = None
                    raise TaskInterrupted("superseded by a newer request")

        try:
            fn, args = pickle.loads(payload)
            running[0] = task_id if getattr(fn, "interruptible", False) else None
            try:
                outcome = fn(should_stop, progress) if with_context else fn(*args)
            finally:
                running[0] = None
            answer = pickle.dumps(("done", task_id, outcome), protocol=pickle.HIGHEST_PROTOCOL)
        except BaseException as exc:  # reported to the server; the worker carries on
            answer = pickle.dumps(("error", task_id, f"{type(exc).__name__}: {exc}", traceback.format_exc()))
            if isinstance(exc, TaskInterrupted):  # no interruption can come now (running[0] is None)
                settings.restore()
        try:
            conn.send_bytes(answer)
        except (EOFError, OSError):
            return


# --------------------------------------------------------------------------------------------------
# server side
@dataclass(eq=False)
class _Task:
    id: int
    session: int
    kind: str
    generation: int
    priority: int
    payload: bytes
    with_context: bool
    future: Future
    on_progress: Callable | None = None
    worker: _Worker | None = None
    submitted: float = field(default_factory=time.monotonic)
    started: float = math.nan
    not_before: float = 0.0  # monotonic time before which it is not started (a debounce)
    cancelled: float = math.nan  # when it was cancelled while running


class _Worker:
    def __init__(self, ctx, index: int, warm_up, background: bool = False, nice: int = 0):
        self.index = index
        self.background = background
        self.conn, child = ctx.Pipe()
        self.stop_flag = ctx.RawValue("q", -1)
        name = f"rotormodes-{'background' if background else 'worker'}-{index}"
        self.process = ctx.Process(target=_worker_main, args=(child, self.stop_flag, warm_up, background, nice),
                                   daemon=True, name=name)
        self.process.start()
        child.close()
        self.pid = self.process.pid
        self.ready = False
        self.task: _Task | None = None
        self.cancelled_task: _Task | None = None  # running, result to be dropped
        self.terminate_at = math.inf

    @property
    def idle(self) -> bool:
        return self.ready and self.task is None and self.cancelled_task is None


class _Session:
    def __init__(self):
        self.queues = (deque(), deque())  # POINT, SWEEP
        self.generation: dict = {}  # kind -> newest generation (older ones are cancelled)

    def queued(self, priority=None) -> int:
        if priority is None:
            return sum(len(q) for q in self.queues)
        return len(self.queues[priority])


class Scheduler:
    """A pool of ``workers`` processes shared by the sessions (see the module docstring), plus
    ``background_workers`` idle-priority processes for the sweep points (0: the ``workers`` run
    sweep points too, after every session's single points).

    ``cancel_grace``: seconds a worker may keep running a cancelled task before it is terminated
    and replaced (``math.inf``: never terminate, only drop the result; ``0``: terminate at once).
    ``worker_nice``: added to the nice value of the ``workers`` (not the background ones), so
    that the server's event loop, which every session's messages go through, gets a core before
    a computation when both want one.
    """

    def __init__(self, workers: int, max_queued: int = 8, cancel_grace: float = 3.0,
                 warm_up: Callable | None = _warm_up, start_method: str = "spawn", background_workers: int = 0,
                 worker_nice: int = 0):
        if workers < 1:
            raise ValueError(f"workers must be >= 1, got {workers}")
        if background_workers < 0:
            raise ValueError(f"background_workers must be >= 0, got {background_workers}")
        self.n_workers = int(workers)
        self.n_background = int(background_workers)
        self.worker_nice = max(0, int(worker_nice))
        self.max_queued = max(1, int(max_queued))
        self.cancel_grace = float(cancel_grace)
        self._warm_up = warm_up
        self._ctx = multiprocessing.get_context(start_method)
        self._lock = threading.RLock()
        self._space = threading.Condition(self._lock)  # a session's sweep queue has room again
        self._sessions: dict = {}
        self._order: deque = deque()  # round-robin order of session ids
        self._tasks: dict = {}  # id -> queued or running task
        self._ids = itertools.count(1)
        self._session_ids = itertools.count(1)
        self._closed = False
        #: counters for benchmarks: completed, dropped (cancelled task finished), terminated, crashed
        self.stats = {"completed": 0, "dropped": 0, "terminated": 0, "crashed": 0, "started": 0}
        self._wake_r, self._wake_w = os.pipe()
        os.set_blocking(self._wake_w, False)
        self._workers = [self._spawn(i, background=i >= self.n_workers)
                         for i in range(self.n_workers + self.n_background)]
        self._thread = threading.Thread(target=self._loop, name="rotormodes-scheduler", daemon=True)
        self._thread.start()

    # ---- sessions ----------------------------------------------------------------------------
    def open_session(self) -> int:
        with self._lock:
            sid = next(self._session_ids)
            self._sessions[sid] = _Session()
            self._order.append(sid)
            return sid

    def close_session(self, sid: int):
        """Cancel everything of session ``sid`` and forget it."""
        with self._lock:
            session = self._sessions.get(sid)
            if session is None:
                return
            for kind in {t.kind for t in self._tasks.values() if t.session == sid}:
                self._cancel_locked(sid, kind, math.inf)
            self._sessions.pop(sid, None)
            if sid in self._order:
                self._order.remove(sid)
            self._space.notify_all()
        self._wake()

    @property
    def sessions(self) -> int:
        with self._lock:
            return len(self._sessions)

    def worker_pids(self, background: bool | None = None) -> list:
        """Process ids of the workers (``background``: only those of that class)."""
        with self._lock:
            return [w.pid for w in self._workers if background is None or w.background == background]

    def queued(self, sid: int) -> int:
        with self._lock:
            session = self._sessions.get(sid)
            return session.queued() if session else 0

    # ---- tasks -------------------------------------------------------------------------------
    def submit(self, sid: int, kind: str, generation: int, fn: Callable, args: tuple = (), *,
               priority: int = POINT, with_context: bool = False, on_progress: Callable | None = None,
               block: bool = False, delay: float = 0.0) -> Future:
        """Queue ``fn(*args)`` (or ``fn(should_stop, progress)`` with ``with_context``) for session
        ``sid``; the Future gets its return value, or :class:`WorkerError`. Raises
        :class:`NotPicklable`. ``block``: wait while the session has ``max_queued`` tasks of this
        priority queued (sweep points); otherwise such a submission replaces the oldest one of them.
        ``delay``: seconds before the task may start, so that a newer submission of the same kind
        within that time (the next key press on a slider) cancels it before it costs anything."""
        try:
            payload = pickle.dumps((fn, tuple(args)), protocol=pickle.HIGHEST_PROTOCOL)
        except Exception as exc:
            raise NotPicklable(f"{type(exc).__name__}: {exc}") from exc
        future: Future = Future()
        with self._lock:
            session = self._sessions.get(sid)
            if session is None or self._closed or generation < session.generation.get(kind, 0):
                future.cancel()
                return future
            session.generation[kind] = max(generation, session.generation.get(kind, 0))
            queue = session.queues[priority]
            while len(queue) >= self.max_queued:
                if not block:
                    self._drop_locked(queue.popleft())
                    continue
                self._space.wait(0.5)
                session = self._sessions.get(sid)
                if session is None or self._closed or generation < session.generation.get(kind, 0):
                    future.cancel()
                    return future
                queue = session.queues[priority]
            task = _Task(next(self._ids), sid, kind, generation, priority, payload, with_context, future, on_progress,
                         not_before=time.monotonic() + max(0.0, float(delay)) if delay else 0.0)
            queue.append(task)
            self._tasks[task.id] = task
        future.add_done_callback(lambda f, task=task: self._on_future_done(task, f))
        self._wake()
        return future

    def cancel(self, sid: int, kind: str, before: float):
        """Cancel session ``sid``'s tasks of ``kind`` with a generation below ``before`` (queued:
        removed, never started; running: result dropped, worker stopped or replaced)."""
        with self._lock:
            session = self._sessions.get(sid)
            if session is not None and before != math.inf:
                session.generation[kind] = max(int(before), session.generation.get(kind, 0))
            self._cancel_locked(sid, kind, before)
            self._space.notify_all()
        self._wake()

    def _cancel_locked(self, sid, kind, before):
        for task in [t for t in self._tasks.values() if t.session == sid and t.kind == kind and t.generation < before]:
            if task.worker is None:
                self._drop_locked(task)
            else:
                self._abandon_locked(task)

    def _drop_locked(self, task: _Task):
        session = self._sessions.get(task.session)
        if session is not None:
            try:
                session.queues[task.priority].remove(task)
            except ValueError:
                pass
        self._tasks.pop(task.id, None)
        task.future.cancel()

    def _abandon_locked(self, task: _Task):
        worker = task.worker
        self._tasks.pop(task.id, None)
        task.future.cancel()
        if worker is None or worker.task is not task:
            return
        worker.task = None
        worker.cancelled_task = task
        task.cancelled = time.monotonic()
        worker.stop_flag.value = task.id
        if STOP_SIGNAL is not None:  # an interruptible job stops at once (the worker ignores it otherwise)
            try:
                os.kill(worker.pid, STOP_SIGNAL)
            except (OSError, TypeError):  # the process has ended (it is being replaced)
                pass
        # a background worker is never terminated for this: at idle priority a superseded point
        # may take long to finish, and a replacement would start (imports, warm-up) at normal priority
        worker.terminate_at = math.inf if worker.background else time.monotonic() + self.cancel_grace

    def _on_future_done(self, task: _Task, future: Future):
        if future.cancelled():  # e.g. cancelled by a sweep that stopped
            with self._lock:
                if self._tasks.get(task.id) is task:
                    if task.worker is None:
                        self._drop_locked(task)
                    else:
                        self._abandon_locked(task)
                    self._space.notify_all()
            self._wake()

    # ---- the scheduler thread ----------------------------------------------------------------
    def _wake(self):
        try:
            os.write(self._wake_w, b"x")
        except (BlockingIOError, OSError):
            pass

    def _spawn(self, index: int, background: bool = False) -> _Worker:
        return _Worker(self._ctx, index, self._warm_up, background, self.worker_nice)

    def _priorities(self, worker: _Worker) -> tuple:
        """The task classes ``worker`` takes, in order."""
        if worker.background:
            return (SWEEP,)
        return (POINT,) if self.n_background else (POINT, SWEEP)

    def _next_task_locked(self, priorities: tuple = (POINT, SWEEP)) -> _Task | None:
        now = time.monotonic()
        for priority in priorities:
            for sid in list(self._order):
                queue = self._sessions[sid].queues[priority]
                if queue and queue[0].not_before <= now:
                    self._order.remove(sid)
                    self._order.append(sid)  # this session goes to the back of the round
                    self._space.notify_all()
                    return queue.popleft()
        return None

    def _dispatch_locked(self):
        for worker in self._workers:
            if not worker.idle:
                continue
            task = self._next_task_locked(self._priorities(worker))
            if task is None:
                continue
            task.worker = worker
            task.started = time.monotonic()
            worker.task = task
            worker.stop_flag.value = -1
            self.stats["started"] += 1
            try:
                worker.conn.send((task.id, task.with_context, task.payload))
            except (OSError, EOFError):  # the worker died: its sentinel reports it
                pass

    def _replace_locked(self, worker: _Worker, reason: str):
        index = self._workers.index(worker)
        try:
            worker.conn.close()
        except OSError:
            pass
        self._workers[index] = self._spawn(worker.index, worker.background)
        log.info("worker %d (pid %s) %s; replaced by pid %s", worker.index, worker.pid, reason,
                 self._workers[index].pid)

    def _loop(self):
        while not self._closed:
            try:
                self._step()
            except Exception:  # pragma: no cover - keep scheduling whatever went wrong
                log.exception("scheduler step failed")
                time.sleep(0.1)

    def _step(self):
        finished = []  # (callable, args) run outside the lock
        with self._lock:
            if self._closed:
                return
            now = time.monotonic()
            for worker in list(self._workers):
                if worker.cancelled_task is not None and now >= worker.terminate_at:
                    worker.process.terminate()
                    worker.process.join(1.0)
                    self.stats["terminated"] += 1
                    self._replace_locked(worker, f"terminated {now - worker.cancelled_task.started:.2f} s "
                                                 "into a cancelled task")
            self._dispatch_locked()
            deadlines = [w.terminate_at for w in self._workers
                         if w.cancelled_task is not None and math.isfinite(w.terminate_at)]
            deadlines += [t.not_before for t in self._tasks.values() if t.worker is None and t.not_before > now]
            timeout = max(0.0, min(deadlines) - now) if deadlines else None
            waitables = {w.conn: w for w in self._workers}
            sentinels = {w.process.sentinel: w for w in self._workers}
        ready = wait_for([*waitables, *sentinels, self._wake_r], timeout)
        with self._lock:
            for obj in ready:
                if obj == self._wake_r:
                    try:
                        os.read(self._wake_r, 4096)
                    except OSError:
                        pass
                elif obj in waitables:
                    self._receive_locked(waitables[obj], finished)
            for obj in ready:
                worker = sentinels.get(obj) if obj != self._wake_r else None
                if worker is not None and worker in self._workers and not worker.process.is_alive():
                    self._receive_locked(worker, finished)  # an answer sent just before exiting
                    self._on_exit_locked(worker, finished)
        for fn, args in finished:
            try:
                fn(*args)
            except Exception:  # a callback's error must not stop the scheduler
                log.exception("scheduler callback failed")

    def _receive_locked(self, worker: _Worker, finished: list):
        while True:
            try:
                if not worker.conn.poll():
                    return
                message = worker.conn.recv()
            except (EOFError, OSError):
                return
            except Exception as exc:  # an outcome that does not unpickle in the server
                message = ("error", worker.task.id if worker.task else -1, f"{type(exc).__name__}: {exc}", "")
            what, task_id = message[0], message[1]
            if what == "ready":
                worker.ready = True
                continue
            task = worker.task
            if what == "progress":
                if task is not None and task.id == task_id and task.on_progress is not None:
                    finished.append((task.on_progress, (message[2],)))
                continue
            # done or error
            if worker.cancelled_task is not None and worker.cancelled_task.id == task_id:
                if timing_log.isEnabledFor(logging.INFO):
                    now = time.monotonic()
                    timing_log.info("task kind=%s session=%s dropped run=%.3f after_cancel=%.3f",
                                    worker.cancelled_task.kind, worker.cancelled_task.session,
                                    now - worker.cancelled_task.started, now - worker.cancelled_task.cancelled)
                worker.cancelled_task = None
                worker.terminate_at = math.inf
                self.stats["dropped"] += 1
                continue
            if task is None or task.id != task_id:
                continue
            worker.task = None
            self._tasks.pop(task.id, None)
            self.stats["completed"] += 1
            if timing_log.isEnabledFor(logging.INFO):
                now = time.monotonic()
                timing_log.info("task kind=%s session=%s priority=%s wait=%.3f run=%.3f worker=%s", task.kind,
                                task.session, task.priority, task.started - task.submitted, now - task.started,
                                "background" if worker.background else "interactive")
            if what == "done":
                finished.append((_set_result, (task.future, message[2])))
            else:
                log.warning("task %s of kind %r failed in worker pid %s:\n%s", task.id, task.kind, worker.pid,
                            message[3] or message[2])
                finished.append((_set_exception, (task.future, WorkerError(message[2]))))

    def _on_exit_locked(self, worker: _Worker, finished: list):
        task = worker.task
        if worker.cancelled_task is None:
            self.stats["crashed"] += 1
        if task is not None:
            self._tasks.pop(task.id, None)
            finished.append((_set_exception, (task.future, WorkerError(
                f"the worker process exited with code {worker.process.exitcode}"))))
        if not self._closed:
            self._replace_locked(worker, f"exited with code {worker.process.exitcode}")

    def shutdown(self):
        with self._lock:
            if self._closed:
                return
            self._closed = True
            tasks = list(self._tasks.values())
            self._tasks.clear()
            self._space.notify_all()
        self._wake()
        for task in tasks:
            task.future.cancel()
        self._thread.join(5)
        for worker in self._workers:
            try:
                worker.conn.close()
            except OSError:
                pass
            worker.process.terminate()
        for worker in self._workers:
            worker.process.join(2)
        for fd in (self._wake_r, self._wake_w):
            try:
                os.close(fd)
            except OSError:
                pass


def _set_result(future: Future, value):
    if not future.cancelled():
        try:
            future.set_result(value)
        except Exception:  # cancelled meanwhile
            pass


def _set_exception(future: Future, exc: BaseException):
    if not future.cancelled():
        try:
            future.set_exception(exc)
        except Exception:
            pass
