"""Export in the served page (headless Chromium): a figure saved as PNG and SVG from its toolbar,
and the HTML report downloaded and opened on its own (no server, no network)."""
from pathlib import Path

import pytest

from browser_helpers import wait_until

pytestmark = pytest.mark.browser

ARTIFACTS = Path(__file__).resolve().parents[1] / "artifacts"
FLAP = "?model=flapwise&rotor_speed_rpm=12"


def _table_modes(page):
    return [c.inner_text() for c in page.locator(".tabulator-cell[tabulator-field='mode']").all()]


def _open(chromium, url):
    context = chromium.new_context(viewport={"width": 1600, "height": 1300}, accept_downloads=True)
    page = context.new_page()
    errors = []
    page.on("pageerror", lambda exc: errors.append(str(exc)))
    page.goto(url)
    wait_until(page, lambda: len(_table_modes(page)) == 5, 60)
    return context, page, errors


def test_figure_saved_as_png_and_svg(chromium, app_url, tmp_path):
    context, page, errors = _open(chromium, app_url + FLAP)
    try:
        # the Campbell diagram's toolbar (the first figure; short figures keep the action in the
        # toolbar's overflow menu)
        wait_until(page, lambda: page.locator("[title='Save as SVG']").count() >= 1, 30)
        with page.expect_download() as info:
            page.locator("[title='Save as PNG']").first.click(force=True)
        png = info.value
        assert png.suggested_filename == "campbell.png"
        data = Path(png.path()).read_bytes()
        assert data[:8] == b"\x89PNG\r\n\x1a\n" and len(data) > 5000
        with page.expect_download() as info:
            page.locator("[title='Save as SVG']").first.click(force=True)
        svg = info.value
        assert svg.suggested_filename == "campbell.svg"
        text = Path(svg.path()).read_text()
        assert text.lstrip().startswith("<svg") and "</svg>" in text
        # vector text: the title, an axis label and the line labels of the modes
        for words in ("Campbell diagram", "rotor speed (rpm)", "1st BW flap", "1st tilt"):
            assert words in text, words
        (tmp_path / "campbell.svg").write_text(text)
        # the SVG renders as an image of the figure's size
        shot = context.new_page()
        shot.goto((tmp_path / "campbell.svg").as_uri())
        size = shot.evaluate("() => { const s = document.querySelector('svg').getBoundingClientRect(); "
                             "return [s.width, s.height]; }")
        assert size[0] > 300 and size[1] > 300
        shot.close()
    finally:
        page.screenshot(path=str(ARTIFACTS / "export_figure.png"), full_page=True)
        context.close()
    assert errors == [], errors


def test_report_downloaded_and_read_offline(chromium, app_url, tmp_path):
    context, page, errors = _open(chromium, app_url + FLAP)
    try:
        modes = _table_modes(page)
        with page.expect_download() as info:
            page.get_by_text("Download report (HTML)").click()
        report = info.value
        assert report.suggested_filename == "rotormodes-report.html"
        text = Path(report.path()).read_text()
        assert "<h1>Modal analysis: Flapwise reference model (5 DOF)</h1>" in text
        assert "<td>Rotor speed (rpm)</td><td>12</td>" in text and "<td>Method</td><td>Floquet</td>" in text
        for m in modes:  # the page's mode table, every mode
            assert f"<td>{m}</td>" in text, m
        for caption in ("Campbell diagram", "Damping", "Harmonic spectrum of the selected mode"):
            assert f"<figcaption>{caption}</figcaption>" in text
        # opened as a file, without the server: the four figures draw, nothing fails
        path = tmp_path / "report.html"
        path.write_text(text)
        offline = context.new_page()
        offline_errors = []
        offline.on("pageerror", lambda exc: offline_errors.append(str(exc)))
        offline.route("http*://**", lambda route: route.abort())  # no network
        offline.goto(path.as_uri())
        wait_until(offline, lambda: offline.locator("canvas").count() >= 4, 30)
        assert offline.get_by_text("Modes at the operating point").is_visible()
        offline.screenshot(path=str(ARTIFACTS / "export_report.png"), full_page=True)
        offline.close()
        assert offline_errors == [], offline_errors
    finally:
        context.close()
    assert errors == [], errors


def test_standstill_page_names_in_words(chromium, app_url):
    """Parked flapwise rotor (Coleman): the field's names in the table, components in words, the
    whirl table says why there is no whirl."""
    context = chromium.new_context(viewport={"width": 1600, "height": 1300})
    page = context.new_page()
    errors = []
    page.on("pageerror", lambda exc: errors.append(str(exc)))
    try:
        page.goto(app_url + "?model=flapwise&rotor_speed_rpm=0&method=coleman")
        wait_until(page, lambda: len(_table_modes(page)) == 5, 60)
        assert _table_modes(page) == ["1st flap yaw", "1st flap tilt", "1st flap collective", "1st yaw", "1st tilt"]
        comps = [c.inner_text() for c in
                 page.locator(".tabulator-cell[tabulator-field='dominant components']").all()]
        assert comps and all("%" in c and ":" not in c and "_" not in c for c in comps), comps
        wait_until(page, lambda: page.get_by_text("At standstill nothing turns").count() > 0, 20)
        assert "BW" not in " ".join(_table_modes(page)) and "(2)" not in " ".join(comps)
    finally:
        page.screenshot(path=str(ARTIFACTS / "standstill_names.png"), full_page=True)
        context.close()
    assert errors == [], errors
