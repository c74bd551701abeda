"""Bokeh's current document restored after a failing callback (:func:`install`).

Bokeh runs every session callback and model change callback inside
``bokeh.io.doc.patch_curdoc(doc)``, which pushes ``doc`` onto one process-wide stack and pops it
after the callback, but not when the callback raises (Bokeh 3.9: no ``try``/``finally``). One
failing callback in one session so leaves that session's document as ``curdoc()`` for every later
callback of every session that does not patch it again. Panel computes a tab shown by the browser
outside such a patch, and HoloViews' ``hv.render`` attaches its figures to ``curdoc()``; once the
failing session had closed, its document was destroyed, and the next session's figures failed
with "'Document' object has no attribute '_theme'" (one session's closed websocket broke other
sessions' tabs). Written by hand because Bokeh has no option for it: the replacement is Bokeh's
own context manager with the pop in a ``finally``.
"""
from __future__ import annotations

import importlib
import sys
import weakref
from contextlib import contextmanager

import bokeh.io.doc as bokeh_doc

__all__ = ["install", "patch_curdoc"]


@contextmanager
def patch_curdoc(doc):
    """Bokeh's ``patch_curdoc``: ``doc`` is ``curdoc()`` inside the block, and the previous one is
    again after it, also when the block raises."""
    stack = bokeh_doc._PATCHED_CURDOCS
    stack.append(weakref.ref(doc))
    depth = len(stack)
    del doc
    try:
        yield
    finally:
        del stack[depth - 1:]  # this block's entry and any a failing inner block left


def install() -> None:
    """Use :func:`patch_curdoc` wherever Bokeh and Panel look it up (idempotent). Bokeh's document
    callbacks import it at each call from ``bokeh.io.doc``; Bokeh's code handler and Panel's app
    handler imported it once."""
    bokeh_doc.patch_curdoc = patch_curdoc
    for name in _IMPORTED_BY:
        module = sys.modules.get(name) or _import(name)
        if module is not None and hasattr(module, "patch_curdoc"):
            module.patch_curdoc = patch_curdoc


#: modules that import ``patch_curdoc`` by name
_IMPORTED_BY = ("bokeh.application.handlers.code", "panel.io.handlers")


def _import(name):
    try:
        return importlib.import_module(name)
    except ImportError:  # pragma: no cover - another Bokeh or Panel
        return None
