"""Turbines of the aeroelastic model: the built-in reference turbines by name, any OpenFAST deck by
path, each with what the model and the interfaces need to know about it.

::

    deck = turbine_deck("iea15mw")                      # built in
    deck = turbine_deck("path/to/Main.fst", "ops.csv")  # any deck, optional operating schedule
    deck.definition.tip_radius, deck.schedule.at(12.0).rpm, deck.notes

Built in (``engine/data``, with their provenance notes and licences):

- ``nrel5mw``: the NREL 5-MW onshore turbine (ElastoDyn, AeroDyn 15 and InflowWind files, no main
  file), with its operating schedule;
- ``iea15mw``: the IEA Wind 15-MW monopile deck (main file ``IEA-15-240-RWT-Monopile.fst``; the
  tower clamped at its base height 15 m, HydroDyn/SubDyn/ServoDyn not modelled), with its schedule.

A deck given by path is read from its main ``.fst`` file (:func:`engine.io.fst_deck.read_fst`),
following its relative paths. Without a schedule CSV (columns ``wind_speed_m_s,
rotor_speed_rpm, pitch_deg``) the model needs rpm and pitch set by hand.

A zipped deck (``path/to/deck.zip``, or its bytes: :func:`load_deck_zip`, e.g. an upload) is read
in memory (:func:`engine.io.deck_zip.read_deck_zip`: the archive's one ``.fst`` file, and its one
``.csv`` file as the schedule if it has one). Loaded from bytes, the turbine is named by the
archive's key ``zip:<16 hex digits of its SHA-256>``: ``turbine_deck("zip:...")`` finds it while
the process holds the archive (a model of it carries the archive when pickled, so a worker process
gets it with the job).

Everything that differs between turbines and that an interface shows (slider ranges, default
sweeps, the animation's proportions) is a property of :class:`TurbineDeck`. Decks are loaded once
per process and kept (:func:`turbine_deck` is cached; a path deck is reloaded when its main file
changes), so worker processes read the files once.
"""
from __future__ import annotations

import functools
import math
from dataclasses import dataclass
from pathlib import Path
from typing import Optional

from engine.core.units import rad_s_to_rpm
from engine.core.validation import InputError, require
from engine.io import PACKAGE_DATA
from engine.io.archive_path import archive_by_key, is_archive_key
from engine.io.deck_zip import ZipDeck, archive_deck, read_deck_zip, read_deck_zip_file
from engine.io.fst_deck import read_fst
from engine.models.turbine.aero.inputs import load_aerodyn
from engine.models.turbine.aero.rotor import load_aero_rotor
from engine.models.turbine.definition import TurbineDefinition, load_turbine
from engine.models.turbine.schedule import OperatingSchedule, load_operating_schedule

__all__ = ["TurbineDeck", "BUILT_IN_TURBINES", "DEFAULT_TURBINE", "turbine_deck", "load_deck_zip",
           "MAX_PATH_LENGTH"]

DEFAULT_TURBINE = "nrel5mw"
MAX_PATH_LENGTH = 4096


@dataclass(frozen=True)
class _BuiltIn:
    title: str
    elastodyn: Optional[Path] = None
    aerodyn: Optional[Path] = None
    inflow: Optional[Path] = None
    fst: Optional[Path] = None
    schedule: Optional[Path] = None
    rotor_speed_sweep: tuple = ()  # (start, stop, count) in rpm; () = derived from the schedule
    notes: tuple = ()


_NREL = PACKAGE_DATA / "nrel5mw"
_IEA = PACKAGE_DATA / "iea15mw"

#: name -> files of the turbines shipped with the engine
BUILT_IN_TURBINES = {
    "nrel5mw": _BuiltIn("NREL 5-MW", elastodyn=_NREL / "ElastoDyn.dat", aerodyn=_NREL / "AeroDyn.dat",
                        inflow=_NREL / "InflowWind.dat", schedule=_NREL / "operating_points.csv",
                        rotor_speed_sweep=(4.0, 14.0, 11)),
    "iea15mw": _BuiltIn("IEA Wind 15-MW", fst=_IEA / "IEA-15-240-RWT-Monopile" / "IEA-15-240-RWT-Monopile.fst",
                        schedule=_IEA / "operating_points.csv", rotor_speed_sweep=(2.0, 9.0, 8),
                        notes=("the schedule's pitch is from a model with blade torsion (HAWCStab2); without "
                               "torsion the aerodynamic power above rated exceeds 15 MW at the scheduled pitch",)),
}


