"""Server start: compute the default page before the first visitor (``panel serve app/main.py
--setup app/warmup.py``; the Dockerfile's command).

Imports what a session needs (the first page otherwise pays for it) and computes the default
model's single point and Campbell sweep in the worker processes into the server-wide result caches
of app/state.py, so a first visitor's page is drawn from the cache. Waits at most
``ROTORMODES_WARMUP_SECONDS`` (default 120 s); runs once per server process.
"""
from __future__ import annotations

import gc
import logging
import os
import sys
import threading
import time

if __package__ in (None, ""):  # run by `panel serve --setup` as a script
    sys.path.insert(0, os.path.dirname(os.path.dirname(os.path.abspath(__file__))))

__all__ = ["precompute_default_page", "freeze_heap"]

log = logging.getLogger("rotormodes.warmup")
_DONE = threading.Event()


def precompute_default_page(timeout: float = 120.0) -> dict:
    """Compute the default page's point and sweep into the server's caches (workers when enabled);
    returns seconds spent per part. Later calls return at once."""
    if _DONE.is_set():
        return {}
    import app.views  # noqa: F401  (panel, holoviews and the plots: imported once for all sessions)
    from app.pool import shared_scheduler, sweep_in_flight
    from app.runners import ProcessRunner
    from app.state import AppState

    t0 = time.perf_counter()
    scheduler = shared_scheduler()
    if scheduler is None:  # no worker processes: the first session computes
        freeze_heap()
        _DONE.set()
        return {}
    runner = ProcessRunner(scheduler, deliver=lambda callback: callback())
    state = AppState(runner=runner, autorun=False, sweep_executor=runner.executor("sweep"),
                     sweep_in_flight=sweep_in_flight())
    state.request_point()
    state.request_sweep()
    seconds = {}
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline and (state.point_running or state.sweep_running):
        if not state.point_running and "point" not in seconds:
            seconds["point"] = time.perf_counter() - t0
        time.sleep(0.05)
    seconds.setdefault("point", time.perf_counter() - t0)
    seconds["sweep"] = time.perf_counter() - t0
    runner.shutdown()
    try:  # build the page once: first-use costs of the widgets and figures are not the first visitor's
        _render(state)
    except Exception:  # pragma: no cover - the visitors' pages show their own errors
        log.exception("building the default page at server start failed")
    seconds["page"] = time.perf_counter() - t0
    freeze_heap()
    _DONE.set()
    log.info("default page computed at server start: point %.2f s, sweep %.2f s, page %.2f s%s",
                seconds["point"], seconds["sweep"], seconds["page"],
                "" if not (state.point_running or state.sweep_running) else " (timed out)")
    return seconds


def freeze_heap():
    """Move every object alive now (the imported libraries, the server-wide caches) to Python's
    permanent generation (``gc.freeze``), after collecting the start-up's garbage: each full
    collection later, Python's own while a page is built and Panel's ``gc.collect`` after a closed
    session, then traverses only what sessions made, not the whole server. Objects frozen here are
    still freed by reference counting, only no longer by the cycle collector."""
    gc.collect()
    gc.freeze()


def _render(state):
    from bokeh.document import Document

    import panel as pn
    from app.views import Dashboard
    pn.panel(Dashboard(state)).get_root(Document())


if __name__ in ("__main__", "panel_setup_module"):
    precompute_default_page(float(os.environ.get("ROTORMODES_WARMUP_SECONDS", "120")))
