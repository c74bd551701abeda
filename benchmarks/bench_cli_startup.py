"""Wall time of command-line calls (start-up included), against a baseline tree in the same run.

Run:  .venv/bin/python benchmarks/bench_cli_startup.py [--baseline DIR] [--repeats N]

Each command is run as a fresh ``python -m engine ...`` process (what a shell user or a script
pays), best of N repeats of the wall time (time.perf_counter around subprocess.run) and of the
process's CPU time (user + system, less sensitive to a loaded machine), OMP_NUM_THREADS=1:

1. ``modes --model flapwise --rotor-speed 1.4`` (Floquet, the default method);
2. ``campbell --model flapwise --method floquet --rotor-speeds 0.5:3:64``;
3. ``modes --model turbine --operating-point 11.4 --no-gravity --no-tilt`` (Floquet, the model's own step count);
4. ``python -c "import numpy, scipy.linalg"``: the floor every analysis pays (reference);
5. ``python -c pass``: the interpreter alone (reference).

``--baseline DIR`` (a checkout of an older commit, e.g. ``git worktree add /tmp/base 3611811``)
runs the same commands with that tree first on PYTHONPATH, so the ratios come from one run.
Also printed: the import time of the command's modules (``-X importtime``, cumulative, top level).
"""
from __future__ import annotations

import argparse
import os
import resource
import subprocess
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]

COMMANDS = {
    "flapwise modes": ["-m", "engine", "modes", "--model", "flapwise", "--rotor-speed", "1.4", "--json"],
    "flapwise floquet campbell, 64 speeds": ["-m", "engine", "campbell", "--model", "flapwise", "--method", "floquet",
                                             "--rotor-speeds", "0.5:3:64", "--json"],
    "turbine modes (isotropic, floquet)": ["-m", "engine", "modes", "--model", "turbine", "--operating-point", "11.4",
                                           "--no-gravity", "--no-tilt", "--json"],
    "floor: import numpy, scipy.linalg": ["-c", "import numpy, scipy.linalg"],
    "floor: python -c pass": ["-c", "pass"],
}


def _env(tree: Path) -> dict:
    env = dict(os.environ, PYTHONPATH=str(tree), OMP_NUM_THREADS="1", OPENBLAS_NUM_THREADS="1")
    return env


def wall_and_cpu_time(args, tree: Path, repeats: int) -> tuple:
    """Best wall time and best CPU time (user + system of the child) over ``repeats`` runs, s."""
    best, best_cpu = float("inf"), float("inf")
    for _ in range(repeats):
        before = resource.getrusage(resource.RUSAGE_CHILDREN)
        t0 = time.perf_counter()
        p = subprocess.run([sys.executable, *args], cwd=tree, env=_env(tree), capture_output=True, text=True)
        dt = time.perf_counter() - t0
        after = resource.getrusage(resource.RUSAGE_CHILDREN)
        if p.returncode != 0:
            raise RuntimeError(f"{' '.join(args)} failed in {tree}: {p.stderr.strip()}")
        best = min(best, dt)
        best_cpu = min(best_cpu, (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime))
    return best, best_cpu


def import_time(args, tree: Path) -> float:
    """Cumulative import time (s) of everything ``args`` imports, from ``-X importtime``."""
    p = subprocess.run([sys.executable, "-X", "importtime", *args], cwd=tree, env=_env(tree),
                       capture_output=True, text=True)
    total = 0
    for line in p.stderr.splitlines():
        if not line.startswith("import time:") or "|" not in line:
            continue
        _, cumulative, name = line.split("|")
        if name.startswith(" ") and not name.startswith("  "):  # top-level imports only
            try:
                total += int(cumulative)
            except ValueError:
                pass
    return total * 1e-6


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--baseline", type=Path, help="checkout of the baseline commit")
    ap.add_argument("--repeats", type=int, default=5)
    a = ap.parse_args()
    trees = {"this tree": ROOT}
    if a.baseline is not None:
        trees = {"baseline": a.baseline.resolve(), "this tree": ROOT}
    print(f"best of {a.repeats}; machine load {os.getloadavg()[0]:.2f} (1 min average)")
    print("wall: best wall time; cpu: best user + system time of the process; imp: -X importtime total")
    header = f"{'command':40s}" + "".join(f"{name + ' wall / cpu / imp':>30s}" for name in trees)
    if a.baseline is not None:
        header += f"{'ratio wall':>12s}{'ratio cpu':>11s}"
    print(header)
    for label, args in COMMANDS.items():
        times = [wall_and_cpu_time(args, tree, a.repeats) for tree in trees.values()]
        imports = [import_time(args, tree) for tree in trees.values()]
        row = f"{label:40s}" + "".join(f"{t:10.3f} {c:7.3f} {i:7.3f} s" for (t, c), i in zip(times, imports))
        if a.baseline is not None:
            row += f"{times[0][0] / times[1][0]:11.2f}x{times[0][1] / times[1][1]:10.2f}x"
        print(row)


if __name__ == "__main__":
    main()
