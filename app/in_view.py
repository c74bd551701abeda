"""Parts of the page refreshed only while the browser shows them.

A page is taller than a window: the whirl table and the mode-shape animation sit below the
Campbell diagram and the mode table. Updating them on every slider step costs the browser (a
table re-rendered, two figures repainted) and the server (the animation's frames computed and
sent) as much as a visible part, for nothing the user sees. An :class:`InView` mark in such a
part's layout tells the server whether the browser's window shows the part (an
``IntersectionObserver``, which the browser runs only when the answer changes, never per scroll
event). :class:`Deferred` runs a part's refresh at once while it is shown, and otherwise once,
when it comes into view.

A page that no browser shows (in-process, the tests of the state) counts as shown: ``in_view``
is true until a browser says otherwise, so the first page a browser gets is complete.
"""
from __future__ import annotations

from collections.abc import Callable

import param
from panel.reactive import ReactiveHTML

__all__ = ["Deferred", "InView"]


class InView(ReactiveHTML):
    """An empty mark, placed as a child of a layout (a Column), that reports whether the browser's
    window shows any of that layout (``in_view``). It does not wrap the part: the part's own
    views stay as Panel renders them. (A ReactiveHTML, rendered with the page: a JSComponent's
    module is imported asynchronously, and the page's other views then took patches before they
    had rendered, e.g. Panel's Progress bar.)"""

    in_view = param.Boolean(default=True, doc="""
        Whether the part is within MARGIN_PX of the browser's window (True until a browser reports).""")

    #: a part this close to the window counts as shown, so that it is ready when scrolled to (px)
    MARGIN_PX = 200

    _template = '<div id="mark"></div>'

    # the mark sits in the shadow root of its own view, whose element sits in the shadow root of
    # the layout holding it: the layout's element is two hosts up
    _scripts = {
        "render": """
let part = mark
for (let k = 0; k < 2 && part.getRootNode().host != null; k++)
  part = part.getRootNode().host
state.observer = new IntersectionObserver((entries) => {
  const shown = entries[entries.length - 1].isIntersecting
  if (shown !== data.in_view)
    data.in_view = shown
}, {rootMargin: "%dpx 0px"})
state.observer.observe(part)
""" % MARGIN_PX,
        "remove": "if (state.observer != null) state.observer.disconnect()",
    }


class Deferred:
    """Calls ``refresh()`` now while ``part`` is in view; otherwise remembers that the part is out
    of date and calls ``wake()`` when it comes into view (``wake`` should lead to
    :meth:`catch_up`, e.g. by queueing the page's update that calls it)."""

    def __init__(self, part: InView, refresh: Callable[[], None], wake: Callable[[], None]):
        self.part = part
        self._refresh = refresh
        self._wake = wake
        #: whether the part shows an older state than the page's
        self.stale = False
        part.param.watch(self._shown, "in_view")

    def __call__(self):
        if not self.part.in_view:
            self.stale = True
            return
        self.stale = False
        self._refresh()

    def catch_up(self):
        """Refresh the part if it is out of date (and now in view; nothing otherwise)."""
        if self.stale:
            self()

    def _shown(self, event):
        if event.new and self.stale:
            self._wake()
