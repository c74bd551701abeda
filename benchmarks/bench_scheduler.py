"""Benchmark of the server's scheduler (no browser): what cancelling superseded work costs and saves.

Real dashboard jobs (:class:`app.jobs.PointJob` of the aeroelastic turbine, cold caches) on a
:class:`app.scheduler.Scheduler` with one worker process, for three policies for a running task
that was superseded (``--graces``): terminate its worker at once and start a new one
(``cancel_grace=0``), let it run for up to 1 s or 3 s (the default) then terminate, or never
terminate and only drop its result (``inf``). Scenarios:

1. **Drag**: session A changes the wind speed 6 times, 0.25 s apart (shear 0.2, Floquet: each
   point about 1 s on a quiet machine); measured: from A's last change to its result, and the
   latency of session B's single point submitted together with A's last change.
2. **Hill superseded**: A starts a Hill analysis (several seconds), 0.5 s later changes to a
   Coleman point; measured: from the change to A's new result.

Each (scenario, policy) is repeated ``--repeats`` times, best and median reported, with the
number of workers terminated and results dropped. The machine is shared: compare policies within
one run.

Run: ``.venv/bin/python benchmarks/bench_scheduler.py [--repeats 3] [--graces 0,1,3,inf]``.
"""
from __future__ import annotations

import argparse
import json
import math
import statistics
import sys
import threading
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from app.jobs import PointJob, clear_caches  # noqa: E402
from app.runners import ProcessRunner  # noqa: E402
from app.scheduler import Scheduler  # noqa: E402
from engine.models.turbine.model import TurbineModel  # noqa: E402


class Probe:
    """on_done recording the delivery time."""

    def __init__(self):
        self.done = threading.Event()
        self.at = math.nan
        self.outcome = None

    def __call__(self, outcome):
        self.at = time.perf_counter()
        self.outcome = outcome
        self.done.set()


def ready(scheduler: Scheduler, timeout=60.0):
    """Wait until every worker has warmed up (a trivial task answered)."""
    runner = ProcessRunner(scheduler, deliver=lambda cb: cb())
    futures = [runner.executor().submit(abs, -1) for _ in range(scheduler.n_workers)]
    for f in futures:
        f.result(timeout)
    runner.shutdown()


def drag(scheduler: Scheduler, base: float) -> dict:
    a = ProcessRunner(scheduler, deliver=lambda cb: cb())
    b = ProcessRunner(scheduler, deliver=lambda cb: cb())
    probe_a, probe_b = Probe(), Probe()
    winds = [base + 0.1 * k for k in range(6)]
    for k, ws in enumerate(winds):
        job = PointJob(TurbineModel(wind_speed=ws, shear_exponent=0.2), "floquet")
        last = k == len(winds) - 1
        a.submit("point", job, probe_a if last else (lambda out: None))
        if not last:
            time.sleep(0.25)
    t0 = time.perf_counter()
    b.submit("point", PointJob(TurbineModel(wind_speed=base + 3.05), "coleman"), probe_b)
    probe_a.done.wait(120)
    probe_b.done.wait(120)
    a.shutdown()
    b.shutdown()
    return {"a_last_change_s": probe_a.at - t0, "b_point_s": probe_b.at - t0,
            "a_error": getattr(probe_a.outcome, "error", "?"), "b_error": getattr(probe_b.outcome, "error", "?")}


def hill(scheduler: Scheduler, base: float) -> dict:
    a = ProcessRunner(scheduler, deliver=lambda cb: cb())
    probe = Probe()
    a.submit("point", PointJob(TurbineModel(wind_speed=base, shear_exponent=0.2), "hill"), lambda out: None)
    time.sleep(0.5)
    t0 = time.perf_counter()
    a.submit("point", PointJob(TurbineModel(wind_speed=base + 0.05, shear_exponent=0.2), "coleman"), probe)
    probe.done.wait(120)
    a.shutdown()
    return {"a_new_point_s": probe.at - t0, "a_error": getattr(probe.outcome, "error", "?")}


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--graces", default="0,1,inf", help="cancel_grace values (s) to compare, comma-separated")
    ap.add_argument("--json", type=Path, default=None)
    args = ap.parse_args()
    out = {}
    for grace in (float(g) for g in args.graces.split(",")):
        scheduler = Scheduler(1, cancel_grace=grace)
        try:
            ready(scheduler)
            rows = {"drag": [], "hill": []}
            for rep in range(args.repeats):
                base = 7.0 + 1.3 * rep + (0.011 if math.isinf(grace) else 0.007 * grace)  # new values: cold
                clear_caches()
                rows["drag"].append(drag(scheduler, base))
                ready(scheduler)  # a replaced worker warms up before the next scenario
                rows["hill"].append(hill(scheduler, base + 0.5))
                ready(scheduler)
            key = "terminate at once" if grace == 0 else "abandon (never terminate)" if math.isinf(grace) \
                else f"terminate after {grace:g} s"
            summary = {}
            for scenario, metrics in (("drag", ("a_last_change_s", "b_point_s")), ("hill", ("a_new_point_s",))):
                for m in metrics:
                    values = [r[m] for r in rows[scenario]]
                    summary[f"{scenario}.{m}"] = {"best": min(values), "median": statistics.median(values)}
            summary["stats"] = dict(scheduler.stats)
            summary["errors"] = sorted({r.get("a_error", "") or "" for rs in rows.values() for r in rs} - {""})
            out[key] = summary
            print(f"{key:28s} drag: A {summary['drag.a_last_change_s']['median']:.2f} s, "
                  f"B {summary['drag.b_point_s']['median']:.2f} s; Hill superseded: "
                  f"{summary['hill.a_new_point_s']['median']:.2f} s (median of {args.repeats}); "
                  f"terminated {scheduler.stats['terminated']}, dropped {scheduler.stats['dropped']}", flush=True)
        finally:
            scheduler.shutdown()
    text = json.dumps(out, indent=1, default=float)
    print(text)
    if args.json:
        args.json.write_text(text)


if __name__ == "__main__":
    main()
