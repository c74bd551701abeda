"""app/text.py: user and file text rendered by the page's Markdown panes as the same text."""
import html
import re

import pytest
from markdown_it import MarkdownIt

from app.text import plain

MD = MarkdownIt("commonmark", {"html": True})  # raw HTML allowed, as in a Markdown pane


def shown(source: str) -> str:
    """The text a browser shows for the rendered Markdown (tags removed, references decoded)."""
    rendered = MD.render(source)
    return rendered, html.unescape(re.sub(r"<[^>]+>", "", rendered)).strip()


@pytest.mark.parametrize("text", [
    '<img src=x onerror="window.__xss=1">.1.lin',
    "<script>alert(1)</script>",
    "**bold** _it_ [link](javascript:alert(1)) ![i](x.png) # heading",
    "a & b 'q' `code` 1.5e+3 - item | col | ~~s~~ \\ <b>",
    "1. not a list",
    "> not a quote",
])
def test_markup_is_shown_as_text(text):
    rendered, visible = shown(plain(text))
    assert visible == text
    assert "<img" not in rendered and "<script" not in rendered and "<a " not in rendered
    assert "<strong>" not in rendered and "<h1>" not in rendered and "<ol>" not in rendered


def test_line_breaks_are_kept():
    rendered, visible = shown(plain("first <b>\nsecond"))
    assert visible.splitlines() == ["first <b>", "second"] and "<br />" in rendered
