"""The page's messages reach the browser in the order the server made them (app.page_order.in_order),
in real Chromium: the server records every document patch it writes (tests/app/message_order_setup.py)
while a lesson that switches the model and the tab is loaded into the page and .lin files are
uploaded. Before the page's refreshes shared one path, Panel's queued messages were written after
newer Bokeh ones (a lesson's load: 31 of 115 messages), and a queued message that introduces a
tab's models could leave the previous model's mode table on the page."""
from pathlib import Path

import pytest

from browser_helpers import open_page, visible_table_modes, wait_until
from conftest import served_app

pytestmark = pytest.mark.browser

LIN_DIR = Path(__file__).resolve().parents[2] / "engine" / "data" / "openfast-lin" / "ws00_ws03"


def _out_of_order(path: Path) -> list:
    """Messages written after a message made later: (number, the later ones written before it)."""
    written = [int(x) for x in path.read_text().split()]
    out, highest = [], -1
    for n in written:
        if n < highest:
            out.append((n, highest))
        highest = max(highest, n)
    return out


def test_lesson_load_and_upload_messages_arrive_in_order(chromium, tmp_path):
    log = tmp_path / "messages.txt"
    log.touch()
    with served_app(setup="tests/app/message_order_setup.py", log_name="server-message-order",
                    env={"ROTORMODES_MESSAGE_LOG": str(log)}) as url:
        ready = lambda p: p.get_by_role("button", name="Load this lesson into the page").first.is_visible()  # noqa: E731
        with open_page(chromium, url + "?view=lessons", "message_order", ready=ready) as (page, errors):
            page.get_by_role("button", name="Load this lesson into the page").first.click()
            wait_until(page, lambda: "1st BW flap" in visible_table_modes(page), 90)   # the first lesson: flapwise
            files = [str(LIN_DIR / f"ws03.0.{k}.lin") for k in (1, 13, 34)]
            page.locator("input[type=file][accept='.lin']").set_input_files(files)
            wait_until(page, lambda: "1st tower SS" in visible_table_modes(page), 60)
    n = len(log.read_text().split())
    assert n > 50, n   # the record works: the load and the upload sent many messages
    assert _out_of_order(log) == [], f"{len(_out_of_order(log))} of {n} messages written after newer ones"
