"""``panel serve --setup`` script of tests/app/test_message_order_browser.py: the app's own warm-up,
then a record of every document patch the server writes to a page. Each PATCH-DOC message gets a
number when it is made (Bokeh's ``Protocol.create``); when it is written, by Bokeh's session
(``Message.send``) or by Panel (``panel.io.document.dispatch_tornado``: at once or from its queue),
its number is appended to the file named by ``ROTORMODES_MESSAGE_LOG``, one per line."""
import itertools
import os
import runpy

import panel.io.document as panel_document
from bokeh.protocol import Protocol
from bokeh.protocol.message import Message

runpy.run_path("app/warmup.py")

_LOG = open(os.environ["ROTORMODES_MESSAGE_LOG"], "a", buffering=1)
_numbers = itertools.count()
_create = Protocol.create
_send = Message.send
_dispatch = panel_document.dispatch_tornado


def create(self, msgtype, *args, **kwargs):
    message = _create(self, msgtype, *args, **kwargs)
    if msgtype == "PATCH-DOC":
        message.made_as = next(_numbers)
    return message


def written(message):
    if getattr(message, "made_as", None) is not None:
        _LOG.write(f"{message.made_as}\n")


async def send(self, conn):
    written(self)
    return await _send(self, conn)


def dispatch_tornado(conn, events=None, msg=None):
    if msg is None and events:
        msg = conn.protocol.create("PATCH-DOC", events)
    if msg is not None:
        written(msg)
    return _dispatch(conn, msg=msg)


Protocol.create = create
Message.send = send
panel_document.dispatch_tornado = dispatch_tornado
