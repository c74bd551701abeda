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


def test_messages_queued_while_panels_writer_wrote_are_written_too(monkeypatch):
    """Panel's writer marks its queue idle after the messages it took; the mended writer starts
    again for those queued meanwhile, and stops once the queue is empty."""
    import asyncio
    import threading

    class Doc:  # a served page's document, as the writer sees it
        session_context = object()

    doc = Doc()
    queue, block, written, started = {}, {}, [], []
    io = page_order.document_io
    monkeypatch.setattr(io, "_WRITE_MSGS", queue)
    monkeypatch.setattr(io, "_WRITE_BLOCK", block)

    async def panels_writer(d):  # takes the queue, writes it; a message arrives meanwhile
        taken = queue.pop(d, [])
        if taken == ["first"]:
            queue[d] = ["second"]
        written.extend(taken)
        block.pop(d, None)  # idle, though "second" waits

    tasks = []
    monkeypatch.setattr(io, "_dispatch_write_task",
                        lambda d, fn, *a: (started.append(fn), tasks.append(asyncio.ensure_future(fn(*a)))))
    write = page_order._write_until_empty(panels_writer)

    async def run():
        queue[doc], block[doc] = ["first"], True
        await write(doc)
        while tasks:
            await tasks.pop(0)

    # (in a thread of its own: a browser test's event loop may be running in this one)
    worker = threading.Thread(target=asyncio.run, args=(run(),))
    worker.start()
    worker.join(10)
    assert written == ["first", "second"]
    assert started == [write] and doc not in block and doc not in queue


def test_install_wraps_panels_writer_once(monkeypatch):
    io = page_order.document_io
    original = getattr(io._dispatch_msgs, "panel_writer", io._dispatch_msgs)  # (Panel's own)
    monkeypatch.setattr(io, "_dispatch_msgs", original)
    page_order.install()
    page_order.install()
    assert io._dispatch_msgs.panel_writer is original


def test_a_messages_frames_are_handed_to_the_socket_before_any_is_waited_for(monkeypatch):
    """Bokeh's sending, replaced: the header, metadata, content and each buffer's header and
    bytes go to the socket in order, all before the first write completes, under the write lock;
    anything but a server's websocket is sent by Bokeh's own."""
    import asyncio
    import threading

    from tornado.locks import Lock
    from tornado.websocket import WebSocketHandler

    class Handler(WebSocketHandler):  # a server's websocket, as Bokeh's WSHandler is one
        def __init__(self):
            self.write_lock = Lock()

    class Buffer:
        def __init__(self, ref, data):
            self.ref, self.data = ref, data

        def to_bytes(self):
            return self.data

    class Message:
        header_json, metadata_json, content_json = "header", "{}", "content"
        _buffers = [Buffer({"id": 1}, b"one"), Buffer({"id": 2}, b"two")]

    written, seen_when_done, locked = [], [], []

    def write_message(conn, data, binary=False):
        written.append((data, binary))
        locked.append(conn.write_lock._block._value == 0)
        future = asyncio.get_running_loop().create_future()
        asyncio.get_running_loop().call_soon(lambda: (seen_when_done.append(len(written)), future.set_result(None)))
        return future

    monkeypatch.setattr(WebSocketHandler, "write_message", write_message)
    bokeh_sent = []

    async def bokeh_send(message, conn):
        bokeh_sent.append(conn)
        return 0

    send = page_order._send_at_once(bokeh_send)
    results = []
    # (in a thread of its own: a browser test's event loop may be running in this one)
    worker = threading.Thread(target=lambda: results.append(asyncio.run(send(Message(), Handler()))))
    worker.start()
    worker.join(10)
    assert written == [("header", False), ("{}", False), ("content", False), ('{"id": 1}', False), (b"one", True),
                       ('{"id": 2}', False), (b"two", True)]
    assert seen_when_done[0] == 7 and all(locked)  # every frame handed over before the first completed
    assert results == [sum(len(data) for data, _ in written)]
    worker = threading.Thread(target=lambda: asyncio.run(send(Message(), "a client connection")))
    worker.start()
    worker.join(10)
    assert bokeh_sent == ["a client connection"] and len(written) == 7
