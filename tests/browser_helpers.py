"""Helpers shared by the browser tests (tests marked ``browser``): polling a page and opening the
served dashboard in a fresh browser context (:func:`open_page`; as a fixture, ``browser_page`` in
tests/conftest.py)."""
import time
from contextlib import contextmanager
from pathlib import Path

from playwright.sync_api import Error as PlaywrightError

#: screenshots of the browser tests (git-ignored)
ARTIFACTS = Path(__file__).resolve().parent / "artifacts"
#: the window of a browser test
VIEWPORT = {"width": 1600, "height": 1300}


def wait_until(page, predicate, timeout=20.0):
    """Poll ``predicate()`` every 50 ms until it returns a truthy value (returned) or ``timeout``
    seconds pass (AssertionError). Exceptions while the page updates count as not yet true."""
    deadline = time.time() + timeout
    while time.time() < deadline:
        try:
            value = predicate()
            if value:
                return value
        except Exception:
            pass
        page.wait_for_timeout(50)
    raise AssertionError("condition not met within %.0f s" % timeout)


@contextmanager
def open_page(chromium, url, name, ready=None, timeout=60.0, viewport=None):
    """``with open_page(chromium, url, "name") as (page, errors):`` a new browser context (its own
    session: cookies, storage) at ``url``; ``ready(page)`` (optional) is polled until true, at
    most ``timeout`` s. On leaving: a full-page screenshot ``ARTIFACTS/<name>.png`` (also when the
    block failed), the context closed, and no JavaScript error on the page (``errors``, asserted
    after a block that passed)."""
    ARTIFACTS.mkdir(exist_ok=True)
    context = chromium.new_context(viewport=viewport or VIEWPORT)
    page = context.new_page()
    errors = []
    page.on("pageerror", lambda exc: errors.append(str(exc)))
    try:
        page.goto(url)
        if ready is not None:
            wait_until(page, lambda: ready(page), timeout)
        yield page, errors
    finally:
        try:
            page.screenshot(path=str(ARTIFACTS / f"{name}.png"), full_page=True, timeout=15_000)
        except PlaywrightError as exc:  # a failed screenshot must not hide the block's own failure
            print(f"screenshot {name}.png not taken: {exc}".splitlines()[0])
        finally:
            context.close()
    assert errors == [], errors


def visible_table_modes(page) -> list:
    """The modes of the visible mode tables (a tab shown again is rendered anew; the earlier
    renderings stay in the document, hidden)."""
    cells = page.locator(".tabulator-cell[tabulator-field='mode']")
    return [cells.nth(i).inner_text() for i in range(cells.count()) if cells.nth(i).is_visible()]
