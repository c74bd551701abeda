"""Per-session plumbing shared by the tabs: how background results reach a Bokeh document, and
which runner a session uses."""
from __future__ import annotations

import asyncio
import logging
import threading
import time
from contextlib import contextmanager

import panel as pn
from bokeh.document.events import DocumentPatchedEvent
from panel.io import document as document_io
from panel.io.document import schedule_write_events, write_events
from panel.io.model import monkeypatch_events
from panel.io.state import set_curdoc

from .pool import shared_scheduler
from .runners import ProcessRunner, SyncRunner, ThreadRunner
from .timing import timing_log

__all__ = ["deliver_to", "in_order", "is_served", "serve_stylesheets_locally", "session_runner",
           "sweep_executor"]


@contextmanager
def in_order():
    """Every change the body makes to the page's models reaches the browser in the order it was
    made, one message per change (on the session's event loop once the page has loaded; nothing
    special elsewhere, and a nested use is part of the outer one).

    Why by hand: Panel writes a widget's change at once to the websocket, or, while a message is
    being written under the socket's write lock, makes the message at once and writes it when
    the lock is free, polling every 10 ms (``panel.io.document.unlocked``). A Bokeh model changed
    directly (a figure, a column data source) goes through Bokeh's session, which waits for that
    lock and so goes first. Mixed in one callback, polled Panel messages reached the browser after
    newer Bokeh ones: loading a lesson into the page sent 115 messages, 31 of them after newer
    ones, and a polled message that introduces models (a tab shown) carries their state at the
    time it was made, so the page could end with the previous model's mode table.

    Here the document is held while the body runs (Bokeh's ``Document.hold``, "collect": every
    event kept, in order), and each held change is then written at once, as Panel writes its
    own (``write_events``), so Bokeh's and Panel's changes share one path in one order. Not
    Panel's ``unlocked`` with a policy, which does the same in one message for the whole body:
    that message failed to decode in the browser ("Offset is outside the bounds of the
    DataView") when it held several column data sources. While the socket is busy (a reply to
    the browser is being written) the changes join Panel's own queue instead, one message each,
    as Panel's would, and the queue is kept going (:func:`_resume_queue_later`). Model-side
    Python callbacks of the written changes are not called, as for Panel's widget updates (the
    changes come from here)."""
    doc = pn.state.curdoc
    context = getattr(doc, "session_context", None)
    session = getattr(context, "session", None)
    if (session is None or doc.callbacks.hold_value is not None or not pn.state.loaded
            or threading.current_thread() is not threading.main_thread()):
        yield
        return
    doc.hold("collect")
    try:
        yield
    finally:
        events = list(doc.callbacks._held_events)
        monkeypatch_events(events)
        changes = [e for e in events if isinstance(e, DocumentPatchedEvent)]
        doc.callbacks._held_events = [e for e in events if not isinstance(e, DocumentPatchedEvent)]
        connections = session._subscribed_connections
        try:
            if changes and _socket_busy(doc, connections):
                for event in changes:
                    schedule_write_events(doc, connections, [event])
                _resume_queue_later(doc)
            else:
                for event in changes:
                    write_events(doc, connections, [event])
        finally:
            doc.unhold()  # (the other events, e.g. callbacks added, as Bokeh handles them)


#: how often (s) and how long at most (s) a session's queued messages are looked after
QUEUE_CHECK_INTERVAL, QUEUE_CHECK_LIMIT = 0.02, 120.0


def _resume_queue_later(doc):
    """Make sure Panel's queue of messages for ``doc`` is written. Its writer task ends, once the
    messages it took are written, by marking the queue idle; messages queued meanwhile then wait
    for the next message anyone sends (a page whose last change was queued so showed nothing more).
    Every :data:`QUEUE_CHECK_INTERVAL` s, while messages wait and no writer runs, a writer is
    started, until the queue is empty (or the session closed, or :data:`QUEUE_CHECK_LIMIT`)."""
    loop = asyncio.get_event_loop()
    deadline = loop.time() + QUEUE_CHECK_LIMIT

    def resume():
        if doc.session_context is None or loop.time() > deadline:
            return
        waiting = doc in document_io._WRITE_MSGS
        if waiting and doc not in document_io._WRITE_BLOCK:
            document_io._WRITE_BLOCK[doc] = True
            document_io._dispatch_write_task(doc, document_io._dispatch_msgs, doc)
        if waiting or doc in document_io._WRITE_BLOCK:
            loop.call_later(QUEUE_CHECK_INTERVAL, resume)

    loop.call_later(QUEUE_CHECK_INTERVAL, resume)


def _socket_busy(doc, connections) -> bool:
    """Whether a message is being written to the page (the test of ``panel.io.document.unlocked``)."""
    if doc in document_io._WRITE_MSGS or doc in document_io._WRITE_BLOCK:
        return True
    return any(getattr(getattr(c._socket, "write_lock", None), "_block", None) is not None
               and c._socket.write_lock._block._value == 0 for c in connections)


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
                pn.state.execute(_in_order(callback), schedule=True)
        except Exception:  # session already closed
            pass

    return deliver


def _in_order(callback):
    def run():
        with in_order():
            callback()

    return run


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
