"""The Stability map tab in headless Chromium (Playwright, TESTING.md): compute a small map of the
flapwise model, read the damping values from the page's heat map and compare them with the
engine's map; a click on the map sets the page's operating point (the shared link shows it); the
colour choice shows the frequency instead.
Screenshot to tests/artifacts/."""
import re

import numpy as np
import pytest

from browser_helpers import wait_until
from engine.core.units import RAD_S_PER_RPM
from engine.models import FlapwiseModel
from engine.sweep.stability_map import MapAxis, stability_map

pytestmark = pytest.mark.browser


# the hover points of the heat map: a data source with a zeta_pct column (old figures stay in the document)
JS_MAP = """() => {
  let best = null;
  for (const d of Bokeh.documents) for (const m of d.all_models) {
    const data = m.data;
    if (!data || !data['zeta_pct']) continue;
    const z = Array.from(data['zeta_pct']);
    if (z.filter(v => Number.isFinite(v)).length === z.length)
      best = {x: Array.from(data['x']), y: Array.from(data['y']), z: z, mode: Array.from(data['mode'])};
  }
  return best; }"""
# every image of the document, flattened (row 0: the lowest y)
JS_IMAGES = """() => {
  const out = [];
  for (const d of Bokeh.documents) for (const m of d.all_models) {
    const data = m.data;
    if (data && data['image'] && data['image'].length) out.push(Array.from(data['image'][0]));
  }
  return out; }"""


def test_map_tab_fills_in_and_sets_the_operating_point(browser_page, app_url):
    url = app_url + "?model=flapwise&blade_stiffness_factors_2=0.95&blade_stiffness_factors_3=0.95"
    with browser_page(url, "map_tab", viewport={"width": 1600, "height": 1100}) as (page, errors):
        page.get_by_text("Stability map", exact=True).click()
        button = page.get_by_role("button", name="Compute map")
        button.wait_for(timeout=30000)
        button.click()
        data = wait_until(page, lambda: (lambda d: d if d and len(d["z"]) == 24 else None)(page.evaluate(JS_MAP)),
                          90)
        wait_until(page, lambda: page.get_by_text("Map of 24 points").is_visible(), 20)
        # the engine's map of the page's defaults: rotor speed 1..30 rpm (6) x blade-1 stiffness 0.9..1.1 (4)
        speeds_rpm, factors = np.linspace(1.0, 30.0, 6), np.linspace(0.9, 1.1, 4)
        ref = stability_map(FlapwiseModel(blade_stiffness_factors=(1.0, 0.95, 0.95)),
                            MapAxis("rotor_speed", speeds_rpm * RAD_S_PER_RPM),
                            MapAxis("blade_stiffness_factors_1", factors))
        least = ref.least_damped
        np.testing.assert_allclose(data["x"], np.tile(speeds_rpm, 4), rtol=1e-12)
        np.testing.assert_allclose(data["y"], np.repeat(factors, 6), rtol=1e-12)
        np.testing.assert_allclose(data["z"], 100 * least.damping_ratio.ravel(), rtol=1e-9)
        assert data["mode"] == [label for row in least.label for label in row]
        # click the middle of the map: the nearest grid point becomes the operating point
        canvas = page.locator("canvas").nth(page.locator("canvas").count() - 1)
        box = canvas.bounding_box()
        page.mouse.click(box["x"] + box["width"] * 0.45, box["y"] + box["height"] * 0.5)
        note = wait_until(page, lambda: page.get_by_text("Operating point set to").inner_text(), 20)
        rpm, f1 = (float(v) for v in re.findall(r"= ([0-9.]+)", note))
        assert rpm in [float(f"{v:.4g}") for v in speeds_rpm] and f1 in [float(f"{v:.4g}") for v in factors]
        def url_value(name):
            found = re.search(name + r"=([0-9.]+)", page.url)
            return float(found.group(1)) if found else None
        wait_until(page, lambda: url_value("blade_stiffness_factors_1") == pytest.approx(f1, rel=1e-3), 20)
        assert url_value("rotor_speed_rpm") == pytest.approx(rpm, rel=1e-3)
        # the operating point is a grid point: its value is one of the map's
        assert min(abs(factors - url_value("blade_stiffness_factors_1"))) < 1e-12
        assert min(abs(speeds_rpm - url_value("rotor_speed_rpm"))) < 1e-9
        # the colour choice: the heat map shows the least-damped mode's frequency (Hz)
        page.get_by_role("button", name="frequency", exact=True).click()
        frequency = least.frequency_hz.ravel()
        wait_until(page, lambda: any(len(im) == frequency.size and np.allclose(im, frequency, rtol=1e-9, atol=0)
                                     for im in page.evaluate(JS_IMAGES)), 20)
        page.mouse.move(5, 400)
        page.wait_for_timeout(300)
