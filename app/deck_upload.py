"""A turbine from an uploaded zipped OpenFAST deck, for one session (no panel).

The user uploads a ``.zip`` holding a deck (main ``.fst``, ElastoDyn with its blade and tower
files, AeroDyn 15 with its blade and polar files, InflowWind, optionally an operating schedule
``.csv``). :func:`parse_deck_upload` reads it in memory (:func:`engine.models.turbine.catalog.load_deck_zip`:
the archive limits of :mod:`engine.io.deck_zip`; nothing is written to disk) and returns a
:class:`DeckUpload`; :func:`deck_model` makes the dashboard model of it: the turbine model with the
deck fixed (``turbine="zip:<digest>"``), its own slider ranges (ice mass up to about its blade
mass, rotor speed up to about 2.5 times rated), its sweep axes (the schedule's wind speeds, its
rotor-speed range) and, without a schedule, a rotor speed and pitch to start from.

The upload belongs to its session (``AppState.deck``): another session can only reach it by
uploading the same bytes. The engine model of the deck carries the archive when it is pickled, so
the computations run in the worker processes like every other (a worker unpacks each archive once).
"""
from __future__ import annotations

import math
from dataclasses import dataclass

from engine.core.validation import InputError
from engine.io.deck_zip import MAX_ZIP_BYTES
from engine.models.parameters import SweepAxis
from engine.models.turbine.catalog import TurbineDeck, load_deck_zip
from engine.models.turbine.model import AERO_LAG_LABEL, TurbineModel

from .models import DECK, TURBINE_GEOMETRY, TURBINE_PARTS, AppModel
from .text import plain

__all__ = ["DeckUpload", "parse_deck_upload", "deck_model", "MAX_DECK_UPLOAD_BYTES", "DECK"]

#: largest zipped deck accepted from the page, bytes (the engine's archive limit, 10 MiB)
MAX_DECK_UPLOAD_BYTES = MAX_ZIP_BYTES


@dataclass(frozen=True, eq=False)
class DeckUpload:
    """A deck uploaded by one session.

    Attributes
    ----------
    filename : str
        The uploaded file's name.
    deck : TurbineDeck
        The turbine (``deck.name`` is its archive key ``zip:<hex>``).
    """

    filename: str
    deck: TurbineDeck

    @property
    def key(self) -> str:
        return self.deck.name

    def summary(self) -> str:
        """One paragraph: what was read (for the page, as text)."""
        d = self.deck.definition
        sched = self.deck.schedule
        ops = (f"operating schedule {sched.wind_speed[0]:g}-{sched.wind_speed[-1]:g} m/s" if sched is not None
               else "no operating schedule (set rpm and pitch)")
        main = self.deck.title.partition(": ")[2] or self.deck.title  # the same bytes may come under another name
        return (f"{self.filename}: {main}: tip radius {d.tip_radius:g} m, hub height {d.hub_height:.1f} m, blade mass "
                f"{d.blade_mass / 1000:.1f} t, rated {self.deck.rated_rpm:.2f} rpm, {ops}.")


def parse_deck_upload(filename, data) -> DeckUpload:
    """Read an uploaded zipped deck (``filename``, bytes). Raises InputError naming the archive
    member, line and field for a bad deck, or the limit that was exceeded."""
    name = str(filename or "deck.zip")
    if data is None or len(data) == 0:
        raise InputError(f"{name}: the file is empty")
    if not name.lower().endswith(".zip"):
        raise InputError(f"{name}: not a .zip file; zip the deck's folder (main .fst file, ElastoDyn, AeroDyn, "
                         f"airfoil and InflowWind files, optionally a schedule .csv)")
    if len(data) > MAX_DECK_UPLOAD_BYTES:
        raise InputError(f"{name} is {len(data) / 2 ** 20:.1f} MB, larger than the limit of "
                         f"{MAX_DECK_UPLOAD_BYTES // 2 ** 20} MB for a zipped deck")
    return DeckUpload(filename=name, deck=load_deck_zip(bytes(data), name))


def _axes(deck: TurbineDeck) -> tuple:
    rotor = SweepAxis("rotor_speed", "rpm", tuple(deck.rotor_speed_sweep), "rotor speed")
    winds = deck.wind_speed_range
    if winds is None:
        return (rotor,)
    lo, hi = winds
    return (SweepAxis("wind_speed", "m/s", (float(lo), float(hi), 11), "wind speed"), rotor)


def deck_model(upload: DeckUpload) -> AppModel:
    """The dashboard model of an uploaded deck (see the module docstring)."""
    deck = upload.deck
    presets = {"gravity": False, "tilt": False}
    if deck.schedule is None:
        presets.update(rpm=round(min(deck.rated_rpm, deck.max_rotor_speed_rpm), 2), pitch=0.0)
        if not math.isfinite(presets["rpm"]) or presets["rpm"] <= 0:
            presets["rpm"] = 1.0
    else:
        lo, hi = deck.wind_speed_range
        presets["wind_speed"] = float(min(max(8.0, lo), hi))
    if not deck.has_aerodynamics:
        presets["aero"] = False
    # the description is Markdown: what comes from the file (names, notes) is shown as text
    notes = "".join(f"\n- {plain(n)}" for n in deck.notes)
    return AppModel(DECK, TurbineModel, fixed={"turbine": deck.name}, presets=presets, default_method="coleman",
                    title=f"Your turbine: {upload.filename}", deck=True,
                    description=f"Uploaded deck {plain(upload.summary())} " + TURBINE_PARTS
                                + (f"\n\nLeft out of the deck:{notes}" if notes else ""),
                    sweep_axes=_axes(deck), hidden_labels=(AERO_LAG_LABEL,), geometry=TURBINE_GEOMETRY)
