"""Helpers shared by the browser tests (tests marked ``browser``)."""
import time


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
