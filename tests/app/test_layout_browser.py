"""Page layout and plot legibility in headless Chromium at a laptop (1366x768) and a lecture-hall
(1920x1080) viewport: no sideways scrolling, the mode table's last column in view, line labels of
the Campbell and damping plots that do not overlap, every spectrum coordinate in a legend outside
the data, controls found by their label text, no value bubbles left over the controls, the
schedule note, and the upload box agreeing with the analysis.

How label overlap is measured: Bokeh draws the labels on a canvas, so the test computes each
label's box the way the canvas draws it, from the rendered figure: the label's data position
through the figure view's own scales (``frame.x_scale`` / ``frame.y_scale``, canvas pixels), its
glyph's offsets, alignment and baseline, and its text measured with the glyph's font in the
page (``CanvasRenderingContext2D.measureText``: width and font bounding-box height). Two boxes
overlap when they intersect by more than half a pixel; a box must also lie inside the plot area
(else it is clipped).
"""
from contextlib import contextmanager
from pathlib import Path

import pytest

from browser_helpers import wait_until

pytestmark = pytest.mark.browser

ARTIFACTS = Path(__file__).resolve().parents[1] / "artifacts"
LIN_DIR = Path(__file__).resolve().parents[2] / "engine" / "data" / "openfast-lin" / "ws00_ws03"
VIEWPORTS = [(1366, 768), (1920, 1080)]

JS_MODEL = """(name) => {
  for (const d of Bokeh.documents) { const m = d.get_model_by_name(name); if (m) return m; }
  return null; }"""

# boxes (canvas pixels) of every visible text label of a figure, and its plot area
JS_LABEL_BOXES = """(figure) => {
  const model = (""" + JS_MODEL + """)(figure);
  if (model == null) return null;
  const view = Bokeh.index.find_one(model);
  if (view == null) return null;
  const frame = view.frame;
  const value = (p) => (p != null && typeof p === "object" && "value" in p) ? p.value : p;
  const column = (data, p) => {
    if (p == null || typeof p !== "object" || !("field" in p)) return null;
    return Array.from(data.get ? data.get(p.field) : data[p.field]);
  };
  const ctx = document.createElement("canvas").getContext("2d");
  const boxes = [];
  for (const r of model.renderers) {
    const g = r.glyph;
    if (g == null || g.type !== "Text" || !r.visible) continue;
    const data = r.data_source.data;
    const xs = column(data, g.x), ys = column(data, g.y), texts = column(data, g.text);
    if (xs == null || !xs.length) continue;
    ctx.font = `${value(g.text_font_style) ?? "normal"} ${value(g.text_font_size)} ${value(g.text_font)}`;
    const align = value(g.text_align), baseline = value(g.text_baseline);
    const dx = value(g.x_offset) ?? 0, dy = value(g.y_offset) ?? 0;
    for (let i = 0; i < xs.length; i++) {
      const m = ctx.measureText(String(texts[i]));
      const w = m.width, h = m.fontBoundingBoxAscent + m.fontBoundingBoxDescent;
      const sx = frame.x_scale.compute(xs[i]) + dx, sy = frame.y_scale.compute(ys[i]) + dy;
      const x0 = align === "right" ? sx - w : align === "center" ? sx - w / 2 : sx;
      const y0 = baseline === "top" ? sy : baseline === "middle" ? sy - h / 2 : sy - h;
      boxes.push({text: String(texts[i]), x0, y0, x1: x0 + w, y1: y0 + h});
    }
  }
  const b = frame.bbox;
  return {boxes, frame: {x0: b.left, y0: b.top, x1: b.right, y1: b.bottom}};
}"""


