"""A process pool shared by all sessions of one server for Campbell sweeps (no panel).

Sweep points of the aeroelastic turbine take 0.3 to 6 s each and hold the GIL for part of that
time (Python-level linearisation). In worker processes they neither slow the server's event loop
nor the other sessions' single-point analyses (which run in the sessions' threads). The pool has
``ROTORMODES_SWEEP_WORKERS`` workers (default: the number of CPUs minus one, at least one; ``0``
disables the pool and sweeps run in the session's thread). Each sweep submits at most as many
points as there are workers at a time (:func:`app.sweep.run_sweep`), so the pool's first-in,
first-out queue interleaves the sweeps of concurrent sessions instead of serving them one after
the other.

Workers are started with ``spawn`` (forking a threaded Tornado server is unsafe) and warm up by
importing the engine and loading the turbine data.
"""
from __future__ import annotations

import multiprocessing
import os
import threading
from concurrent.futures import ProcessPoolExecutor
from typing import Optional

__all__ = ["shared_sweep_pool", "pool_workers"]

_POOL: Optional[ProcessPoolExecutor] = None
_LOCK = threading.Lock()


def pool_workers() -> int:
    env = os.environ.get("ROTORMODES_SWEEP_WORKERS")
    if env is not None and env.strip() != "":
        return max(0, int(env))
    return max(1, (os.cpu_count() or 2) - 1)


def _warm_up():
    os.environ.setdefault("OMP_NUM_THREADS", "1")
    try:
        from engine.models.turbine.model import TurbineModel
        TurbineModel(wind_speed=11.4, gravity=False, tilt=False).structure  # loads the turbine data
    except Exception:  # pragma: no cover - the turbine is optional
        pass


def shared_sweep_pool() -> Optional[ProcessPoolExecutor]:
    """The server's sweep pool (created on first use), or None when disabled."""
    global _POOL
    n = pool_workers()
    if n == 0:
        return None
    with _LOCK:
        if _POOL is None:
            _POOL = ProcessPoolExecutor(max_workers=n, mp_context=multiprocessing.get_context("spawn"),
                                        initializer=_warm_up)
        return _POOL