@dataclass(frozen=True, eq=False)
class TurbineDeck:
    """One turbine: its structural definition, its aerodynamic files, its operating schedule.

    Attributes
    ----------
    name : str
        Built-in name (``nrel5mw``) or the main file's path as given.
    title : str
        Display name (``IEA Wind 15-MW``; a path deck: its main file's name).
    definition : TurbineDefinition
    aerodyn_file, inflow_file : Path or None
        AeroDyn 15 main file (None: the deck has no aerodynamics) and InflowWind file (None: shear
        about the hub height).
    schedule : OperatingSchedule or None
        Steady operating schedule; None: rpm and pitch must be set.
    notes : tuple of str
        What the model leaves out of the deck (shown by the interfaces).
    archive : DeckArchive or None
        The zip archive the deck was read from (None: files of the machine).
    """

    name: str
    title: str
    definition: TurbineDefinition
    aerodyn_file: Optional[Path]
    inflow_file: Optional[Path]
    schedule: Optional[OperatingSchedule]
    notes: tuple = ()
    rotor_speed_sweep_default: tuple = ()
    archive: Optional[object] = None

    @property
    def has_aerodynamics(self) -> bool:
        return self.aerodyn_file is not None

    @property
    def rated_rpm(self) -> float:
        """Largest rotor speed of the schedule (else ElastoDyn's ``RotSpeed``), rpm."""
        if self.schedule is not None:
            return float(max(self.schedule.rpm))
        return rad_s_to_rpm(self.definition.rated_rotor_speed)

    @property
    def max_ice_mass(self) -> float:
        """Largest ice mass on blade 1 the model accepts: about the blade's mass (rounded up to
        the next 5 t: 20 t for the NREL 5-MW's 17.7 t blade, 70 t for the IEA 15-MW's 68.5 t), kg."""
        return 5000.0 * math.ceil(self.definition.blade_mass / 5000.0)

    @property
    def max_rotor_speed_rpm(self) -> float:
        """Upper end of a rotor-speed slider: about 2.5 times the rated speed in steps of 5 rpm,
        at most 30 rpm (30 for the NREL 5-MW, 20 for the IEA 15-MW)."""
        return float(min(30.0, 5.0 * math.ceil(2.5 * self.rated_rpm / 5.0)))

    @property
    def rotor_speed_sweep(self) -> tuple:
        """Default Campbell sweep over the rotor speed, (start, stop, count) in rpm."""
        if self.rotor_speed_sweep_default:
            return self.rotor_speed_sweep_default
        hi = max(1.0, math.ceil(1.2 * self.rated_rpm))
        return (round(hi / 4, 1), float(hi), 11)

    @property
    def wind_speed_range(self) -> Optional[tuple]:
        """(first, last) wind speed of the schedule, m/s, or None."""
        if self.schedule is None:
            return None
        return float(self.schedule.wind_speed[0]), float(self.schedule.wind_speed[-1])

    @property
    def geometry(self) -> dict:
        """Proportions for drawing the turbine (an animation with tower height 1): rotor radius,
        hub height above the tower base, overhang (upwind positive), tower-top to shaft height,
        all divided by the flexible tower length."""
        t = self.definition
        h = t.tower_length
        return {"rotor_radius": t.tip_radius / h, "hub_height": float(t.hub_height - t.tower_base_height) / h,
                "overhang": -t.overhang / h, "shaft_height": t.twr2shft / h}

    def require_schedule(self) -> OperatingSchedule:
        """The schedule, or InputError saying that rpm and pitch must be set."""
        if self.schedule is None:
            raise InputError(f"turbine {self.name!r} has no operating schedule: set the rotor speed and "
                             f"the pitch (rpm and pitch; --rpm RPM --pitch DEG), or give a schedule CSV "
                             f"(schedule; --schedule FILE) with columns wind_speed_m_s,rotor_speed_rpm,pitch_deg")
        return self.schedule


def _aero_notes(aerodyn: Optional[Path]) -> tuple:
    """Notes on what the model does not take from the AeroDyn file (read now: errors early)."""
    if aerodyn is None:
        return ()
    settings = load_aerodyn(aerodyn)
    if settings.table_mode != 1:
        return (f"AFTabMod = {settings.table_mode} (interpolation between airfoil tables) is not modelled: "
                f"the first table of each airfoil file is used",)
    return ()


def _built_in(name: str, schedule: Optional[str]) -> TurbineDeck:
    spec = BUILT_IN_TURBINES[name]
    notes = ()
    if spec.fst is not None:
        fst = read_fst(spec.fst)
        elastodyn, aerodyn, inflow, notes = fst.elastodyn, fst.aerodyn, fst.inflow, fst.notes
    else:
        elastodyn, aerodyn, inflow = spec.elastodyn, spec.aerodyn, spec.inflow
    definition = load_turbine(elastodyn)
    sched = load_operating_schedule(schedule if schedule else spec.schedule)
    return TurbineDeck(name=name, title=spec.title, definition=definition, aerodyn_file=aerodyn,
                       inflow_file=inflow, schedule=sched,
                       notes=tuple(notes) + definition.notes + _aero_notes(aerodyn)
                       + (spec.notes if not schedule else ()),
                       rotor_speed_sweep_default=spec.rotor_speed_sweep)


