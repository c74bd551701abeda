"""The Frequency response tab in headless Chromium: open it on the anisotropic flapwise rotor (a
shared link), see the RMS curve and the attributed peaks, and compare the plotted peak frequencies
with the engine's. Uses the served app and the browser of tests/conftest.py."""

import numpy as np
import pytest

from browser_helpers import wait_until
from engine.models import FlapwiseModel
from engine.sysid.model_response import model_frequency_response

pytestmark = pytest.mark.browser

URL = ("?model=flapwise&rotor_speed_rpm=12&blade_stiffness_factors_1=1.1&blade_stiffness_factors_2=0.95"
       "&blade_stiffness_factors_3=0.95")
JS_SOURCE = """([name, col]) => {
  for (const d of Bokeh.documents) { const m = d.get_model_by_name(name);
    if (m && m.data[col] && m.data[col].length) return Array.from(m.data[col]); }
  return null; }"""


def test_frequency_response_tab_shows_the_engines_peaks(browser_page, app_url):
    with browser_page(app_url + URL, "response_tab") as (page, errors):
        page.get_by_text("Frequency response", exact=True).first.click()
        peaks = wait_until(page, lambda: page.evaluate(JS_SOURCE, ["response_peaks", "f"]), 60)
        curve = wait_until(page, lambda: page.evaluate(JS_SOURCE, ["response_curve_0", "rms"]), 10)
        texts = page.evaluate(JS_SOURCE, ["response_peaks", "text"])
        markers = page.evaluate(JS_SOURCE, ["response_markers", "text"])
        wait_until(page, lambda: page.get_by_text("computed in").is_visible(), 10)
        # the harmonics control: a truncation of 3 reaches the engine (the status names it)
        box = page.get_by_placeholder("automatic")
        box.fill("3")
        box.press("Enter")
        page.get_by_role("button", name="Compute response").click()
        wait_until(page, lambda: page.get_by_text("harmonics |j| ≤ 3 ").count() > 0, 60)
        page.mouse.move(5, 400)
        page.wait_for_timeout(300)
    model = FlapwiseModel(rotor_speed=12 * 2 * np.pi / 60, blade_stiffness_factors=(1.1, 0.95, 0.95))
    ref = model_frequency_response(model, ["tilt"], ["tilt"], np.linspace(0.2, 2.3, 1500))
    assert len(curve) == 1500
    assert peaks == pytest.approx([p.frequency_hz for p in ref.peaks], abs=1e-9)
    assert texts == [p.text for p in ref.peaks]
    assert any(t.startswith("1st FW flap - 2P") or "- 2P" in t for t in markers)
