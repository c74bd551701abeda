"""Uploads in the served dashboard (headless Chromium): a 50 MB file is refused in the browser with a
visible message and never sent (the connection and the session survive: later changes still
update the page); a zipped OpenFAST deck becomes the page's turbine; a bad deck's message names
the member file, line and field and the page keeps its results."""
import io
import zipfile
from contextlib import contextmanager
from pathlib import Path

import pytest

from browser_helpers import wait_until

pytestmark = pytest.mark.browser

ROOT = Path(__file__).resolve().parents[2]
ARTIFACTS = ROOT / "tests" / "artifacts"
LIN = ROOT / "engine" / "data" / "openfast-lin" / "Standstill.1.lin"
IEA = ROOT / "engine" / "data" / "iea15mw"
ELASTODYN = "deck/IEA-15-240-RWT-Monopile/IEA-15-240-RWT-Monopile_ElastoDyn.dat"
FLAP = "?model=flapwise&rotor_speed_rpm=12"
DECK_INPUT = "input[type=file][accept='.zip']"
LIN_INPUT = "input[type=file][accept='.lin']"


def iea_zip(edit=None) -> bytes:
    files = {"deck/" + p.relative_to(IEA).as_posix(): p.read_bytes() for p in sorted(IEA.rglob("*")) if p.is_file()}
    if edit is not None:
        member, old, new = edit
        files[member] = files[member].decode().replace(old, new, 1).encode()
    buf = io.BytesIO()
    with zipfile.ZipFile(buf, "w", zipfile.ZIP_DEFLATED) as z:
        for name, data in files.items():
            z.writestr(name, data)
    return buf.getvalue()


@contextmanager
def served_page(chromium, url, name, ready=None):
    ARTIFACTS.mkdir(exist_ok=True)
    context = chromium.new_context(viewport={"width": 1600, "height": 1300})
    page = context.new_page()
    errors, closed = [], []
    page.on("pageerror", lambda exc: errors.append(str(exc)))
    page.on("websocket", lambda ws: ws.on("close", lambda *_: closed.append(ws.url)))
    page.goto(url)
    ready = ready or (lambda p: p.locator(".tabulator-cell[tabulator-field='mode']").count() > 0)
    wait_until(page, lambda: ready(page), 90)
    try:
        yield page, closed
    finally:
        page.screenshot(path=str(ARTIFACTS / f"{name}.png"), full_page=True)
        context.close()
    assert errors == [], errors


def modes(page):
    return [c.inner_text() for c in page.locator(".tabulator-cell[tabulator-field='mode']").all()]


def refusal(page):
    return page.locator(".upload-refused")


def test_a_50_mb_file_is_refused_before_it_is_sent_and_the_session_keeps_working(chromium, app_url, tmp_path):
    big = tmp_path / "huge.zip"
    big.write_bytes(b"\0" * (50 * 2 ** 20))
    big_lin = tmp_path / "huge.1.lin"
    big_lin.write_bytes(b" " * (50 * 2 ** 20))
    with served_page(chromium, app_url + FLAP, "deck_upload_50mb") as (page, closed):
        before = modes(page)
        page.locator(DECK_INPUT).set_input_files(str(big))
        wait_until(page, lambda: refusal(page).count() == 1 and refusal(page).first.is_visible(), 30)
        text = refusal(page).first.inner_text()
        assert text.startswith("huge.zip is 50 MB (52428800 bytes): larger than the limit of 10 MB") and \
            "It was not sent" in text
        assert page.locator(DECK_INPUT).evaluate("el => el.files.length") == 0   # the choice is cleared
        # the same for the linearisation files' input (the case that used to drop the connection)
        page.locator(LIN_INPUT).set_input_files(str(big_lin))
        wait_until(page, lambda: refusal(page).count() == 2, 30)
        assert "huge.1.lin is 50 MB" in refusal(page).nth(1).inner_text()
        assert closed == []                                 # the websocket is still open
        # the session keeps working: a control change still updates the page
        page.get_by_role("button", name="Hill", exact=True).click()
        status = page.get_by_text("method hill")
        wait_until(page, lambda: status.count() > 0 and status.first.is_visible(), 60)
        page.locator(LIN_INPUT).set_input_files(str(LIN))
        wait_until(page, lambda: "1st tower SS" in modes(page), 60)
        assert modes(page) != before and closed == []
        assert refusal(page).count() == 1                   # an accepted choice clears its input's message


def test_a_zipped_deck_becomes_the_page_s_turbine(chromium, app_url, tmp_path):
    good = tmp_path / "myturbine.zip"
    good.write_bytes(iea_zip())
    bad = tmp_path / "broken.zip"
    bad.write_bytes(iea_zip((ELASTODYN, "120.97", "12O.97")))
    def asks_for_the_deck(p):
        msg = p.get_by_text("no turbine deck uploaded yet")
        return msg.count() == 1 and msg.first.is_visible()   # said once (not also by the sweep)

    url = app_url + "?model=turbine-deck"
    with served_page(chromium, url, "deck_upload", ready=asks_for_the_deck) as (page, closed):
        page.locator(DECK_INPUT).set_input_files(str(good))
        summary = page.get_by_text("Loaded: myturbine.zip: IEA-15-240-RWT-Monopile.fst: tip radius 120.97 m")
        wait_until(page, lambda: summary.count() > 0 and summary.first.is_visible(), 60)
        wait_until(page, lambda: "1st tower FA" in modes(page), 120)
        assert "Your turbine" in page.locator("select").first.evaluate("el => el.options[el.selectedIndex].text")
        shown = modes(page)
        page.locator(DECK_INPUT).set_input_files(str(bad))
        msg = page.get_by_text("IEA-15-240-RWT-Monopile_ElastoDyn.dat, line")
        wait_until(page, lambda: msg.count() > 0 and msg.first.is_visible(), 60)
        assert "field TipRad: expected a number, got '12O.97'" in msg.first.inner_text()
        assert modes(page) == shown and closed == []        # the loaded turbine stays