# the middle point of the Campbell line farthest from every other line (page pixels) and its mode
JS_HOVER_TARGET = """() => {
  const model = (""" + JS_MODEL + """)("campbell_figure");
  const view = Bokeh.index.find_one(model);
  const src = (""" + JS_MODEL + """)("campbell_lines").data;
  const px = (t, i) => [view.frame.x_scale.compute(src.xs[t][i]), view.frame.y_scale.compute(src.ys[t][i])];
  let best = null;
  for (let t = 0; t < src.xs.length; t++) {
    const i = Math.floor(src.xs[t].length / 2);
    const [x, y] = px(t, i);
    if (!isFinite(y)) continue;
    let d = Infinity;
    for (let u = 0; u < src.xs.length; u++) if (u !== t)
      for (let k = 0; k < src.xs[u].length; k++) {
        const [a, b] = px(u, k);
        if (isFinite(b)) d = Math.min(d, Math.hypot(a - x, b - y));
      }
    if (best == null || d > best.d) best = {d, x, y, mode: src.mode[t]};
  }
  const r = view.canvas_view.el.getBoundingClientRect();
  return {x: r.left + best.x, y: r.top + best.y, mode: best.mode};
}"""


def _new_page(chromium, url, size):
    context = chromium.new_context(viewport={"width": size[0], "height": size[1]})
    page = context.new_page()
    errors = []
    page.on("pageerror", lambda exc: errors.append(str(exc)))
    page.goto(url)
    try:
        wait_until(page, lambda: page.locator(".tabulator-cell[tabulator-field='mode']").count() > 0, 90)
    except AssertionError as exc:  # what the page showed and said instead
        ARTIFACTS.mkdir(exist_ok=True)
        page.screenshot(path=str(ARTIFACTS / f"no_table_{size[0]}.png"), full_page=True)
        context.close()
        raise AssertionError(f"{exc}: no mode table at {url}; page errors: {errors}") from None
    return context, page, errors


@contextmanager
def open_page(chromium, url, name, size):
    ARTIFACTS.mkdir(exist_ok=True)
    context, page, errors = _new_page(chromium, url, size)
    try:
        yield page, errors
    finally:
        page.screenshot(path=str(ARTIFACTS / f"{name}_{size[0]}.png"), full_page=True)
        context.close()
    assert errors == [], errors


@pytest.fixture(scope="module")
def default_pages(chromium, app_url):
    """The default page (the turbine along its schedule) once per viewport, shared by the tests
    that only read it (layout, labels, hover): ``default_pages(size) -> (page, errors)``."""
    opened = {}

    def get(size):
        if size not in opened:
            opened[size] = _new_page(chromium, app_url, size)
        return opened[size][1:]
    yield get
    for context, _, _ in opened.values():
        context.close()


@contextmanager
def default_page(default_pages, name, size):
    """``with default_page(default_pages, "name", size) as (page, errors):`` the shared default page;
    on leaving a screenshot ``ARTIFACTS/<name>_<width>.png`` and no JavaScript error so far."""
    ARTIFACTS.mkdir(exist_ok=True)
    page, errors = default_pages(size)
    try:
        yield page, errors
    finally:
        page.screenshot(path=str(ARTIFACTS / f"{name}_{size[0]}.png"), full_page=True)
    assert errors == [], errors


def page_at(chromium, app_url, default_pages, query, name, size):
    """The shared default page for an empty ``query``, else a page of its own."""
    if not query:
        return default_page(default_pages, name, size)
    return open_page(chromium, app_url + query, name, size)


def wait_for_sweep(page):
    page.get_by_text("Campbell sweep:").first.wait_for(timeout=120000)
    # the browser draws the new data: two animation frames (BokehJS repaints in the next one)
    page.evaluate("() => new Promise(r => requestAnimationFrame(() => requestAnimationFrame(r)))")


def overlaps(boxes, tol=0.5):
    """Pairs of labels whose boxes intersect by more than ``tol`` pixels both ways."""
    out = []
    for i, a in enumerate(boxes):
        for b in boxes[i + 1:]:
            wide = min(a["x1"], b["x1"]) - max(a["x0"], b["x0"])
            tall = min(a["y1"], b["y1"]) - max(a["y0"], b["y0"])
            if wide > tol and tall > tol:
                out.append((a["text"], b["text"]))
    return out


