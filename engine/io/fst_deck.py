"""The main OpenFAST input file (``.fst``): which module files make up a turbine deck.

An OpenFAST deck is a main file naming one input file per module by a path relative to the main
file's folder (OpenFAST's glue-code input, section "INPUT FILES"). :func:`read_fst` reads the
feature switches and the file names and resolves the paths a fixed-bottom ElastoDyn + AeroDyn 15
model needs:

- ``EDFile`` (ElastoDyn, required: ``CompElast`` 1 or 2; with 2, BeamDyn blades, the ElastoDyn
  blade files named in ``EDFile`` are used instead and a note says so);
- ``AeroFile`` (AeroDyn 15, ``CompAero = 2``; ``CompAero = 0``: no aerodynamics, structure only;
  AeroDyn 14, ``CompAero = 1``, is not read);
- ``InflowFile`` (InflowWind, ``CompInflow = 1``; otherwise the shear reference height is the hub
  height, exponent 0).

HydroDyn, SubDyn, MoorDyn, the ice modules and ServoDyn's controller are not modelled: their files
are neither needed nor opened, the tower is clamped at its base height ``TowerBsHt`` and the deck's
:attr:`FstDeck.notes` say what was left out (the interfaces show them).

Every error is an :class:`engine.core.validation.InputError` naming the file, the line and the
field (a missing module file: the field that names it).
"""
from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Optional

from engine.io.openfast_deck import NAME_COLON_FORMAT, OpenFastFile, read_openfast_file

__all__ = ["FstDeck", "read_fst", "resolve_deck_path"]

_NONE = {"", "none", "unused"}


@dataclass(frozen=True)
class FstDeck:
    """The module files of a turbine deck.

    Attributes
    ----------
    path : Path
        The main ``.fst`` file.
    title : str
        Its description line (line 2).
    elastodyn : Path
        ElastoDyn main file.
    aerodyn : Path or None
        AeroDyn 15 main file (None: ``CompAero = 0``).
    inflow : Path or None
        InflowWind file (None: ``CompInflow`` is not 1).
    notes : tuple of str
        What the model leaves out of the deck (modules not modelled; the clamped tower base).
    """

    path: Path
    title: str
    elastodyn: Path
    aerodyn: Optional[Path]
    inflow: Optional[Path]
    notes: tuple


def resolve_deck_path(f: OpenFastFile, key: str, what: str) -> Path:
    """The file named by field ``key`` of ``f``, relative to ``f``'s folder (an absolute path is
    taken as given, except inside a zipped deck, where it names no file; Windows separators are
    accepted). A missing file raises InputError naming
    ``f``, the line and the field; when the relative path does not exist but a file of the same
    name lies next to ``f``, that one is used (decks copied flat into one folder)."""
    name, line = f.raw(key)
    if name.strip().lower() in _NONE:
        raise f.error(line, key, f"names no {what} file ({name!r})")
    rel = Path(name.replace("\\", "/"))
    candidate = f.path.parent / rel  # an absolute ``rel`` replaces the folder (not in an archive)
    if candidate.is_file():
        return candidate
    flat = f.path.parent / rel.name
    if flat.is_file():
        return flat
    raise f.error(line, key, f"{what} file {name!r} not found (looked in {str(f.path.parent)!r})")


def _switch(f: OpenFastFile, key: str, default: int, low: int, high: int) -> int:
    return f.integer(key, low=low, high=high) if f.has(key) else default


def read_fst(path) -> FstDeck:
    """Read an OpenFAST main input file and resolve its ElastoDyn, AeroDyn 15 and InflowWind
    files (module docstring). Raises InputError naming file, line and field."""
    f = read_openfast_file(path, NAME_COLON_FORMAT)
    notes = []
    elast = _switch(f, "CompElast", 1, 1, 3)
    if elast == 3:
        raise f.error(f.find("CompElast"), "CompElast",
                      "3 (simplified ElastoDyn) is not supported; use 1 (ElastoDyn)")
    if elast == 2:
        notes.append("BeamDyn blades (CompElast = 2) are not modelled: the ElastoDyn blade files "
                     "named in EDFile are used")
    elastodyn = resolve_deck_path(f, "EDFile", "ElastoDyn")
    aero = _switch(f, "CompAero", 2, 0, 3)
    if aero == 1:
        raise f.error(f.find("CompAero"), "CompAero",
                      "AeroDyn 14 (1) is not supported; the model reads AeroDyn 15 (2)")
    if aero == 3:
        raise f.error(f.find("CompAero"), "CompAero", "3 (ExtLoads) is not supported; use 2 (AeroDyn 15)")
    aerodyn = resolve_deck_path(f, "AeroFile", "AeroDyn") if aero == 2 else None
    if aero == 0:
        notes.append("no aerodynamics in the deck (CompAero = 0): structure only")
    inflow_switch = _switch(f, "CompInflow", 1, 0, 2)
    inflow = resolve_deck_path(f, "InflowFile", "InflowWind") if inflow_switch == 1 else None
    if inflow is None and aerodyn is not None:
        notes.append(f"no InflowWind file (CompInflow = {inflow_switch}): shear profile about the hub "
                     f"height, exponent 0")
    left_out = []
    for key, module in (("CompHydro", "HydroDyn"), ("CompSub", "SubDyn"), ("CompMooring", "mooring"),
                        ("CompIce", "ice loads")):
        if f.has(key) and f.integer(key, low=0) != 0:
            left_out.append(module)
    if left_out:
        notes.append(f"{', '.join(left_out)} not modelled (a fixed-bottom model)")
    if f.has("CompServo") and f.integer("CompServo", low=0) != 0:
        notes.append("ServoDyn's controller is not modelled: rotor speed and pitch come from the "
                     "operating schedule or are set by hand")
    title = f.lines[1].strip() if len(f.lines) > 1 else ""
    return FstDeck(path=f.path, title=title, elastodyn=elastodyn, aerodyn=aerodyn, inflow=inflow,
                   notes=tuple(notes))