def _from_path(path: Path, schedule: Optional[str]) -> TurbineDeck:
    fst = read_fst(path)
    definition = load_turbine(fst.elastodyn)
    sched = load_operating_schedule(schedule) if schedule else None
    return TurbineDeck(name=str(path), title=path.name, definition=definition, aerodyn_file=fst.aerodyn,
                       inflow_file=fst.inflow, schedule=sched,
                       notes=fst.notes + definition.notes + _aero_notes(fst.aerodyn))


def _from_zip(zd: ZipDeck, name: str, schedule: Optional[str]) -> TurbineDeck:
    """A zipped deck: its definition, its schedule (``schedule``, else the archive's CSV, else
    none), and its aerodynamic files read once now so that a bad airfoil file is reported when
    the deck is loaded, not at the first operating point. Then the archive keeps only the files
    the deck read."""
    fst = zd.fst
    definition = load_turbine(fst.elastodyn)
    source = schedule or zd.schedule
    sched = load_operating_schedule(source) if source else None
    notes = fst.notes + definition.notes + _aero_notes(fst.aerodyn)
    if sched is None:
        notes += ("the archive holds no operating schedule (.csv): set the rotor speed and the pitch",)
    if fst.aerodyn is not None:
        load_aero_rotor(fst.aerodyn, fst.inflow, turbine=definition)
    zd.archive.keep_read_only()
    return TurbineDeck(name=name, title=f"{Path(zd.archive.name).name}: {fst.path.name}", definition=definition,
                       aerodyn_file=fst.aerodyn, inflow_file=fst.inflow, schedule=sched, notes=notes,
                       archive=zd.archive)


@functools.lru_cache(maxsize=8)
def _cached(name: str, schedule: Optional[str], stamp: tuple) -> TurbineDeck:
    if name in BUILT_IN_TURBINES:
        return _built_in(name, schedule)
    if is_archive_key(name):
        archive = archive_by_key(name)
        if archive is None:
            raise InputError(f"turbine {name!r}: this zipped deck is no longer loaded; load (upload) it again")
        return _from_zip(archive_deck(archive), name, schedule)
    if Path(name).suffix.lower() == ".zip":
        return _from_zip(read_deck_zip_file(name), name, schedule)
    return _from_path(Path(name), schedule)


def load_deck_zip(data: bytes, name: str = "deck.zip") -> TurbineDeck:
    """The turbine of a zipped OpenFAST deck given as bytes (an upload), read in memory
    (:func:`engine.io.deck_zip.read_deck_zip`: limits, member names), named by its archive's key
    ``zip:<hex>`` (:func:`turbine_deck` of that name returns it while the process holds it).

    Raises
    ------
    InputError
        A limit exceeded, not a deck, a missing or malformed file (naming the member, line and
        field).
    """
    zd = read_deck_zip(data, name)
    return turbine_deck(zd.archive.key)


def _stamp(path: Optional[str]) -> tuple:
    """(size, modification time) of a file, so an edited deck is read again; () if absent."""
    if not path:
        return ()
    try:
        st = Path(path).stat()
    except OSError:
        return ()
    return (st.st_size, st.st_mtime_ns)


def turbine_deck(turbine: str = DEFAULT_TURBINE, schedule: Optional[str] = None) -> TurbineDeck:
    """The turbine ``turbine``: a built-in name (:data:`BUILT_IN_TURBINES`), the path of an
    OpenFAST main file (``.fst``) or of a zipped deck (``.zip``), or the key of a zipped deck
    loaded from bytes (:func:`load_deck_zip`); ``schedule``: path of an operating-schedule CSV (a
    built-in turbine and a zipped deck with a ``.csv`` file have their own). Cached per process.

    Raises
    ------
    InputError
        Unknown name, missing file, or a malformed file (the message names file, line and field).
    """
    require(isinstance(turbine, str) and turbine.strip() != "",
            f"turbine must be a built-in name ({', '.join(BUILT_IN_TURBINES)}) or the path of an OpenFAST "
            f"main file (.fst), got {turbine!r}")
    require(schedule is None or isinstance(schedule, str), f"schedule must be a file path, got {schedule!r}")
    require(len(turbine) <= MAX_PATH_LENGTH and len(schedule or "") <= MAX_PATH_LENGTH,
            "turbine and schedule paths must be at most 4096 characters")
    schedule = schedule or None
    if is_archive_key(turbine):
        archive = archive_by_key(turbine)
        stamp = (archive.digest if archive is not None else "",) + _stamp(schedule)
    elif turbine not in BUILT_IN_TURBINES:
        p = Path(turbine)
        if p.suffix.lower() not in (".fst", ".zip"):
            raise InputError(f"unknown turbine {turbine!r}: give a built-in name ({', '.join(BUILT_IN_TURBINES)}), "
                             f"the path of an OpenFAST main file (.fst) or of a zipped deck (.zip)")
        if not p.is_file():
            raise InputError(f"turbine deck {turbine!r}: file not found")
        stamp = _stamp(turbine) + _stamp(schedule)
    else:
        stamp = _stamp(schedule)
    return _cached(turbine, schedule, stamp)
