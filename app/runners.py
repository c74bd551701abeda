"""Background runners of the dashboard's sessions: jobs run off the event loop, a newer request
of the same kind supersedes an older one, and results reach the page through ``deliver``.

Shared by the modal-analysis state (app/state.py) and the identification tab (app/sysid_state.py).
"""
from __future__ import annotations

import threading
import time
from concurrent.futures import ThreadPoolExecutor
from typing import Callable, Optional

__all__ = ["SyncRunner", "ThreadRunner"]


class SyncRunner:
    """Runs every job at once in the caller's thread (tests, scripts)."""

    def submit(self, kind: str, job: Callable, on_done: Callable, on_progress: Optional[Callable] = None):
        on_done(job(lambda: False, on_progress or (lambda f: None)))

    def shutdown(self):
        pass


class ThreadRunner:
    """Worker threads per job kind (:attr:`WORKERS`); newer requests supersede older ones.

    ``deliver(callback)`` must run ``callback()`` on the session's event loop (the GUI passes a
    function scheduling it on the Bokeh document); results of superseded jobs are never delivered.
    """

    #: worker threads per job kind: a new single-point request does not wait behind a long
    #: superseded one (an implicit Floquet analysis of the turbine takes 10 s), whose result is dropped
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

    def submit(self, kind: str, job: Callable, on_done: Callable, on_progress: Optional[Callable] = None):
        with self._lock:
            gen = self._generation.get(kind, 0) + 1
            self._generation[kind] = gen

        def superseded():
            return self._generation.get(kind) != gen

        last = [0.0]

        def progress(fraction):
            now = time.monotonic()
            if on_progress and not superseded() and (now - last[0] > self.progress_interval or fraction >= 1):
                last[0] = now
                self.deliver(lambda: None if superseded() else on_progress(fraction))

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