def outside(boxes, frame, tol=0.5):
    return [b["text"] for b in boxes if b["x0"] < frame["x0"] - tol or b["x1"] > frame["x1"] + tol
            or b["y0"] < frame["y0"] - tol or b["y1"] > frame["y1"] + tol]


@pytest.mark.parametrize("size", VIEWPORTS, ids=lambda s: f"{s[0]}x{s[1]}")
def test_no_sideways_scroll_and_the_table_fits(chromium, app_url, default_pages, size):
    # isotropic (5 columns) and with wind shear (the two columns of changes against the isotropic rotor)
    for query, name, columns in (("", "layout", 5), ("?shear_exponent=0.2&method=floquet", "layout_shear", 7)):
        with page_at(chromium, app_url, default_pages, query, name, size) as (page, errors):
            wait_for_sweep(page)
            table = page.locator(".tabulator",
                                 has=page.locator(".tabulator-col[tabulator-field='dominant components']"))
            wait_until(page, lambda: table.locator(".tabulator-col[tabulator-field]").count() >= columns + 1, 60)
            width, inner = page.evaluate("() => [document.scrollingElement.scrollWidth, window.innerWidth]")
            print(f"\n{size[0]}x{size[1]} {name}: page {width} px wide in a {inner} px window")
            assert width <= inner
            # the mode table's last column inside the table's visible area and the window; no cell
            # text and no column title cut
            holder = table.locator(".tabulator-tableholder").bounding_box()
            col = table.locator(".tabulator-col").last.bounding_box()
            assert col["x"] + col["width"] <= holder["x"] + holder["width"] + 1
            assert holder["x"] + holder["width"] <= inner
            cut = table.locator(".tabulator-cell, .tabulator-col-title").evaluate_all(
                "els => els.filter(c => c.textContent.trim() && c.scrollWidth > c.clientWidth + 1)"
                ".map(c => c.textContent)")
            assert cut == []


@pytest.mark.parametrize("size", VIEWPORTS, ids=lambda s: f"{s[0]}x{s[1]}")
def test_line_labels_do_not_overlap(chromium, app_url, default_pages, size):
    # the turbine along its schedule (close modes at 0.2-0.7 Hz and 0-10 % damping), then versus
    # rotor speed with the excitation orders leaving through the top and the right edge; the
    # flapwise rotor (backward and forward whirl from one frequency at standstill)
    for query, name in (("", "labels_schedule"), ("?sweep_axis=rotor_speed", "labels_rotor_speed"),
                        ("?model=flapwise&rotor_speed_rpm=12", "labels_flapwise")):
        with page_at(chromium, app_url, default_pages, query, name, size) as (page, errors):
            wait_for_sweep(page)
            for figure in ("campbell_figure", "damping_figure"):
                found = wait_until(page, lambda: page.evaluate(JS_LABEL_BOXES, figure), 30)
                boxes = found["boxes"]
                assert len(boxes) >= (8 if "flapwise" not in query else 3), boxes  # every track labelled
                pairs = overlaps(boxes)
                print(f"\n{size[0]} {name} {figure}: {len(boxes)} labels, {len(pairs)} overlapping pairs {pairs}")
                assert pairs == []
                assert outside(boxes, found["frame"]) == []


