"""File inputs that refuse oversized files in the browser, before anything is sent.

Panel's :class:`~panel.widgets.FileInput` (1.9) has no size limit of its own: the browser reads
the chosen files and sends them base64-encoded in one websocket message, and a message above
Bokeh's limit (``--websocket-max-message-size``, 20 MiB by default) drops the connection without
a word, losing the session. :func:`guard_upload` gives a file input its limits (number of files,
bytes per file, bytes in all) as CSS classes of its Bokeh model, and :func:`install_upload_guard`
adds to the page one small script (a ``CustomJS`` run once when the document is ready) that wraps
the file input's ``load_files``: a choice above a limit is not read, the input is cleared and a
message next to it (plain text) names the file, its size and the limit. Nothing is sent, the
session goes on. No extension is loaded and nothing runs on other changes of the page.

:data:`MAX_SENDABLE_BYTES` is the largest total a page can send at all: base64 makes 4 bytes of
3, so 14 MiB of files make a message of about 18.7 MiB, below the 20 MiB limit.
"""
from __future__ import annotations

import weakref

import panel as pn
from bokeh.models import CustomJS

__all__ = ["guard_upload", "install_upload_guard", "MAX_SENDABLE_BYTES", "WEBSOCKET_MESSAGE_BYTES", "GUARD_CLASS"]

#: Bokeh's default websocket message limit, bytes
WEBSOCKET_MESSAGE_BYTES = 20 * 2 ** 20
#: largest total of files one upload can send through it (base64: 4 bytes per 3), bytes
MAX_SENDABLE_BYTES = 14 * 2 ** 20
#: CSS class of the refusal message (tests find it)
GUARD_CLASS = "upload-refused"

_GUARD_JS = """
const FileInput = (Bokeh.Widgets != null && Bokeh.Widgets.FileInput) || null
const proto = FileInput != null ? FileInput.prototype.default_view.prototype : null
if (proto == null || proto.__size_guard === true)
  return
const original = proto.load_files
const mib = (n) => (n / 1048576).toFixed(n < 10485760 ? 1 : 0) + " MB"
const limits_of = (model) => {
  const out = {}
  for (const c of model.css_classes ?? []) {
    const m = /^upload-max-(file|total|count)-(\\d+)$/.exec(c)
    if (m != null)
      out[m[1]] = Number(m[2])
  }
  return out
}
const say = (view, text) => {
  const root = view.shadow_el ?? view.el
  let el = root.querySelector("." + GUARD)
  if (text === "") {
    if (el != null)
      el.remove()
    return
  }
  if (el == null) {
    el = document.createElement("div")
    el.className = GUARD
    el.setAttribute("role", "alert")
    el.style.cssText = "color: #a4000f; font-size: 0.85em; line-height: 1.3; margin-top: 4px; white-space: normal"
    root.appendChild(el)
  }
  el.textContent = text  // text, never markup: a file name is data
}
proto.load_files = async function (files) {
  const lim = limits_of(this.model)
  const list = Array.from(files)
  const total = list.reduce((s, f) => s + f.size, 0)
  const big = list.find((f) => lim.file != null && f.size > lim.file)
  let problem = ""
  if (lim.count != null && list.length > lim.count)
    problem = `${list.length} files chosen: at most ${lim.count} per upload. Nothing was sent.`
  else if (big != null)
    problem = `${big.name} is ${mib(big.size)} (${big.size} bytes): larger than the limit of ${mib(lim.file)} ` +
              `(${lim.file} bytes) per file. It was not sent; the analysis is unchanged.`
  else if (lim.total != null && total > lim.total)
    problem = `The ${list.length} files total ${mib(total)}: more than the limit of ${mib(lim.total)} ` +
              `(${lim.total} bytes) per upload. Nothing was sent; the analysis is unchanged.`
  say(this, problem)
  if (problem !== "") {
    this.input_el.value = ""
    return
  }
  return original.call(this, files)
}
proto.__size_guard = true
"""

_INSTALLED: "weakref.WeakSet" = weakref.WeakSet()


def guard_upload(widget: pn.widgets.FileInput, max_file_bytes: int, max_total_bytes: int | None = None,
                 max_files: int | None = None) -> pn.widgets.FileInput:
    """Give ``widget`` its limits (bytes per file, bytes in all, number of files; the total at most
    :data:`MAX_SENDABLE_BYTES`) and install the page's guard (:func:`install_upload_guard`).
    Returns the widget."""
    total = min(int(max_total_bytes or MAX_SENDABLE_BYTES), MAX_SENDABLE_BYTES)
    classes = [c for c in widget.css_classes if not c.startswith("upload-max-")]
    classes += [f"upload-max-file-{int(max_file_bytes)}", f"upload-max-total-{total}"]
    if max_files is not None:
        classes.append(f"upload-max-count-{int(max_files)}")
    widget.css_classes = classes
    install_upload_guard()
    return widget


def install_upload_guard(doc=None) -> bool:
    """Add the guard script to the session's document (once per document; nothing outside a
    session). Returns whether it was added now."""
    doc = doc if doc is not None else pn.state.curdoc
    if doc is None or doc in _INSTALLED:
        return False
    doc.js_on_event("document_ready", CustomJS(args={"GUARD": GUARD_CLASS}, code=_GUARD_JS))
    _INSTALLED.add(doc)
    return True
