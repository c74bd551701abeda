"""Page updates in the order they were made (:func:`in_order`): Bokeh's and Panel's changes to a
session's models written to the browser through one path, and every message's frames handed to
the socket at once (:func:`install`).

This works with Panel's message writing (``panel.io.document``, Panel 1.9: ``write_events``,
``schedule_write_events`` and the queue behind them); where those are missing, :func:`in_order`
does nothing special."""
from __future__ import annotations

import json
import threading
from contextlib import contextmanager

import panel as pn
from bokeh.document.events import DocumentPatchedEvent
from bokeh.protocol.message import Message
from panel.io import document as document_io
from tornado.iostream import StreamClosedError
from tornado.websocket import WebSocketClosedError, WebSocketHandler

try:
    from panel.io.model import monkeypatch_events
except ImportError:  # pragma: no cover - another Panel
    monkeypatch_events = None

__all__ = ["in_order", "install"]

#: Panel's message writing as :func:`in_order` uses it
_PANEL_QUEUE = monkeypatch_events is not None and all(
    hasattr(document_io, name) for name in ("write_events", "schedule_write_events", "_WRITE_MSGS", "_WRITE_BLOCK",
                                            "_dispatch_write_task", "_dispatch_msgs"))
#: Bokeh's message sending as :func:`_send_at_once` replaces it (Bokeh 3.x)
_BOKEH_SEND = all(hasattr(Message, name) for name in ("send", "header_json", "metadata_json", "content_json"))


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
    with several column data sources in it the browser raised "Offset is outside the bounds of
    the DataView". Nor the collected changes in one message, nor in a few: BokehJS does part of
    its work on a change asynchronously, and the browser finishes that work only before it
    handles the next message. A page refresh as one message raised that error in 5 of 8 runs of
    a browser test that uploads a ``.lin`` file: a glyph's new data is set asynchronously
    (``GlyphRendererView.set_data``), and the figure's repaint released in the same message could
    run first, so the spectrum's legend drew a row its glyph did not hold yet (most likely the
    cause with ``unlocked`` too); some of those pages kept their renderer busy without end. Cut
    after each figure's update, the messages passed that test 24 times, but loading a lesson
    raised "Cannot read properties of undefined (reading 'parent_style')" in ``update_layout``:
    a layout's new children get their views asynchronously, and a later change of the same
    message laid the page out before they had them. The gain was small: with ten sessions the
    browsers took 0.58 to 0.65 CPU s per change with one message against 0.65 to 0.77 with one
    per change, and 0.65, 0.89 and 0.64 with the cut messages against 0.68 and 0.83 in runs
    taken in turn (load benchmark, benchmarks/bench_load.py).
    While the socket is busy (a reply to the browser is being written) the changes join Panel's
    own queue instead, one message each, as Panel's would, and the queue is written to its end
    (:func:`install`). Model-side Python callbacks of the written changes are not called, as for
    Panel's widget updates (the changes come from here)."""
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
                for event in changes:
                    document_io.schedule_write_events(doc, connections, [event])
            else:
                for event in changes:
                    _write_now(doc, connections, event)
        finally:
            doc.unhold()  # (the other events, e.g. callbacks added, as Bokeh handles them)


def _write_now(doc, connections, event) -> None:
    """Write ``event`` to each connection now (Panel's ``write_events``); a page that closed
    meanwhile is skipped (Tornado raises on a closed websocket at once, and its session is being
    destroyed)."""
    for connection in connections:
        try:
            document_io.write_events(doc, [connection], [event])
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


def _send_at_once(bokeh_send):
    """Bokeh's ``Message.send`` for a server's websocket: every frame of the message (header,
    metadata, content, and a header and the bytes of each buffer) handed to the socket at once,
    under the connection's write lock as before, and then waited for together.

    Bokeh's own waits for each frame before the next. A Tornado write is a task of its own
    (``WebSocketHandler.write_message``), so each frame took at least one turn of the server's
    event loop, which on a busy server runs every session's callbacks in between: the reply
    Bokeh sends to every change a page reports (a slider value, the page address, a plot's new
    size) held the write lock for several turns, and Tornado reads a page's next message only
    once the reply to the previous one is written. Frames handed over in one go stay in order and
    together (nothing else runs between them); Panel writes its own messages the same way
    (``panel.io.document.dispatch_tornado``). Written by hand because Bokeh has no option for it.
    Anything that is not a server's websocket (Bokeh's client) is sent by Bokeh's own."""

    async def send(message, conn) -> int:
        if not isinstance(conn, WebSocketHandler):
            return await bokeh_send(message, conn)
        with await conn.write_lock.acquire():
            frames = [(message.header_json, False), (message.metadata_json, False), (message.content_json, False)]
            for buffer in message._buffers:
                frames += [(json.dumps(buffer.ref), False), (buffer.to_bytes(), True)]
            futures = [WebSocketHandler.write_message(conn, data, binary) for data, binary in frames]
            for future in futures:
                await future
            return sum(len(data) for data, _ in frames)

    send.bokeh_send = bokeh_send
    return send


def install() -> None:
    """Make Panel's queue writer :func:`_write_until_empty` and Bokeh's message sending
    :func:`_send_at_once` (idempotent; nothing with another Panel or Bokeh). Also the widget
    messages Panel queues itself are so written."""
    if _PANEL_QUEUE and not hasattr(document_io._dispatch_msgs, "panel_writer"):
        document_io._dispatch_msgs = _write_until_empty(document_io._dispatch_msgs)
    if _BOKEH_SEND and not hasattr(Message.send, "bokeh_send"):
        Message.send = _send_at_once(Message.send)


def _socket_busy(doc, connections) -> bool:
    """Whether a message is being written to the page (the test of ``panel.io.document.unlocked``)."""
    if doc in document_io._WRITE_MSGS or doc in document_io._WRITE_BLOCK:
        return True
    return any(getattr(getattr(c._socket, "write_lock", None), "_block", None) is not None
               and c._socket.write_lock._block._value == 0 for c in connections)