def test_hover_names_every_line(default_pages):
    with default_page(default_pages, "hover", VIEWPORTS[0]) as (page, errors):
        wait_for_sweep(page)
        covered = page.evaluate("""(figure) => {
          const model = (""" + JS_MODEL + """)(figure);
          const hovered = new Set();
          for (const t of model.toolbar.tools) if (t.type === "HoverTool")
            for (const r of (Array.isArray(t.renderers) ? t.renderers : [])) hovered.add(r.id);
          return model.renderers.filter(r => r.glyph.type === "MultiLine"
                 && r.data_source.name !== "campbell_leaders").map(r => [r.data_source.name, hovered.has(r.id)]);
        }""", "campbell_figure")
        assert {name for name, _ in covered} >= {"campbell_lines", "campbell_reference", "campbell_rays"}
        assert all(ok for _, ok in covered), covered
        # a real hover over the middle of a line names its mode
        target = page.evaluate(JS_HOVER_TARGET)
        page.mouse.move(target["x"] - 20, target["y"] - 20)
        page.mouse.move(target["x"], target["y"])
        tip = page.locator(".bk-tooltip-content", has_text=target["mode"])
        wait_until(page, lambda: tip.count() > 0 and tip.first.is_visible(), 10)


@pytest.mark.parametrize("size", VIEWPORTS, ids=lambda s: f"{s[0]}x{s[1]}")
def test_every_spectrum_coordinate_in_a_legend_outside_the_data(chromium, app_url, size):
    with open_page(chromium, app_url + "?spectrum_coordinates=physical", "spectrum_legend", size) as (page, errors):
        js = """() => {
          const model = (""" + JS_MODEL + """)("spectrum_amplitude");
          const view = Bokeh.index.find_one(model);
          const rows = (""" + JS_MODEL + """)("spectrum_rows").data;
          const legends = [...model.below, ...model.above, ...model.left, ...model.right, ...model.center]
                            .filter(m => m.type === "Legend" && m.visible);
          const lv = legends.length ? Bokeh.index.find_one(legends[0]) : null;
          const f = view.frame.bbox, c = view.bbox;
          const bb = lv?.bbox;
          const items = lv == null ? 0 : lv.entries.length;  // the entries the legend draws
          return {coordinates: [...new Set(Array.from(rows.coordinate))].length, items,
                  frame: [f.left, f.top, f.right, f.bottom], canvas: [0, 0, c.width, c.height],
                  legend: bb ? [bb.left, bb.top, bb.right, bb.bottom] : null};
        }"""
        found = wait_until(page, lambda: (lambda r: r if r and r["coordinates"] >= 6 else None)(page.evaluate(js)), 60)
        print(f"\n{size[0]}: {found}")
        assert found["legend"] is not None
        assert found["items"] == found["coordinates"]
        lx0, ly0, lx1, ly1 = found["legend"]
        fx0, fy0, fx1, fy1 = found["frame"]
        assert lx1 <= fx0 or lx0 >= fx1 or ly1 <= fy0 or ly0 >= fy1, "the legend covers the plot area"
        assert lx0 >= 0 and ly0 >= 0 and lx1 <= found["canvas"][2] + 1 and ly1 <= found["canvas"][3] + 1, "legend cut"


@pytest.mark.parametrize("size", VIEWPORTS, ids=lambda s: f"{s[0]}x{s[1]}")
def test_controls_found_by_their_labels(chromium, app_url, size):
    with open_page(chromium, app_url, "controls", size) as (page, errors):
        gravity = page.get_by_label("Gravity", exact=True)
        assert gravity.count() == 1
        assert gravity.evaluate("el => el.type") == "checkbox" and not gravity.is_checked()
        gravity.check()
        wait_until(page, lambda: "gravity=true" in page.url, 30)
        shear = page.get_by_label("Wind shear exponent")
        assert shear.count() == 1 and shear.get_attribute("role") == "slider"
        assert page.get_by_label("Model", exact=True).evaluate("el => el.tagName") == "SELECT"
        assert page.get_by_label("Selected mode").evaluate("el => el.tagName") == "SELECT"
        assert page.get_by_label("Sweep points").evaluate("el => el.tagName") == "INPUT"
        # a slider moved from the keyboard shows its value in its title, no bubble over the controls
        wind = page.get_by_label("Wind speed (m/s)")
        wind.focus()
        wind.press("ArrowRight")
        wait_until(page, lambda: "wind_speed=11.5" in page.url, 30)
        bubbles = page.locator(".noUi-tooltip")
        assert all(not b.is_visible() for b in bubbles.all())


