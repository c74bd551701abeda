"""The page address holds the page's settings (shareable links).

Every settings object of the page declares its settings once, and its URL keys follow from that
declaration (:func:`url_keys`): the page's own (:attr:`app.state.AppState.SETTINGS`), the current
model's (:meth:`app.settings.ModelSettings.setting_names`: ``rotor_speed_rpm``, one number per
blade), and each view's (``SETTINGS`` with the view's ``URL_PREFIX``: the frequency response's
``fr_f_max``, the identification's ``id_case``, the stability map's ``map_x_points``).
:func:`sync_url` synchronises the page settings and the current model's; :func:`sync_settings`
one more object (a view's state, built when its tab is first opened).

With :func:`write_when_settled` (the served page) a setting's change reaches the address once the
changes made within :data:`SETTLE_S` of it are made too: one address write for the key presses of
one slider move, not one per press.

A link value the page cannot apply (unknown choice, out of range, not a number) is not applied:
the setting keeps its value, the address shows that value again, and the message
(:func:`url_notes`, shown above the page's tabs) names the link key, the value and why; the other
values of the link are applied.
"""
from __future__ import annotations

import json
import urllib.parse
import weakref

import param

from .state import AppState

__all__ = ["sync_url", "sync_settings", "url_keys", "url_notes", "UrlNotes", "apply_query", "write_when_settled",
           "SETTLE_S"]


class UrlNotes(param.Parameterized):
    """What the page could not apply of its link (one line per value)."""

    message = param.String(default="", doc="The link values not applied, and why ('' when all were).")

    def add(self, text: str):
        lines = [x for x in self.message.split("\n") if x]
        if text not in lines:
            self.message = "\n".join([*lines, text][-6:])

    def clear(self):
        self.message = ""


_NOTES: "weakref.WeakKeyDictionary" = weakref.WeakKeyDictionary()


def url_notes(location) -> UrlNotes:
    """The :class:`UrlNotes` of the page with ``location`` (one per page)."""
    notes = _NOTES.get(location)
    if notes is None:
        notes = _NOTES[location] = UrlNotes()
    return notes


def url_keys(obj) -> dict:
    """Setting name -> URL key of a settings object (or class): its ``SETTINGS`` (a model's
    :meth:`setting_names`) with its ``URL_PREFIX`` (none for the page's and the model's)."""
    names = obj.SETTINGS if hasattr(obj, "SETTINGS") else obj.setting_names()
    prefix = getattr(obj, "URL_PREFIX", "")
    return {name: prefix + name for name in names}


def _value(parameter, value):
    """A link value as the parameter takes it (the URL's ``null``: None where None is allowed)."""
    if value == "null" and parameter.allow_None:
        return None
    try:
        return parameter.deserialize(value) if isinstance(value, str) else value
    except Exception:
        return value


def _shown(parameter, value) -> str:
    if isinstance(value, str):
        return value
    try:
        return str(parameter.serialize(value))
    except Exception:
        return str(value)


def _apply_each(location, obj, keys: dict, values: dict):
    """``values`` (name -> link value) that failed together: apply them one at a time; a value the
    setting refuses is reported (:func:`url_notes`) and the setting's own value written back."""
    notes = url_notes(location)
    back = {}
    for name, value in values.items():
        parameter = obj.param[name]
        try:
            setattr(obj, name, _value(parameter, value))
        except Exception as exc:
            reason = str(exc).strip().rstrip(".") or type(exc).__name__
            kept = getattr(obj, name)
            notes.add(f"The link's {keys[name]}={_shown(parameter, value)} was not applied ({reason}); "
                      f"{parameter.label or name} stays {_shown(parameter, kept)}.")
            if kept is not None:
                back[keys[name]] = _serialised(parameter, kept)
    if back:
        location.update_query(**back)


def _serialised(parameter, value) -> str:
    """``value`` as ``pn.state.location`` writes it into the address."""
    try:
        value = parameter.serialize(value)
    except Exception:
        pass
    return value if isinstance(value, str) else json.dumps(value)


