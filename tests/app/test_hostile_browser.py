"""Hostile uploads in the served dashboard (headless Chromium): markup in a file's name or content
is shown as text and never runs; a file above the size limit is refused in the browser, before it
is sent, with a visible message, and the session keeps working."""
from pathlib import Path

import pytest

from browser_helpers import open_page, wait_until

pytestmark = pytest.mark.browser

LIN = Path(__file__).resolve().parents[2] / "engine" / "data" / "openfast-lin" / "Standstill.1.lin"
FLAP = "?model=flapwise&rotor_speed_rpm=12"
NAME = '<img src=x onerror="window.__xss=1">.1.lin'
CONTENT_PAYLOAD = "<svg/onload=window.__xss=2>"
MARKDOWN_PAYLOAD = "[**click**](javascript:window.__xss=3)"


def served_page(chromium, url, name):
    """:func:`browser_helpers.open_page`, ready when the mode table has rows."""
    return open_page(chromium, url, name,
                     ready=lambda page: page.locator(".tabulator-cell[tabulator-field='mode']").count() > 0)


def modes(page):
    return [c.inner_text() for c in page.locator(".tabulator-cell[tabulator-field='mode']").all()]


def upload(page, files):
    """Choose ``files`` ((name, bytes) pairs) in the page's file picker."""
    payload = [{"name": n, "mimeType": "application/octet-stream", "buffer": b} for n, b in files]
    page.locator("input[type=file][accept='.lin']").set_input_files(payload)


def test_markup_in_file_names_and_contents_is_text(chromium, app_url):
    good = LIN.read_bytes()
    lines = LIN.read_text().splitlines()
    k = next(i for i, line in enumerate(lines) if line.strip().startswith("A:")) + 3
    bad = list(lines)
    bad[k] = bad[k].replace(bad[k].split()[0], CONTENT_PAYLOAD, 1)
    described = LIN.read_text().replace("ED 1st tower fore-aft bending mode DOF", MARKDOWN_PAYLOAD, 1)
    with served_page(chromium, app_url + FLAP, "hostile_names") as (page, errors):
        upload(page, [(NAME, good)])
        wait_until(page, lambda: "1st tower SS" in modes(page), 60)
        assert page.get_by_text(NAME).count() >= 1           # the name, shown as text in the details
        # a file whose content quotes markup in the error message
        upload(page, [("broken.1.lin", "\n".join(bad).encode())])
        msg = page.get_by_text(f"'{CONTENT_PAYLOAD}' is not a number")
        wait_until(page, lambda: msg.count() > 0 and msg.first.is_visible(), 30)
        # a state description with Markdown: parsed and analysed, never a link
        upload(page, [("described.1.lin", described.encode())])
        wait_until(page, lambda: page.get_by_text("described.1.lin").count() > 0, 60)
        assert page.locator("a[href^='javascript']").count() == 0
        assert page.evaluate("() => window.__xss === undefined"), "a script from an uploaded file ran"
        assert page.locator("img[src=x]").count() == 0 and page.locator("svg[onload]").count() == 0


def test_an_oversized_file_is_refused_with_a_message_and_the_session_keeps_working(chromium, app_url):
    from app.model_openfast import MAX_UPLOAD_FILE_BYTES
    big = b" " * (MAX_UPLOAD_FILE_BYTES + 1)
    with served_page(chromium, app_url + FLAP, "oversized_upload") as (page, errors):
        upload(page, [("big.1.lin", big)])
        note = page.get_by_text(f"{MAX_UPLOAD_FILE_BYTES} bytes")
        wait_until(page, lambda: note.count() > 0 and note.first.is_visible(), 60)
        upload(page, [("Standstill.1.lin", LIN.read_bytes())])
        wait_until(page, lambda: "1st tower SS" in modes(page), 60)
