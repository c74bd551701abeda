"""Text from users and files shown on the page as text, never as markup.

File names, file contents quoted in error messages, and every message built from them reach
Markdown panes (alerts, details). :func:`plain` turns such a string into Markdown source that
renders it literally: the HTML special characters become character references (so ``<img
onerror=...>`` is shown, not run) and Markdown punctuation is backslash-escaped (so ``**`` or
``[x](javascript:...)`` is shown, not formatted). App-owned Markdown is written around it.
"""
from __future__ import annotations

import re

__all__ = ["plain", "with_unit"]

_HTML = {"&": "&amp;", "<": "&lt;", ">": "&gt;", '"': "&quot;", "'": "&#39;"}
# every ASCII punctuation character may be backslash-escaped in CommonMark
_SPECIAL = re.compile(r"[&<>\"'\\`*_{}\[\]()#+\-.!|~=^$:]")


def _escape(match: re.Match) -> str:
    c = match.group(0)
    return _HTML.get(c) or "\\" + c


def plain(text) -> str:
    """Markdown source that shows ``text`` (any object, as ``str``) literally; line breaks are kept
    as Markdown hard line breaks."""
    lines = str(text).splitlines() or [""]
    return "  \n".join(_SPECIAL.sub(_escape, line) for line in lines)


def with_unit(text: str, unit) -> str:
    """``text (unit)``; just ``text`` for a dimensionless quantity (unit ``-``, ``1`` or none), so
    no "(-)" reaches the page."""
    u = str(unit or "").strip()
    return f"{text} ({u})" if u and u not in ("-", "1") else text