def sync_settings(location, obj, keys: dict | None = None):
    """Synchronise the settings of ``obj`` (:func:`url_keys`) with the page address; a link value
    it refuses is reported (module docstring)."""
    keys = keys or url_keys(obj)
    location.sync(obj, keys, on_error=lambda values: _apply_each(location, obj, keys, values))


def apply_query(location, query: dict):
    """Set the page address to ``query`` (name -> string), as opening that link does: every
    synchronised object takes its values from it (after the changes waiting to be written)."""
    getattr(location, "_write_waiting", lambda: None)()
    location.search = "?" + urllib.parse.urlencode(query)


#: s from a setting's change to the address write that includes it and the changes made meanwhile
SETTLE_S = 0.3


def write_when_settled(location, schedule, settle_s: float = SETTLE_S):
    """Write the changes of synchronised settings into ``location`` (a Panel ``Location``) at most
    once per :data:`SETTLE_S`: the first change schedules a write (``schedule(callback, seconds)``, on
    the session's event loop), which then writes every change made until it runs, in order.
    Call it before the first :func:`sync_settings` of the location.

    Why: the browser pushes a history entry for every address the server writes, and answers
    each with the new address (Panel's ``Location``: ``history.pushState``, then ``href`` back to
    the server), so a key press on a slider cost the server, besides the setting itself, one more
    message out, one in and its reply (two of each for a wind-speed step of the turbine: the
    setting, then the rotor speed and pitch from the schedule), and Back stepped through every
    key press. With ten sessions the saving made no latency difference within the load
    benchmark's spread (benchmarks/README.md). Written by hand because Panel's ``Location.sync``
    has no option for it: its watcher (``Location._update_query``) is replaced on this one
    location; a location's own writes (a new synchronisation's values) go at once, after what is
    waiting. Everything is kept on the location itself, so nothing outlives the session's page.
    With a Panel whose ``Location`` lacks these internals the address is written at every change,
    as Panel does."""
    if not (hasattr(type(location), "_update_query") and hasattr(location, "_syncing")):
        return  # pragma: no cover - another Panel
    write = type(location)._update_query.__get__(location)  # Panel's own
    waiting: list = []
    due = False  # a write is scheduled

    def written_later(*events, query=None):
        nonlocal due
        if location._syncing:  # (Panel's own test: the address is being written)
            return
        if query is not None or not events:
            write_waiting()
            write(*events, query=query)
            return
        waiting.extend(events)
        if not due:
            due = True
            schedule(scheduled_write, settle_s)

    def write_waiting():
        if waiting:
            events = list(waiting)
            waiting.clear()
            write(*events)

    def scheduled_write():
        nonlocal due
        due = False
        write_waiting()

    def after_waiting(own):
        def call(*args, **kwargs):
            write_waiting()
            return own(*args, **kwargs)
        return call

    # what reads the address first writes what waits (Panel's sync and unsync apply the address to
    # every synchronised object: an address without a waiting change would take it back)
    for name in ("sync", "unsync", "update_query"):
        setattr(location, name, after_waiting(getattr(type(location), name).__get__(location)))
    location._write_waiting = write_waiting  # (for apply_query)
    location._update_query = written_later


def sync_url(location, state: AppState):
    """Keep the page settings and the current model's settings in the page address (shareable
    links): ``?model=flapwise&rotor_speed_rpm=12&blade_stiffness_factors_1=1.1``. Only the
    current model's settings are in it; switching models swaps them."""
    named_method = location.query_params.get("method")  # a link naming the method: the user's choice
    sync_settings(location, state)
    if named_method:
        state.method_chosen = True
        if state.method != named_method and named_method in state.entry.methods:
            # the link's model reset the method to the model's default when the method itself was
            # already the link's (no change, so not applied with the model)
            state.method = named_method
    synced = []

    def follow(*events):
        if synced:
            location.unsync(synced.pop())
        current = state.current
        if current is not None:
            sync_settings(location, current)
            synced.append(current)

    follow()
    state.param.watch(follow, "model")
