"""The served dashboard in headless Chromium (Playwright): slider, mode selection, animation,
method switch, errors, shareable URL and two independent sessions (on the flapwise reference
model, via the URL); the default aeroelastic turbine (wind speed, shear and its isotropic
reference); OpenFAST .lin upload. Screenshots go to tests/artifacts/ (git-ignored)."""
import re
import time
from pathlib import Path

import pytest

from browser_helpers import open_page as shared_open_page
from browser_helpers import ARTIFACTS, wait_until

pytestmark = pytest.mark.browser

LIN_DIR = Path(__file__).resolve().parents[2] / "engine" / "data" / "openfast-lin" / "ws00_ws03"
FLAP = "?model=flapwise&rotor_speed_rpm=12"  # the reference model of the first tests

# read Bokeh models by name (HoloViews is not used; each figure keeps its models)
JS_MODEL = """(name) => {
  for (const d of Bokeh.documents) { const m = d.get_model_by_name(name); if (m) return m; }
  return null; }"""
JS_MARKER = "() => { const m = (" + JS_MODEL + ")('campbell_marker'); return m ? m.location : null; }"
JS_SPECTRUM = ("() => { const m = (" + JS_MODEL + ")('spectrum_rows'); "
               "return m ? Array.from(m.data.x).map(v => v.toFixed(6)).join(',') : null; }")
JS_FRAMES = ("() => { const m = (" + JS_MODEL + ")('mode_frames'); "
             "if (!m || !m.data.ds_x.length) return null; let s = 0; const a = m.data.ds_x; "
             "for (let i = 0; i < a.length; i += 7) s += a[i] * (i % 13 + 1); return s.toFixed(9); }")
JS_FRONT = ("() => { const m = (" + JS_MODEL + ")('mode_front'); "
            "return m && m.data.xs.length ? Array.from(m.data.xs[2]).map(v => v.toFixed(5)).join(',') : null; }")
JS_LABEL = "() => { const m = (" + JS_MODEL + ")('mode_frame_label'); return m ? m.text : null; }"
# counts the page's changes sent to the server from now on (a message's content names its
# events), and those naming one of the models given by name
JS_COUNT_SENT = ("(names) => { const ids = names.map(n => (" + JS_MODEL + ")(n).id); "
                 "window.__sent = {messages: 0, naming: 0}; const send = WebSocket.prototype.send; "
                 "WebSocket.prototype.send = function (data) { if (typeof data === 'string' && "
                 "data.includes('\"events\"')) { window.__sent.messages += 1; "
                 "if (ids.some(id => data.includes(id))) window.__sent.naming += 1; } "
                 "return send.call(this, data); }; }")


def modal_page_ready(page) -> bool:
    """The Modal analysis tab has drawn its Campbell marker and its mode table."""
    return page.evaluate(JS_MARKER) is not None and first_frequency(page) is not None


def open_page(chromium, url, name, ready=None):
    """:func:`browser_helpers.open_page`, ready by default when the Modal analysis tab is drawn."""
    return shared_open_page(chromium, url, name, ready=ready or modal_page_ready)


def first_frequency(page):
    cells = page.locator(".tabulator-cell[tabulator-field='frequency (Hz)']")
    if cells.count() == 0:
        return None
    return cells.first.inner_text()


def rotor_slider(page):
    return page.locator(".noUi-handle").first


def test_slider_moves_marker_table_and_spectrum(chromium, app_url):
    ARTIFACTS.mkdir(exist_ok=True)
    with open_page(chromium, app_url + FLAP, "slider") as (page, errors):
        marker0 = page.evaluate(JS_MARKER)
        assert marker0 == pytest.approx(12.0)
        freq0, spec0 = first_frequency(page), page.evaluate(JS_SPECTRUM)
        handle = rotor_slider(page)
        handle.focus()
        t0 = time.time()
        for _ in range(20):  # 20 steps of 0.1 rpm
            handle.press("ArrowRight")
        wait_until(page, lambda: page.evaluate(JS_MARKER) == pytest.approx(14.0) and first_frequency(page) != freq0)
        latency = time.time() - t0
        wait_until(page, lambda: page.evaluate(JS_SPECTRUM) != spec0)
        assert page.evaluate(JS_MARKER) == pytest.approx(14.0)
        print(f"\nslider (20 key presses) to updated marker and table: {1000 * latency:.0f} ms")
        # a single step: measured latency of one slider change
        freq1 = first_frequency(page)
        t0 = time.time()
        handle.press("ArrowRight")
        wait_until(page, lambda: first_frequency(page) != freq1)
        print(f"one slider step to updated table: {1000 * (time.time() - t0):.0f} ms")


def show_animation(page):
    """Scroll the page to the mode-shape animation (its title)."""
    page.locator(".mode-title").first.scroll_into_view_if_needed()


