"""Per-session plumbing shared by the tabs: how background results reach a Bokeh document."""
from __future__ import annotations

import panel as pn
from panel.io.state import set_curdoc

from .runners import SyncRunner, ThreadRunner

__all__ = ["deliver_to", "session_runner", "is_served"]


def deliver_to(doc):
    """A ``deliver`` for ThreadRunner: run the callback on ``doc``'s event loop (document locked)."""

    def deliver(callback):
        if doc is None or doc.session_context is None:
            callback()
            return
        try:
            with set_curdoc(doc):
                pn.state.execute(callback, schedule=True)
        except Exception:  # session already closed
            pass

    return deliver


def is_served() -> bool:
    doc = pn.state.curdoc
    return doc is not None and doc.session_context is not None


def session_runner():
    """ThreadRunner delivering to the current served session, else a SyncRunner (tests, scripts)."""
    return ThreadRunner(deliver_to(pn.state.curdoc)) if is_served() else SyncRunner()
