"""Page updates in the order they were made (:func:`in_order`): Bokeh's and Panel's changes to a
session's models written to the browser through one path.

This works with Panel's message writing (``panel.io.document``, Panel 1.9: ``write_events``,
``schedule_write_events`` and the queue behind them); where those are missing, :func:`in_order`
does nothing special."""
from __future__ import annotations

import threading
from contextlib import contextmanager

import panel as pn
from bokeh.document.events import DocumentPatchedEvent
from panel.io import document as document_io
from tornado.iostream import StreamClosedError
from tornado.websocket import WebSocketClosedError

try:
    from panel.io.model import monkeypatch_events
except ImportError:  # pragma: no cover - another Panel
    monkeypatch_events = None

__all__ = ["in_order", "install"]

#: Panel's message writing as :func:`in_order` uses it
_PANEL_QUEUE = monkeypatch_events is not None and all(
    hasattr(document_io, name) for name in ("write_events", "schedule_write_events", "_WRITE_MSGS", "_WRITE_BLOCK",
                                            "_dispatch_write_task", "_dispatch_msgs"))


@contextmanager
def in_order():
    """Every change the body makes to the page's models reaches the browser in the order it was
    made, in one message (on the session's event loop once the page has loaded; nothing special
    elsewhere, and a nested use is part of the outer one).

    Why by hand: Panel writes a widget's change at once to the websocket, or, while a message is
    being written under the socket's write lock, makes the message at once and writes it when
    the lock is free, polling every 10 ms (``panel.io.document.unlocked``). A Bokeh model changed
    directly (a figure, a column data source) goes through Bokeh's session, which waits for that
    lock and so goes first. Mixed in one callback, polled Panel messages reached the browser after
    newer Bokeh ones: loading a lesson into the page sent 115 messages, 31 of them after newer
    ones, and a polled message that introduces models (a tab shown) carries their state at the
    time it was made, so the page could end with the previous model's mode table.

    Here the document is held while the body runs (Bokeh's ``Document.hold``, "collect": every
    event kept, in order), and the held changes are then written at once in one message, as
    Panel writes its own (``write_events``), so Bokeh's and Panel's changes share one path in one
    order. One message, not one per change: a page update of the turbine is some 25 changes,
    which as separate messages cost the browser about a fifth more CPU (each is parsed, applied
    and answered on its own; measured with one page and with ten, benchmarks/bench_load.py).
    The events are collected, never combined: Panel's ``unlocked`` with its default policy
    ("combine") merges events of one column data source, and such a message failed to decode
    in the browser ("Offset is outside the bounds of the DataView"). While the socket is busy (a
    reply to the browser is being written) the message joins Panel's own queue instead, and the
    queue is written to its end (:func:`install`). Model-side Python callbacks of the written
    changes are not called, as for Panel's widget updates (the changes come from here)."""
    doc = pn.state.curdoc
    context = getattr(doc, "session_context", None)
    session = getattr(context, "session", None)
    if (not _PANEL_QUEUE or session is None or doc.callbacks.hold_value is not None or not pn.state.loaded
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
                document_io.schedule_write_events(doc, connections, changes)
            elif changes:
                _write_now(doc, connections, changes)
        finally:
            doc.unhold()  # (the other events, e.g. callbacks added, as Bokeh handles them)


def _write_now(doc, connections, events) -> None:
    """Write ``events`` (one message) to each connection now (Panel's ``write_events``); a page
    that closed meanwhile is skipped (Tornado raises on a closed websocket at once, and its
    session is being destroyed)."""
    for connection in connections:
        try:
            document_io.write_events(doc, [connection], events)
        except (WebSocketClosedError, StreamClosedError):
            continue


def _write_until_empty(panel_writer):
    """Panel's queue writer (``panel.io.document._dispatch_msgs``), which also writes the messages
    queued while it was writing. Panel's own ends, once the messages it took are written, by
    marking the queue idle; messages queued meanwhile then waited for the next message anyone
    sent (a page whose last change was queued so showed nothing more). Written by hand because
    Panel has no option for it: Panel's writer, then, if messages wait and no writer runs, a new
    one (Panel's writer re-schedules itself through the module's name, so that is this one too)."""

    async def write(doc):
        await panel_writer(doc)
        if (doc in document_io._WRITE_MSGS and doc not in document_io._WRITE_BLOCK
                and doc.session_context is not None):
            document_io._WRITE_BLOCK[doc] = True
            document_io._dispatch_write_task(doc, write, doc)

    write.panel_writer = panel_writer
    return write


def install() -> None:
    """Make Panel's queue writer :func:`_write_until_empty` (idempotent; nothing with another
    Panel). Also the widget messages Panel queues itself are so written."""
    if _PANEL_QUEUE and not hasattr(document_io._dispatch_msgs, "panel_writer"):
        document_io._dispatch_msgs = _write_until_empty(document_io._dispatch_msgs)


def _socket_busy(doc, connections) -> bool:
    """Whether a message is being written to the page (the test of ``panel.io.document.unlocked``)."""
    if doc in document_io._WRITE_MSGS or doc in document_io._WRITE_BLOCK:
        return True
    return any(getattr(getattr(c._socket, "write_lock", None), "_block", None) is not None
               and c._socket.write_lock._block._value == 0 for c in connections)
