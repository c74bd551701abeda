"""app.page_order: a page closed during a refresh does not stop the writes to the others."""
from tornado.websocket import WebSocketClosedError

from app import page_order


def test_a_closed_page_is_skipped_and_the_others_still_get_the_change(monkeypatch):
    written = []

    def write_events(doc, connections, events):
        (connection,) = connections
        if connection == "closed":
            raise WebSocketClosedError()
        written.append((connection, events))

    monkeypatch.setattr(page_order.document_io, "write_events", write_events)
    page_order._write_now("doc", ["closed", "open"], "event")
    assert written == [("open", ["event"])]