def whirl_frequencies(page) -> list:
    return page.locator(".tabulator-cell[tabulator-field='response frequency (Hz)']").all_inner_texts()


def test_parts_below_the_window_are_refreshed_when_scrolled_to(chromium, app_url):
    """The whirl table and the animation, below the first screen, keep their content while a
    slider step updates what is shown, and show the new result once scrolled into view; the
    spectrum, whose top is in the window, follows at once."""
    with open_page(chromium, app_url + FLAP, "below_the_window") as (page, errors):
        wait_until(page, lambda: whirl_frequencies(page) and page.evaluate(JS_FRAMES))
        whirl0, frames0, spec0, freq0 = (whirl_frequencies(page), page.evaluate(JS_FRAMES),
                                         page.evaluate(JS_SPECTRUM), first_frequency(page))
        assert page.evaluate("() => window.scrollY") == 0
        handle = rotor_slider(page)
        handle.focus()
        for _ in range(10):  # 12 -> 13 rpm
            handle.press("ArrowRight")
        wait_until(page, lambda: first_frequency(page) != freq0 and page.evaluate(JS_SPECTRUM) != spec0)
        page.wait_for_timeout(1500)
        assert whirl_frequencies(page) == whirl0 and page.evaluate(JS_FRAMES) == frames0
        page.get_by_text("Whirl direction of each blade harmonic").scroll_into_view_if_needed()
        wait_until(page, lambda: whirl_frequencies(page) != whirl0, 10)
        show_animation(page)
        wait_until(page, lambda: page.evaluate(JS_FRAMES) != frames0, 10)
        # the animation's title names the mode and frequency a page opened at 13 rpm shows at once
        title1 = page.locator(".mode-title b").first.inner_text()
    with open_page(chromium, app_url + "?model=flapwise&rotor_speed_rpm=13", "below_the_window_direct") as (page, _):
        wait_until(page, lambda: page.evaluate(JS_FRAMES))
        assert page.locator(".mode-title b").first.inner_text() == title1


def test_select_mode_changes_animation(chromium, app_url):
    with open_page(chromium, app_url + FLAP, "animation") as (page, errors):
        frames0 = page.evaluate(JS_FRAMES)
        assert frames0 is not None
        page.locator(".tabulator-row", has_text="1st yaw").first.click()
        show_animation(page)  # below the window, it is refreshed once scrolled to (app.in_view)
        wait_until(page, lambda: page.evaluate(JS_FRAMES) != frames0)
        # frames and title are separate model updates: wait for the title too (it raced in CI)
        wait_until(page, lambda: "1st yaw" in page.locator(".mode-title b").first.inner_text())
        # the spectrum follows the selected mode
        js_spectrum_title = "() => (" + JS_MODEL + ")('spectrum_amplitude').title.text"
        wait_until(page, lambda: "1st yaw" in page.evaluate(js_spectrum_title))
        # play: the drawn blade moves frame by frame in the browser, and only there
        page.evaluate(JS_COUNT_SENT, ["mode_front", "mode_side", "mode_frame_label"])
        front0 = page.evaluate(JS_FRONT)
        page.get_by_role("button", name="▶ Play").click()
        wait_until(page, lambda: page.evaluate(JS_FRONT) != front0, 5)
        label1 = page.evaluate(JS_LABEL)
        page.wait_for_timeout(400)
        assert page.evaluate(JS_LABEL) != label1  # still advancing
        sent = page.evaluate("() => window.__sent")
        assert sent["messages"] > 0 and sent["naming"] == 0, sent  # the toggle went to the server, no frame
        page.get_by_role("button", name="❚❚ Pause").click()
        page.wait_for_timeout(150)
        label2 = page.evaluate(JS_LABEL)
        page.wait_for_timeout(300)
        assert page.evaluate(JS_LABEL) == label2  # paused


JS_PIXEL = ("([x, y]) => { const m = (" + JS_MODEL + ")('campbell_figure'); const v = Bokeh.index.find_one(m); "
            "const r = v.canvas_view.el.getBoundingClientRect(); "
            "return [r.left + v.frame.x_scale.compute(x), r.top + v.frame.y_scale.compute(y)]; }")


def test_click_campbell_line_selects_mode(chromium, app_url):
    with open_page(chromium, app_url + FLAP, "campbell_click") as (page, errors):
        page.get_by_text("Campbell sweep: 25 points").wait_for(timeout=60000)
        modes, xs, ys = page.evaluate("() => { const m = (" + JS_MODEL + ")('campbell_lines'); "
                                      "return [m.data.mode, Array.from(m.data.xs[0]), "
                                      "m.data.ys.map(a => Array.from(a))]; }")
        k, s = modes.index("1st yaw"), 18
        px, py = page.evaluate(JS_PIXEL, [xs[s], ys[k][s]])
        page.mouse.click(px, py)
        show_animation(page)
        wait_until(page, lambda: "1st yaw" in page.locator(".mode-title b").first.inner_text())
        wait_until(page, lambda: "selected_mode=1st+yaw" in page.url, 10)   # (written once settled)


