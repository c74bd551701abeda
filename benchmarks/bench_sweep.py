"""The one sweep loop (engine.sweep.runner.sweep): what post-processing in the worker buys, and
the cost of bounding the work in flight, as ratios against baselines measured in the same run.

Run:  .venv/bin/python benchmarks/bench_sweep.py [--points N] [--workers W] [--repeat R]

(i)  Bytes sent back per point: a full Floquet result of the 70-state aeroelastic turbine at
     low rotor speed (hundreds of harmonics per mode) against ModelPoint's compacted one
     (|j| <= 0, the mean shapes the tracking uses), both pickled.
(ii) Wall time of a flapwise Floquet Campbell sweep on a process pool: all points submitted at
     once (max_in_flight=None) against at most W in flight, and serial in-process.

Times are the best of ``--repeat`` runs (time.perf_counter); on a shared machine they move with
the load, the ratios less so.
"""
from __future__ import annotations

import argparse
import dataclasses
import pickle
import sys
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from timing import best_of  # noqa: E402

from engine.models import FlapwiseModel  # noqa: E402
from engine.sweep.points import ModelPoint  # noqa: E402
from engine.sweep.runner import sweep  # noqa: E402


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--points", type=int, default=32)
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--repeat", type=int, default=3)
    args = ap.parse_args()

    # (i) compaction in the worker
    from engine.models.turbine.model import TurbineModel
    turbine = TurbineModel(wind_speed=4.0, rpm=2.4, pitch=0.0, gravity=False, tilt=False, aero=False)
    full = ModelPoint(turbine, "rotor_speed", "floquet")(turbine.rotor_speed)
    compact = ModelPoint(turbine, "rotor_speed", "floquet", max_harmonic=0)(turbine.rotor_speed)
    n_full, n_compact = len(pickle.dumps(full)), len(pickle.dumps(compact))
    print(f"turbine structure at 2.4 rpm, Floquet: {len(full.modes)} modes, "
          f"{full.modes[0].harmonics.size} harmonics per mode")
    print(f"  pickled result: full {n_full / 1e6:.2f} MB, compacted {n_compact / 1e3:.1f} kB "
          f"(ratio {n_full / n_compact:.0f})")

    # (ii) bounded work in flight on a process pool
    model = dataclasses.replace(FlapwiseModel(), blade_stiffness_factors=(1.1, 0.95, 0.95))
    point = ModelPoint(model, "rotor_speed", "floquet", max_harmonic=0)
    values = list(np.linspace(0.5, 3.0, args.points))
    t_serial = best_of(lambda: sweep(point, values), args.repeat)[0]
    with ProcessPoolExecutor(max_workers=args.workers) as pool:
        sweep(point, values[:args.workers], executor=pool)  # start the workers
        t_all = best_of(lambda: sweep(point, values, executor=pool), args.repeat)[0]
        t_bound = best_of(lambda: sweep(point, values, executor=pool, max_in_flight=args.workers), args.repeat)[0]
    print(f"flapwise Floquet sweep, {args.points} points, {args.workers} worker processes:")
    print(f"  serial in-process      {t_serial:.3f} s")
    print(f"  pool, all submitted    {t_all:.3f} s  ({t_serial / t_all:.2f}x serial)")
    print(f"  pool, {args.workers} in flight       {t_bound:.3f} s  ({t_bound / t_all:.2f} of all submitted)")


if __name__ == "__main__":
    main()
