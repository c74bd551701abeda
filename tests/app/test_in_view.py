"""Parts refreshed only while shown (app.in_view): the deferred refresh in-process; the browser's
side (a part below the window keeps its content until scrolled to) is in test_browser.py."""
from app.in_view import Deferred, InView


def _deferred():
    part = InView()
    calls, wakes = [], []
    return part, Deferred(part, lambda: calls.append(1), lambda: wakes.append(1)), calls, wakes


def test_a_shown_part_is_refreshed_at_once():
    part, deferred, calls, wakes = _deferred()
    assert part.in_view  # until a browser says otherwise
    deferred()
    deferred()
    assert calls == [1, 1] and wakes == [] and not deferred.stale


def test_a_hidden_part_is_refreshed_once_when_it_comes_into_view():
    part, deferred, calls, wakes = _deferred()
    part.in_view = False
    deferred()
    deferred()
    assert calls == [] and deferred.stale
    deferred.catch_up()  # still out of view: nothing
    assert calls == []
    part.in_view = True
    assert wakes == [1]  # the page is asked to catch up once
    deferred.catch_up()
    deferred.catch_up()
    assert calls == [1] and not deferred.stale


def test_coming_into_view_up_to_date_asks_nothing():
    part, deferred, calls, wakes = _deferred()
    part.in_view = False
    part.in_view = True
    deferred.catch_up()
    assert calls == [] and wakes == []
