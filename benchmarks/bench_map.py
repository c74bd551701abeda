"""Stability map (engine.sweep.stability_map): a 10 x 6 map on a local Dask cluster with 2 workers
against 2 local worker processes, both against the serial map measured in the same run.

Run:  .venv/bin/python benchmarks/bench_map.py [--model turbine|flapwise] [--workers W] [--repeat R]

Map: the aeroelastic turbine (default) over wind speed 4..24 m/s (10 points, rpm and pitch from
the operating schedule) x shear exponent 0..0.5 (6 points), Floquet; or the flapwise model over
rotor speed 0.3..3 rad/s x stiffness factor of blade 1 0.85..1.15. The executors:

- serial: every point in this process (``executor=None``);
- processes: a ``concurrent.futures.ProcessPoolExecutor`` with W workers;
- Dask: a ``distributed.LocalCluster`` with W worker processes of one thread each and a
  ``distributed.Client`` as the executor; once with Dask's default worker environment, once
  without its ``MALLOC_TRIM_THRESHOLD_=65536`` (Dask's nannies set it so that workers give freed
  memory back to the system; the turbine's analysis allocates and frees arrays of several MB per
  point, so this checks whether that costs time: in the runs of benchmarks/README.md it did not).

Each executor is started and warmed first (one untimed map: worker start-up and the turbine's
data are not timed), then ``--repeat`` rounds of serial, processes, Dask are run interleaved (a
change of the machine's load hits all three) and the best of each is taken (time.perf_counter).
The tracking (done where the map is made) is timed on its own. On a shared
machine the times move with the load, the ratios less so.
"""
from __future__ import annotations

import argparse
import contextlib
import os
import sys
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

import numpy as np

os.environ.setdefault("OMP_NUM_THREADS", "1")
sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from timing import best_of  # noqa: E402

from engine.sweep.runner import sweep  # noqa: E402
from engine.sweep.stability_map import MapAxis, map_plan, stability_map, tracked_map  # noqa: E402


def the_map(name: str):
    if name == "turbine":
        from engine.models.turbine.model import TurbineModel
        return (TurbineModel(wind_speed=11.4), MapAxis("wind_speed", np.linspace(4, 24, 10), "m/s"),
                MapAxis("shear_exponent", np.linspace(0, 0.5, 6)))
    from engine.models import FlapwiseModel
    return (FlapwiseModel(blade_stiffness_factors=(1.0, 0.95, 0.95)),
            MapAxis("rotor_speed", np.linspace(0.3, 3.0, 10), "rad/s"),
            MapAxis("blade_stiffness_factors_1", np.linspace(0.85, 1.15, 6)))


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--model", choices=("turbine", "flapwise"), default="turbine")
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--repeat", type=int, default=3)
    args = ap.parse_args()
    import dask
    import distributed

    model, x, y = the_map(args.model)
    run = lambda executor=None: stability_map(model, x, y, "floquet", executor=executor)  # noqa: E731
    print(f"{args.model} stability map {x.values.size} x {y.values.size} ({x.name} x {y.name}), Floquet, "
          f"best of {args.repeat}; machine shared with other jobs")

    plan = map_plan(model, x, y)
    results = sweep(plan.point, plan.values)  # warms this process (the turbine's data, the schedule)
    t_track, _ = best_of(lambda: tracked_map(results, "floquet", x, y), args.repeat)
    untrimmed = {k: v for k, v in dask.config.get("distributed.nanny.pre-spawn-environ").items()
                 if k != "MALLOC_TRIM_THRESHOLD_"}
    with contextlib.ExitStack() as stack:
        pool = stack.enter_context(ProcessPoolExecutor(max_workers=args.workers))
        executors = {"serial": None, "processes": pool}
        for key, environ in (("dask", None), ("dask, glibc malloc trim default", untrimmed)):
            with dask.config.set({"distributed.nanny.pre-spawn-environ": environ} if environ is not None else {}):
                cluster = stack.enter_context(distributed.LocalCluster(
                    n_workers=args.workers, threads_per_worker=1, processes=True, dashboard_address=None))
            executors[key] = stack.enter_context(distributed.Client(cluster))
        for executor in executors.values():
            if executor is not None:
                run(executor)  # start and warm the workers
        times = {key: [] for key in executors}
        maps = {}
        for _ in range(args.repeat):  # interleaved, so a change of the machine's load hits all of them
            for key, executor in executors.items():
                t, maps[key] = best_of(lambda: run(executor), 1)
                times[key].append(t)
    reference = maps["serial"]
    for other in maps.values():
        assert other.labels == reference.labels
        np.testing.assert_array_equal(other.eigenvalues, reference.eigenvalues)
    best = {key: min(ts) for key, ts in times.items()}
    n = x.values.size * y.values.size
    print(f"  tracks {len(reference.labels)}; least damping ratio on the map "
          f"{np.nanmin(reference.least_damped.damping_ratio):.4f}")
    print(f"  serial in-process                      {best['serial']:7.2f} s  ({best['serial'] / n * 1e3:.0f} ms per "
          f"point; tracking {t_track * 1e3:.0f} ms of it)")
    for key, title in (("processes", f"{args.workers} local processes"),
                       ("dask", f"local Dask cluster, {args.workers} workers"),
                       ("dask, glibc malloc trim default", "  the same, MALLOC_TRIM_THRESHOLD_ unset")):
        print(f"  {title:<38} {best[key]:7.2f} s  ({best['serial'] / best[key]:.2f}x serial, "
              f"{best[key] / best['processes']:.2f} of the processes' time)")
    print("  all maps are identical (labels, eigenvalues bit for bit)")
    for key, ts in times.items():
        print(f"  all {key} times: " + ", ".join(f"{t:.2f}" for t in ts) + " s")


if __name__ == "__main__":
    main()