def test_method_switch_and_coleman_note_from_shared_url(chromium, app_url):
    url = app_url + FLAP + ("&method=coleman&blade_stiffness_factors_1=1.1&blade_stiffness_factors_2=0.95"
                            "&blade_stiffness_factors_3=0.95")
    with open_page(chromium, url, "coleman_note") as (page, errors):
        note = page.get_by_text("Coleman is only an approximation")
        wait_until(page, lambda: note.is_visible())
        # the isotropic reference columns appear in the table
        assert page.locator(".tabulator-col", has_text="Δf vs iso").count() == 1
        freq_coleman = first_frequency(page)
        page.get_by_role("button", name="Floquet", exact=True).click()
        wait_until(page, lambda: not note.is_visible())
        wait_until(page, lambda: first_frequency(page) != freq_coleman)
        wait_until(page, lambda: "method=floquet" in page.url, 10)


def test_error_shown_and_app_recovers(chromium, app_url):
    def ready(pg):
        return pg.get_by_text("rotor_speed must be > 0").is_visible()

    with open_page(chromium, app_url + "?model=flapwise&rotor_speed_rpm=0", "error", ready=ready) as (page, errors):
        msg = page.get_by_text("rotor_speed must be > 0")
        assert first_frequency(page) is None  # no valid result yet
        handle = rotor_slider(page)
        handle.focus()
        for _ in range(30):
            handle.press("ArrowRight")
        wait_until(page, lambda: not msg.is_visible())
        wait_until(page, lambda: page.evaluate(JS_MARKER) == pytest.approx(3.0))


def test_two_sessions_do_not_interfere(chromium, app_url):
    with open_page(chromium, app_url + "?model=flapwise&rotor_speed_rpm=5", "session_a") as (a, _), \
            open_page(chromium, app_url + "?model=edgewise&rotor_speed_rpm=20", "session_b") as (b, _):
        fa, fb = first_frequency(a), first_frequency(b)
        assert a.evaluate(JS_MARKER) == pytest.approx(5.0)
        assert b.evaluate(JS_MARKER) == pytest.approx(20.0)
        assert fa != fb
        handle = rotor_slider(a)
        handle.focus()
        for _ in range(10):
            handle.press("ArrowRight")
        wait_until(a, lambda: a.evaluate(JS_MARKER) == pytest.approx(6.0))
        b.wait_for_timeout(300)
        assert b.evaluate(JS_MARKER) == pytest.approx(20.0)
        assert first_frequency(b) == fb
        assert "edge" in b.locator(".tabulator-row").first.inner_text() or \
            "tower" in b.locator(".tabulator-row").first.inner_text()


# ---- the default model: the aeroelastic NREL 5-MW turbine -------------------------------------------
def table_modes(page):
    return [c.inner_text() for c in page.locator(".tabulator-cell[tabulator-field='mode']").all()]


def slider_handle(page, control):
    """The slider handle of turbine setting ``control`` (the page shows the current model's
    controls first, in the order of app.settings.ordered_controls; checkboxes have no slider)."""
    from app.models import MODELS
    from app.settings import ordered_controls
    sliders = [c.name for c in ordered_controls(MODELS["turbine"].settings_class) if c.widget.endswith("slider")]
    return page.locator(".noUi-handle").nth(sliders.index(control))


def test_turbine_default_page_and_wind_speed(chromium, app_url):
    with open_page(chromium, app_url, "turbine_default") as (page, errors):
        modes = table_modes(page)
        assert "1st tower FA" in modes and "1st tower SS" in modes and "1st flap BW" in modes
        assert not any(m.startswith("aero lag") for m in modes)  # hidden by default
        assert page.get_by_text("aerodynamic thrust").is_visible()
        # the Campbell diagram is along the operating schedule (wind speed axis), marker at 11.4 m/s
        assert page.evaluate(JS_MARKER) == pytest.approx(11.4)
        page.get_by_text("Campbell sweep: 11 points").wait_for(timeout=90000)
        js_title = "() => (" + JS_MODEL + ")('campbell_figure').below[0].axis_label"
        wait_until(page, lambda: "wind speed" in page.evaluate(js_title), 10)
        freq0 = first_frequency(page)
        handle = slider_handle(page, "wind_speed")
        handle.focus()
        t0 = time.time()
        for _ in range(10):  # 10 steps of 0.1 m/s
            handle.press("ArrowRight")
        wait_until(page, lambda: page.evaluate(JS_MARKER) == pytest.approx(12.4) and first_frequency(page) != freq0, 30)
        print(f"\nturbine: 10 wind-speed steps to updated marker and table: {1000 * (time.time() - t0):.0f} ms")
        wind_in_url = lambda: float((re.search(r"wind_speed=([0-9.]+)", page.url) or [0, "nan"])[1])  # noqa: E731
        wait_until(page, lambda: wind_in_url() == pytest.approx(12.4), 10)   # (written once settled)
        # rotor speed and pitch follow the schedule (12.1 rpm above rated)
        wait_until(page, lambda: page.get_by_text("12.40 m/s, 12.100 rpm").count() > 0, 10)


