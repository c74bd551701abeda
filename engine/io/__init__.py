"""Input and output: OpenFAST input decks (from their folders, or zipped and read in memory:
:mod:`engine.io.deck_zip`, :mod:`engine.io.archive_path`) and OpenFAST linearisation files
(measured-signal CSV files are read by :mod:`engine.sysid.signals_csv`, into the identification's
signal record).

``PACKAGE_DATA`` is the folder of the data shipped with the engine (turbine decks, .lin sets).
"""
from pathlib import Path

PACKAGE_DATA = Path(__file__).resolve().parents[1] / "data"

__all__ = ["PACKAGE_DATA"]
