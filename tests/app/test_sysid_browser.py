"""The System identification tab in headless Chromium (Playwright, TESTING.md): open the tab, press
Run, see the progress, the singular-value plot and the result table appear; screenshot to
tests/artifacts/. Uses the served app and the browser of tests/conftest.py."""
import time

import pytest

from browser_helpers import wait_until

pytestmark = pytest.mark.browser


# a figure by name among all models (HoloViews/Panel replace figures; old ones stay in the document)
JS_SINGULAR_VALUES = """() => {
  for (const d of Bokeh.documents) for (const m of d.all_models) {
    if (m.name !== 'sysid_singular_values') continue;
    for (const r of m.renderers) {
      const v = r.data_source && r.data_source.data && r.data_source.data['singular value'];
      if (v && v.length >= 8) return Array.from(v).length;
    }
  }
  return 0; }"""


def identified_frequencies(page):
    cells = page.locator(".tabulator-cell[tabulator-field='f identified (Hz)']")
    return [float(c.inner_text()) for c in cells.all()]


def test_identification_tab_runs_and_shows_results(browser_page, app_url):
    with browser_page(app_url, "sysid_tab") as (page, errors):
        page.get_by_text("System identification", exact=True).click()
        run = page.get_by_role("button", name="Run identification")
        run.wait_for(timeout=30000)
        assert identified_frequencies(page) == []
        t0 = time.time()
        run.click()
        # the page stays live while the run computes in the background: the progress text shows
        wait_until(page, lambda: page.get_by_text("Running:").is_visible(), 10)
        n_values = wait_until(page, lambda: page.evaluate(JS_SINGULAR_VALUES), 60)
        freqs = wait_until(page, lambda: identified_frequencies(page), 20)
        elapsed = time.time() - t0
        assert n_values >= 8
        # tower, BW, S, FW of the linear edgewise model at 1 rad/s (Coleman: 0.19474, 0.46039, 0.61799, 0.78112 Hz)
        assert freqs == pytest.approx([0.19474, 0.46039, 0.61799, 0.78112], rel=5e-3)
        wait_until(page, lambda: page.get_by_text("finished in").is_visible(), 10)
        print(f"\nRun to singular values and mode table in the browser: {elapsed:.2f} s")
        page.mouse.move(5, 400)  # no button tooltip over the plots in the screenshot
        page.wait_for_timeout(500)
