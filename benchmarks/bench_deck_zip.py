"""Benchmark of a zipped deck (the dashboard's upload, ``--turbine deck.zip``): reading the IEA 15-MW
from the bytes of a zip archive in memory against reading the same deck from its folder (the
baseline, same run), and what a job of such a turbine costs to send to a worker process: the size
of a pickled model and the time to unpickle it where the archive is new (decompressed) or already
held.

Every timing is the best of ``--repeat`` runs from cold caches (per-process caches cleared, the
archive released). The machine may be loaded (shared cores).
Run: ``.venv/bin/python benchmarks/bench_deck_zip.py [--repeat N]``; prints a table and JSON.
"""
from __future__ import annotations

import argparse
import gc
import io
import json
import pickle
import sys
import zipfile
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
from timing import best_of  # noqa: E402

from engine.io import PACKAGE_DATA  # noqa: E402
from engine.models.turbine import catalog, model as turbine_model, structure  # noqa: E402
from engine.models.turbine.model import TurbineModel  # noqa: E402


def _clear():
    catalog._cached.cache_clear()
    structure.structural_basis.cache_clear()
    for f in (turbine_model._turbine, turbine_model._structure, turbine_model._aero_rotor):
        f.cache_clear()
    gc.collect()  # the held archives go with the last reference


def _zipped(folder: Path) -> bytes:
    buf = io.BytesIO()
    with zipfile.ZipFile(buf, "w", zipfile.ZIP_DEFLATED) as z:
        for p in sorted(folder.rglob("*")):
            if p.is_file():
                z.write(p, "deck/" + p.relative_to(folder).as_posix())
    return buf.getvalue()


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--repeat", type=int, default=5)
    args = ap.parse_args()
    data = _zipped(PACKAGE_DATA / "iea15mw")

    def folder():
        deck = catalog.turbine_deck("iea15mw")
        turbine_model._aero_rotor(deck, False)

    def zipped():
        catalog.load_deck_zip(data, "iea.zip")  # reads every file the deck names, polars included

    rows = {"iea15mw from its folder: read the deck, s": best_of(folder, args.repeat, _clear)[0],
            "iea15mw from zip bytes in memory: read the deck, s": best_of(zipped, args.repeat, _clear)[0]}
    deck = catalog.load_deck_zip(data, "iea.zip")
    model = TurbineModel(turbine=deck.name, aero=False, rpm=5.0, pitch=0.0)
    blob = pickle.dumps(model)
    rows["pickled model of the zipped deck, bytes"] = len(blob)
    rows["pickled model of the built-in deck, bytes"] = len(pickle.dumps(TurbineModel(turbine="iea15mw")))
    rows["zip archive, bytes"] = len(data)
    rows["unpickle, archive already held (a worker's next job), s"] = best_of(lambda: pickle.loads(blob),
                                                                             args.repeat)[0]
    del deck, model

    def fresh():
        pickle.loads(blob).deck  # a worker's first job: decompress, read the deck

    rows["unpickle + read the deck, archive new (a worker's first job), s"] = best_of(fresh, args.repeat, _clear)[0]
    ratios = {"zip / folder, read the deck": rows["iea15mw from zip bytes in memory: read the deck, s"]
              / rows["iea15mw from its folder: read the deck, s"]}
    width = max(map(len, list(rows) + list(ratios)))
    for k, v in {**rows, **ratios}.items():
        print(f"{k:<{width}}  {v:12.4f}" if isinstance(v, float) else f"{k:<{width}}  {v:12d}")
    print(json.dumps({"values": rows, "ratios": ratios}))


if __name__ == "__main__":
    main()
