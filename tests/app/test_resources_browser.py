"""Pages opened together load every stylesheet from the server, never from Panel's CDN.

Without internet a CDN stylesheet never loads, and Panel's Tabulator view then waits for it in a
loop that never sleeps: four pages opened together kept both cores of a 2-core machine busy while
idle (app.session.serve_stylesheets_locally)."""
import pytest

pytestmark = pytest.mark.browser

TABLE_SHEETS = """() => {
  const out = [];
  for (const v of Bokeh.index.all_views()) {
    if (v._initialized_stylesheets == null || v._flush_resize_when_root_ready == null) continue;
    for (const [sheet, loaded] of v._initialized_stylesheets.entries()) out.push([String(sheet), loaded]);
  }
  return out;
}"""


def test_pages_opened_together_take_their_table_stylesheets_from_the_server(chromium, app_url):
    contexts = [chromium.new_context(viewport={"width": 1400, "height": 1000}) for _ in range(4)]
    try:
        pages = [c.new_page() for c in contexts]
        for page in pages:
            page.goto("about:blank")
        for page in pages:  # four navigations at once: each session is created while the others' pages are written
            page.evaluate("url => { window.location.href = url; }", app_url)
        for page in pages:
            page.locator(".tabulator-cell[tabulator-field='frequency (Hz)']").first.wait_for(timeout=120000)
        for page in pages:
            page.wait_for_function(TABLE_SHEETS.replace("return out;", "return out.length && out.every(s => s[1]);"),
                                   timeout=30000)
            sheets = page.evaluate(TABLE_SHEETS)
            assert sheets and not [s for s, _ in sheets if "cdn.holoviz.org" in s]
    finally:
        for c in contexts:
            c.close()
