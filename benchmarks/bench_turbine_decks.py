"""Benchmark of the turbine decks: reading a deck (ElastoDyn, AeroDyn 15, polars, InflowWind) and
one aeroelastic operating point (steady state + linearisation + Coleman modes) of each turbine.

Baseline (same run): the NREL 5-MW, the turbine the model was built for. The IEA 15-MW has 48
aerodynamic sections per blade (the NREL 5-MW 17), 50 polars of 200 angles, so its point costs
more. Every timing is the best of ``--repeat`` runs, each from cold caches (a fresh process state:
the per-process caches are cleared before each run). The machine may be loaded (shared cores).
Run: ``.venv/bin/python benchmarks/bench_turbine_decks.py [--repeat N]``; prints a table and JSON.
"""
from __future__ import annotations

import argparse
import json
import time

from engine.models.turbine import catalog, model as turbine_model, structure


def _clear():
    catalog._cached.cache_clear()
    structure.structural_basis.cache_clear()
    for f in (turbine_model._turbine, turbine_model._structure, turbine_model._aero_rotor):
        f.cache_clear()


def _best(fun, repeat):
    best = float("inf")
    for _ in range(repeat):
        _clear()
        t0 = time.perf_counter()
        fun()
        best = min(best, time.perf_counter() - t0)
    return best


def _deck(name):
    deck = catalog.turbine_deck(name)
    turbine_model._aero_rotor(deck, False)      # AeroDyn, blade, polars, InflowWind


def _point(name, ws):
    m = turbine_model.TurbineModel.operating_point(ws, turbine=name, gravity=False, tilt=False)
    m.steady()
    m.modes("coleman")


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--repeat", type=int, default=3)
    args = ap.parse_args()
    rows = {}
    for name, ws in (("nrel5mw", 11.4), ("iea15mw", 10.7)):
        rows[f"{name}: read the deck, s"] = _best(lambda: _deck(name), args.repeat)
        rows[f"{name}: deck + one operating point at {ws} m/s (steady, linearise, Coleman), s"] = \
            _best(lambda: _point(name, ws), args.repeat)
    base = rows["nrel5mw: read the deck, s"]
    base_point = rows["nrel5mw: deck + one operating point at 11.4 m/s (steady, linearise, Coleman), s"]
    ratios = {"iea15mw / nrel5mw, deck": rows["iea15mw: read the deck, s"] / base,
              "iea15mw / nrel5mw, operating point":
                  rows["iea15mw: deck + one operating point at 10.7 m/s (steady, linearise, Coleman), s"] / base_point}
    width = max(map(len, list(rows) + list(ratios)))
    for k, v in {**rows, **ratios}.items():
        print(f"{k:<{width}}  {v:8.3f}")
    print(json.dumps({"timings_s": rows, "ratios": ratios}))


if __name__ == "__main__":
    main()
