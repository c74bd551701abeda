"""The server's worker processes: one :class:`app.scheduler.Scheduler` per server process, shared by
all sessions (no panel).

``ROTORMODES_WORKERS`` sets the number of worker processes for single points (default: the number of
CPUs; ``0`` runs the computations in the sessions' threads instead, in the server process). The
server process itself needs little CPU (about 0.2 s per slider change, measured in
benchmarks/bench_load.py), and with one worker fewer on a 2-core machine the single points of ten
sessions waited in its queue (95th percentile 13 s against 2.7 s with two).
``ROTORMODES_BACKGROUND_WORKERS`` sets the number of idle-priority processes that run the sweep
points (default: the number of CPUs; ``0``: the workers run sweep points too, after the single
points). The older name ``ROTORMODES_SWEEP_WORKERS`` is still read. ``ROTORMODES_CANCEL_GRACE`` is
how long (s) a worker may keep running a superseded task before it is terminated and replaced
(default 3, above a turbine point's time: measured in benchmarks/bench_scheduler.py, replacing a
worker costs more than letting a short superseded point finish; ``inf``: never terminate, only drop
the result). ``ROTORMODES_MAX_QUEUED`` bounds the sweep points one session may have queued (default
8). ``ROTORMODES_WORKER_NICE`` is added to the nice value of the single-point workers (default 5;
0: the server's own): the server's event loop, which every session's messages and page updates go
through, then gets a core before a computation. With ten browser sessions on this 2-core machine
it was busy all the time, about half of it waiting for a core. Measured with ten sessions
(benchmarks/bench_load.py, three runs each, page refreshes then sent as one message): 95th
percentile from a control change to the new mode table 6.8-7.0 s at nice 5 against 6.9-8.2 s at
0; median 2.5-3.2 s against 2.8-3.4 s.
"""
from __future__ import annotations

import atexit
import os
import threading

from .scheduler import Scheduler

__all__ = ["pool_background_workers", "pool_workers", "shared_scheduler", "shared_sweep_pool", "shutdown_scheduler",
           "sweep_in_flight"]

_SCHEDULER: Scheduler | None = None
_SCRIPT_EXECUTOR = None
_LOCK = threading.Lock()


def _env(name: str, default: str) -> str:
    value = os.environ.get(name)
    return value.strip() if value is not None and value.strip() != "" else default


def pool_workers() -> int:
    env = _env("ROTORMODES_WORKERS", _env("ROTORMODES_SWEEP_WORKERS", ""))
    if env:
        return max(0, int(env))
    return max(1, os.cpu_count() or 2)


def pool_background_workers() -> int:
    """Idle-priority workers for sweep points: one per CPU by default (they only use spare CPU)."""
    return max(0, int(_env("ROTORMODES_BACKGROUND_WORKERS", str(os.cpu_count() or 2))))


def sweep_in_flight() -> int:
    """Sweep points one session keeps in flight: one more than the processes that run them."""
    return (pool_background_workers() or pool_workers()) + 1


def shared_scheduler() -> Scheduler | None:
    """The server's scheduler (started on first use), or None when worker processes are disabled."""
    global _SCHEDULER
    n = pool_workers()
    if n == 0:
        return None
    with _LOCK:
        if _SCHEDULER is None:
            _SCHEDULER = Scheduler(n, max_queued=int(_env("ROTORMODES_MAX_QUEUED", "8")),
                                   cancel_grace=float(_env("ROTORMODES_CANCEL_GRACE", "3")),
                                   background_workers=pool_background_workers(),
                                   worker_nice=int(_env("ROTORMODES_WORKER_NICE", "5")))
            atexit.register(shutdown_scheduler)
        return _SCHEDULER


def shared_sweep_pool():
    """A ``concurrent.futures``-like executor on the server's workers for scripts and benchmarks (one
    scheduler session of its own), or None when worker processes are disabled."""
    global _SCRIPT_EXECUTOR
    scheduler = shared_scheduler()
    if scheduler is None:
        return None
    with _LOCK:
        if _SCRIPT_EXECUTOR is None:
            from .runners import ProcessRunner
            _SCRIPT_EXECUTOR = ProcessRunner(scheduler, deliver=lambda callback: callback()).executor("sweep")
        return _SCRIPT_EXECUTOR


def shutdown_scheduler():
    global _SCHEDULER, _SCRIPT_EXECUTOR
    with _LOCK:
        scheduler, _SCHEDULER, _SCRIPT_EXECUTOR = _SCHEDULER, None, None
    if scheduler is not None:
        scheduler.shutdown()
