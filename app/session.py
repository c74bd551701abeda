"""Per-session plumbing shared by the tabs: how background results reach a Bokeh document, and
which runner a session uses."""
from __future__ import annotations

import logging
import time

import panel as pn
from panel.io.state import set_curdoc

from .page_order import in_order
from .pool import shared_scheduler
from .runners import ProcessRunner, SyncRunner, ThreadRunner
from .timing import timing_log

__all__ = ["deliver_to", "is_served", "serve_stylesheets_locally", "session_runner", "sweep_executor"]


def deliver_to(doc):
    """A ``deliver`` for the runners: run the callback on ``doc``'s event loop (document locked),
    its page changes sent in order (:func:`in_order`)."""

    def deliver(callback):
        if doc is None or doc.session_context is None:
            callback()
            return
        if timing_log.isEnabledFor(logging.INFO):
            callback = _timed(callback)
        try:
            with set_curdoc(doc):
                pn.state.execute(in_order()(callback), schedule=True)
        except Exception:  # session already closed
            pass

    return deliver


def _timed(callback):
    queued = time.monotonic()

    def run():
        start = time.monotonic()
        callback()
        timing_log.info("deliver wait=%.3f run=%.3f", start - queued, time.monotonic() - start)

    return run


def serve_stylesheets_locally(doc) -> None:
    """Make the stylesheets of the models built for ``doc`` point to the server, not to Panel's CDN.

    Panel resolves a model's stylesheet URLs from the document's ``dist_url`` template variable,
    which it sets only when it writes the page's HTML; models built before that (or while other
    sessions' pages are being written) get CDN URLs. With no internet those stylesheets never
    load, and Panel's Tabulator view then waits for them in a loop that never sleeps: every page
    opened together with others kept one core busy while idle (4 pages: both cores of this
    machine). The server's own resources are what ``panel serve`` uses anyway.
    """
    from panel.io.resources import LOCAL_DIST
    from panel.io.state import state

    if doc is None or doc.session_context is None:
        return
    doc._template_variables.setdefault("dist_url", f"{state.rel_path}/{LOCAL_DIST}" if state.rel_path else LOCAL_DIST)


def is_served() -> bool:
    doc = pn.state.curdoc
    return doc is not None and doc.session_context is not None


#: least time between two progress messages a served page receives (s): each one costs every
#: browser showing the page a re-render of its progress bar
PAGE_PROGRESS_INTERVAL = 0.5

#: seconds a point waits before it starts: the next step of the same slider movement within this
#: time (an arrow key held or pressed again, a drag step) replaces it before it costs anything
POINT_DEBOUNCE = 0.12


def session_runner():
    """For a served session: a :class:`ProcessRunner` on the server's worker processes (a
    :class:`ThreadRunner` when they are disabled); otherwise a SyncRunner (tests, scripts)."""
    if not is_served():
        return SyncRunner()
    deliver = deliver_to(pn.state.curdoc)
    scheduler = shared_scheduler()
    if scheduler is not None:
        return ProcessRunner(scheduler, deliver, progress_interval=PAGE_PROGRESS_INTERVAL,
                             debounce={"point": POINT_DEBOUNCE, "response": POINT_DEBOUNCE})
    return ThreadRunner(deliver, progress_interval=PAGE_PROGRESS_INTERVAL)


def sweep_executor(runner):
    """Where a session's sweep points run: the worker processes (the session's share), else None
    (in the job's own thread)."""
    return runner.executor("sweep") if isinstance(runner, ProcessRunner) else None
