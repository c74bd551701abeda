"""Benchmark: OpenFAST .lin import and the periodic model built from it.

Ratios against straightforward baselines measured in the same run:
- parsing: engine.models.openfast_lin.read_lin_file vs a plain line-by-line parser (float() of every token,
  no checks) on the largest sample file and on a synthetic 400-state file;
- MBC3 average: vectorised transformation vs dense per-file L^-1 (A L - L') with np.linalg.solve;
- Floquet on the imported periodic system vs Floquet on the model it was written from.

Run: .venv/bin/python benchmarks/bench_openfast.py
"""
import tempfile
import time
from pathlib import Path

import numpy as np

from engine.methods.registry import analyze
from engine.models import FlapwiseModel
from engine.models.openfast_lin import (load_lin_set, periodic_system, read_lin_file, write_lin_file,
                                        write_system_lin_files)
from engine.models.openfast_lin.mbc import mbc3_matrices

DATA = Path(__file__).resolve().parents[1] / "engine" / "data" / "openfast-lin"


def best(fn, repeat=5):
    times = []
    for _ in range(repeat):
        t = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t)
    return min(times)


def naive_parse(path):
    """Baseline: read every matrix row with float() per token."""
    mats, cur, rows = {}, None, 0
    for line in open(path):
        s = line.strip()
        if ":" in s and " x " in s and s.split(":")[0] in ("A", "B", "C", "D"):
            name = s.split(":")[0]
            rows = int(s.split(":")[1].split("x")[0])
            cur = mats.setdefault(name, [])
            continue
        if cur is not None and rows > 0 and s:
            cur.append([float(t) for t in s.split()])
            rows -= 1
    return {k: np.array(v) for k, v in mats.items()}


def bench_parse():
    big = DATA / "Standstill.1.lin"
    t_ours, t_base = best(lambda: read_lin_file(big)), best(lambda: naive_parse(big))
    print(f"parse {big.name} ({big.stat().st_size / 1e3:.0f} kB): {t_ours * 1e3:.2f} ms, "
          f"baseline {t_base * 1e3:.2f} ms, ratio {t_ours / t_base:.2f}")
    n = 400
    with tempfile.TemporaryDirectory() as d:
        p = Path(d) / "big.1.lin"
        rng = np.random.default_rng(0)
        write_lin_file(p, rng.normal(size=(n, n)), [f"ED q{i}, m" for i in range(n)], [False] * n, [2] * n,
                       1.0, 0.0)
        t_ours, t_base = best(lambda: read_lin_file(p), 3), best(lambda: naive_parse(p), 3)
        print(f"parse synthetic {n} states ({p.stat().st_size / 1e6:.1f} MB): {t_ours * 1e3:.1f} ms, "
              f"baseline {t_base * 1e3:.1f} ms, ratio {t_ours / t_base:.2f}")


def bench_mbc():
    s = load_lin_set([DATA / "ws00_ws03" / f"ws03.0.{i}.lin" for i in (1, 13, 34)])
    import sys
    sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests"))
    from test_openfast_mbc import independent_average
    t_ours, t_base = best(lambda: mbc3_matrices(s), 20), best(lambda: independent_average(s), 20)
    print(f"MBC3 of 3 files x 30 states: {t_ours * 1e3:.2f} ms, dense baseline {t_base * 1e3:.2f} ms, "
          f"ratio {t_ours / t_base:.2f}")


def bench_floquet():
    system = FlapwiseModel(blade_stiffness_factors=(1.1, 0.95, 0.95)).system(1.0)
    with tempfile.TemporaryDirectory() as d:
        s = load_lin_set(write_system_lin_files(system, d, 2 * np.pi * np.arange(12) / 12))
        ps = periodic_system(s)
        t_imp = best(lambda: analyze(ps, method="floquet"), 3)
        t_dir = best(lambda: analyze(system, method="floquet"), 3)
        print(f"Floquet, imported periodic system: {t_imp:.3f} s, on the model directly {t_dir:.3f} s, "
              f"ratio {t_imp / t_dir:.2f}")


if __name__ == "__main__":
    bench_parse()
    bench_mbc()
    bench_floquet()
