"""The page's box for a zipped OpenFAST deck: a file input (refusing files above the limit in the
browser, :mod:`app.upload_guard`), the error of a refused deck and a summary of the loaded one."""
from __future__ import annotations

import panel as pn

from engine.io.deck_zip import MAX_MEMBER_BYTES, MAX_MEMBERS

from .deck_upload import MAX_DECK_UPLOAD_BYTES
from .text import plain
from .upload_guard import guard_upload

__all__ = ["DeckUploadBox"]


class DeckUploadBox:
    """Upload of a zipped deck for one session's :class:`app.state.AppState` (``state.set_deck``).
    ``layout`` is what the page shows."""

    def __init__(self, state):
        self.state = state
        limit = MAX_DECK_UPLOAD_BYTES // 2 ** 20
        self.file_input = guard_upload(
            pn.widgets.FileInput(accept=".zip", multiple=False, name="Upload a zipped deck (.zip)",
                                 sizing_mode="stretch_width",
                                 description="Your turbine's OpenFAST deck zipped into one file: the main .fst file, "
                                             "ElastoDyn with its blade and tower files, AeroDyn 15 with its blade and "
                                             "airfoil polar files, InflowWind, optionally an operating schedule .csv "
                                             "(wind_speed_m_s,rotor_speed_rpm,pitch_deg). Read in memory for this "
                                             f"session; at most {limit} MB zipped, {MAX_MEMBERS} files, "
                                             f"{MAX_MEMBER_BYTES // 2 ** 20} MB per file."),
            MAX_DECK_UPLOAD_BYTES, max_files=1)
        self.file_input.param.watch(self._on_upload, "value")
        self.alert = pn.pane.Alert("", alert_type="danger", visible=False, name="deck_error")
        self.summary = pn.pane.Markdown("", name="deck_summary", styles={"font-size": "0.85em"},
                                        sizing_mode="stretch_width")
        state.param.watch(self._refresh, ["deck", "deck_error"])
        self.layout = pn.Column("### Your turbine (zipped OpenFAST deck)", self.file_input, self.alert, self.summary,
                                sizing_mode="stretch_width", name="deck_upload")
        self._refresh()

    def _on_upload(self, event):
        if event.new:
            if not self.state.set_deck(self.file_input.filename, event.new):
                self.file_input.clear()  # the box shows no rejected file; the summary names the loaded deck
            else:
                self.file_input.value = None  # the bytes are not kept (the deck holds what it read)

    def _refresh(self, *events):
        s = self.state
        self.alert.object = plain(s.deck_error)
        self.alert.visible = bool(s.deck_error)
        self.summary.object = ("Loaded: " + plain(s.deck.summary())) if s.deck is not None else ""