def test_hand_set_operating_point_is_noted_on_the_campbell(chromium, app_url):
    with open_page(chromium, app_url, "schedule_note", VIEWPORTS[0]) as (page, errors):
        wait_for_sweep(page)
        js_note = "() => { const m = (" + JS_MODEL + ")('campbell_note'); return m && m.visible ? m.text : ''; }"
        assert page.evaluate(js_note) == ""
        page.get_by_label("Rotor speed from the schedule").uncheck()
        note = wait_until(page, lambda: page.evaluate(js_note), 30)
        assert "operating schedule" in note and "rotor speed" in note and "set by hand" in note
        page.get_by_label("Rotor speed from the schedule").check()
        wait_until(page, lambda: page.evaluate(js_note) == "", 30)


def test_upload_axis_title_and_a_rejected_upload(chromium, app_url, tmp_path):
    with open_page(chromium, app_url + "?model=flapwise&rotor_speed_rpm=12", "upload_box", VIEWPORTS[0]) as (page, _):
        files = sorted(str(p) for p in LIN_DIR.glob("*.lin"))
        page.locator("input[type=file][accept='.lin']").set_input_files(files)
        js_title = "() => (" + JS_MODEL + ")('campbell_figure').below[0].axis_label"
        wait_until(page, lambda: "uploaded operating points" in page.evaluate(js_title), 120)
        assert "schedule" not in page.evaluate(js_title)
        analysed = page.get_by_text("Analysed:")
        wait_until(page, lambda: analysed.count() > 0 and analysed.first.is_visible(), 30)
        before = analysed.first.inner_text()
        bad = tmp_path / "broken.1.lin"
        bad.write_text("not a linearisation file\n")
        page.locator("input[type=file][accept='.lin']").set_input_files([str(bad)])
        wait_until(page, lambda: page.get_by_text("broken.1.lin").count() > 0, 30)
        assert page.get_by_text("still shows the files uploaded before").is_visible()
        # the file box no longer holds the rejected file; the note still names the analysed ones
        lin_input = page.locator("input[type=file][accept='.lin']")
        wait_until(page, lambda: lin_input.evaluate("el => el.files.length") == 0, 10)
        assert analysed.first.inner_text() == before


JS_OPEN_TOOLTIPS = """() => { const out = [];
  for (const d of Bokeh.documents) for (const m of d.all_models) if (m.type === "Tooltip" && m.visible) out.push(m.id);
  return out; }"""


def test_tooltips_close_and_sliders_have_no_bubbles(chromium, app_url):
    with open_page(chromium, app_url, "tooltips", VIEWPORTS[0]) as (page, errors):
        away = (900, 600)
        for icon in (page.locator(".bk-description").first, page.locator(".bk-panel-models-widgets-TooltipIcon").first):
            icon.hover()
            wait_until(page, lambda: len(page.evaluate(JS_OPEN_TOOLTIPS)) == 1, 10)
            page.mouse.move(*away)
            wait_until(page, lambda: page.evaluate(JS_OPEN_TOOLTIPS) == [], 10)
        # a tooltip pinned by a click stays while the mouse moves on; Escape closes it
        page.locator(".bk-description").first.click()
        page.mouse.move(*away)
        page.wait_for_timeout(300)
        assert len(page.evaluate(JS_OPEN_TOOLTIPS)) == 1
        page.keyboard.press("Escape")
        wait_until(page, lambda: page.evaluate(JS_OPEN_TOOLTIPS) == [], 10)
        # sliders moved from the keyboard or the mouse: no value bubble (the title shows the value)
        wind = page.get_by_label("Wind speed (m/s)")
        wind.focus()
        wind.press("ArrowLeft")
        wind.hover()
        page.mouse.down()
        page.mouse.move(*away)
        assert page.locator(".noUi-tooltip").count() == 0
        page.mouse.up()