def test_turbine_shear_shows_isotropic_reference(chromium, app_url):
    # Coleman named in the link: kept with anisotropy (else the page switches to Floquet)
    with open_page(chromium, app_url + "?method=coleman", "turbine_shear") as (page, errors):
        note = page.get_by_text("Anisotropic rotor (wind shear exponent)")
        assert not note.is_visible()
        handle = slider_handle(page, "shear_exponent")
        handle.focus()
        for _ in range(20):  # 0.20
            handle.press("ArrowRight")
        wait_until(page, lambda: note.is_visible(), 60)
        assert page.get_by_text("Coleman is only an approximation").is_visible()
        wait_until(page, lambda: page.locator(".tabulator-col", has_text="Δf vs iso").count() == 1, 10)
        # the key presses reach the server one by one: the note shows at the first, the link at the last
        shear_in_url = lambda: float((re.search(r"shear_exponent=([0-9.e-]+)", page.url) or [0, "nan"])[1])  # noqa: E731
        wait_until(page, lambda: shear_in_url() == pytest.approx(0.2), 30)


# ---- OpenFAST .lin upload -------------------------------------------------------------------------
def test_upload_lin_files_and_corrupted_file(chromium, app_url, tmp_path):
    with open_page(chromium, app_url + FLAP, "upload") as (page, errors):
        files = [str(LIN_DIR / f"ws03.0.{k}.lin") for k in (1, 13, 34)]
        page.locator("input[type=file][accept='.lin']").set_input_files(files)
        wait_until(page, lambda: "1st tower SS" in table_modes(page), 30)
        assert page.get_by_text("One operating point uploaded").is_visible()
        assert page.get_by_role("button", name="MBC average (OpenFAST)").is_visible()
        assert page.get_by_text("ws03.0.13.lin").count() >= 1  # the files of the shown point
        # another session choosing the upload model does not see these files
        def no_files(pg):
            return pg.get_by_text("no OpenFAST linearisation files uploaded yet").first.is_visible()

        with open_page(chromium, app_url + "?model=openfast", "upload_other_session", ready=no_files) as (other, _):
            assert table_modes(other) == []
        page.get_by_role("button", name="Floquet", exact=True).click()
        wait_until(page, lambda: "method=floquet" in page.url and page.get_by_text("method floquet").count() > 0, 30)
        # a corrupted file: text in a number
        text = (LIN_DIR / "ws03.0.1.lin").read_text().splitlines()
        k = next(i for i, line in enumerate(text) if "A:" in line.split() or line.startswith("A:")) + 2
        text[k] = text[k].replace(text[k].split()[0], "abc", 1)
        bad = tmp_path / "broken.1.lin"
        bad.write_text("\n".join(text) + "\n")
        page.locator("input[type=file][accept='.lin']").set_input_files([str(bad)])
        msg = page.get_by_text("broken.1.lin, line")
        wait_until(page, lambda: msg.count() > 0 and msg.first.is_visible(), 20)
        assert "is not a number" in msg.first.inner_text()
        assert "1st tower SS" in table_modes(page)  # the previous upload still shown


def test_turbine_anisotropy_switches_to_an_exact_method(chromium, app_url):
    # the default page (Coleman: exact while isotropic) shows Floquet once shear is on, Coleman a click away
    with open_page(chromium, app_url, "turbine_exact_method") as (page, errors):
        note = page.get_by_text("Anisotropic rotor (wind shear exponent)")
        handle = slider_handle(page, "shear_exponent")
        handle.focus()
        for _ in range(10):  # 0.10
            handle.press("ArrowRight")
        wait_until(page, lambda: "method=floquet" in page.url, 30)
        wait_until(page, lambda: note.is_visible() and page.get_by_text("method floquet").count() > 0, 90)
        assert not page.get_by_text("Coleman is only an approximation").is_visible()
        page.get_by_role("button", name="Coleman", exact=True).click()
        wait_until(page, lambda: page.get_by_text("Coleman is only an approximation").is_visible(), 60)
        wait_until(page, lambda: "method=coleman" in page.url, 10)
