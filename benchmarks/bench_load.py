"""Load benchmark of the served dashboard: a classroom of concurrent browser sessions.

Serves the app (``panel serve app/main.py`` in a subprocess, the Dockerfile's options, bound to
127.0.0.1 and a free port) and drives it with Debian's Chromium through Playwright (TESTING.md):

1. **Cold first page**: the first visitor's page, from navigation to a complete view (mode table,
   then the Campbell diagram with its sweep), after a fresh server start.
2. **Memory**: server RSS after that first session closed, and after 30 more sessions opened the
   default page, changed the wind speed once and closed (the server has discarded them).
3. **Load**: ``--sessions`` (10) concurrent sessions change turbine controls (wind speed and shear
   exponent sliders by arrow-key presses, a random walk) for ``--duration`` seconds; each waits for
   its updated mode table, then pauses 1-3 s. Reports the median and 95th percentile of the time
   from the last key press of a change to the changed table, per-session counts (a session with a
   timed-out change or none at all is starved) and the server's RSS (workers separately).

``--baseline`` runs the same with ``ROTORMODES_WORKERS=0`` (computations in the server's threads,
as before the worker processes) and no start-up precompute. The machine is shared: compare the two
in one run; the browsers themselves use much of the CPU of a small machine.

Run: ``.venv/bin/python benchmarks/bench_load.py [--quick] [--baseline] [--sessions 10] [--duration 150]``;
prints a summary and JSON (``--json FILE`` to save it).
"""
from __future__ import annotations

import argparse
import asyncio
import json
import os
import random
import signal
import socket
import statistics
import subprocess
import sys
import time
import urllib.request
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
CHROMIUM = "/usr/bin/chromium"
CHROMIUM_ARGS = ["--headless", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
                 "--disable-background-networking", "--disable-component-update", "--disable-sync"]
#: server-side session clean-up (ms): closed sessions are discarded within a few seconds
SESSION_OPTIONS = ["--check-unused-sessions", "2000", "--unused-session-lifetime", "2000"]
FREQ = ".tabulator-cell[tabulator-field='frequency (Hz)']"
TABLE = ".tabulator-cell[tabulator-field='damping ratio (%)']"
#: slider title -> (low, high, step) of the random walk
CONTROLS = {"Wind speed": (6.0, 20.0, 0.1), "Wind shear exponent": (0.0, 0.3, 0.01)}


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def rss_mb(pid: int) -> float:
    try:
        for line in Path(f"/proc/{pid}/status").read_text().splitlines():
            if line.startswith("VmRSS:"):
                return int(line.split()[1]) / 1024
    except OSError:
        pass
    return float("nan")


def children(pid: int) -> list:
    out = []
    for p in Path("/proc").iterdir():
        if p.name.isdigit():
            try:
                if int(p.joinpath("stat").read_text().rsplit(")", 1)[1].split()[1]) == pid:
                    out.append(int(p.name))
            except (OSError, IndexError, ValueError):
                continue
    return out


class Server:
    def __init__(self, baseline: bool, workers: int | None, log_path: Path):
        self.port = free_port()
        env = dict(os.environ, OMP_NUM_THREADS="1", OPENBLAS_NUM_THREADS="1", PYTHONPATH=str(ROOT))
        cmd = [sys.executable, "-m", "panel", "serve", "app/main.py", "--address", "127.0.0.1", "--port",
               str(self.port), f"--allow-websocket-origin=127.0.0.1:{self.port}", "--liveness", "--num-procs", "1",
               *SESSION_OPTIONS]
        if baseline == "plain":  # the tree's own defaults (another checkout, e.g. before a change)
            pass
        elif baseline:
            env["ROTORMODES_WORKERS"] = "0"
        else:
            cmd += ["--setup", "app/warmup.py"]
            if workers is not None:
                env["ROTORMODES_WORKERS"] = str(workers)
        self.log = open(log_path, "w")
        t0 = time.perf_counter()
        self.proc = subprocess.Popen(cmd, cwd=ROOT, env=env, stdout=self.log, stderr=subprocess.STDOUT,
                                     start_new_session=True)
        deadline = time.time() + 300
        while True:
            if self.proc.poll() is not None:
                raise RuntimeError(f"panel serve exited with code {self.proc.returncode} (log: {log_path})")
            try:
                urllib.request.urlopen(f"http://127.0.0.1:{self.port}/liveness", timeout=2)
                break
            except OSError:
                if time.time() > deadline:
                    raise RuntimeError("panel serve did not answer within 300 s") from None
                time.sleep(0.3)
        self.start_seconds = time.perf_counter() - t0
        self.url = f"http://127.0.0.1:{self.port}/main"

    def rss(self) -> dict:
        workers = children(self.proc.pid)
        return {"server_mb": rss_mb(self.proc.pid), "children_mb": sum(rss_mb(c) for c in workers),
                "children": len(workers)}

    def stop(self):
        try:
            os.killpg(self.proc.pid, signal.SIGTERM)
            self.proc.wait(timeout=15)
        except (ProcessLookupError, subprocess.TimeoutExpired):
            os.killpg(self.proc.pid, signal.SIGKILL)
        self.log.close()


async def table_text(page) -> str:
    try:
        return "|".join(await page.locator(TABLE).all_inner_texts()) + "#" + \
            "|".join(await page.locator(FREQ).all_inner_texts())
    except Exception:
        return ""


async def wait_for(predicate, timeout: float, poll: float = 0.1):
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        try:
            value = await predicate()
            if value:
                return value
        except Exception:
            pass
        await asyncio.sleep(poll)
    return None


async def open_session(browser, url: str, timeout: float = 120.0):
    """A new page; returns (context, page, seconds to the table, seconds to the Campbell sweep)."""
    context = await browser.new_context(viewport={"width": 1600, "height": 1300})
    page = await context.new_page()
    errors = []
    page.on("pageerror", lambda exc: errors.append(str(exc)))
    t0 = time.perf_counter()
    await page.goto(url, timeout=1000 * timeout, wait_until="commit")
    table = await wait_for(lambda: _nonempty(page), timeout, 0.05)
    t_table = time.perf_counter() - t0 if table else float("nan")
    sweep = await wait_for(lambda: page.get_by_text("Campbell sweep:").first.is_visible(), timeout, 0.05)
    t_sweep = time.perf_counter() - t0 if sweep else float("nan")
    return context, page, t_table, t_sweep, errors


async def _nonempty(page):
    return await page.locator(FREQ).count() > 0


async def slider_handles(page) -> dict:
    """Control title -> its slider handle (slider titles and handles come in the same order)."""
    titles = await page.locator(".bk-slider-title").all_inner_texts()
    if len(titles) != await page.locator(".noUi-handle").count():
        return {}
    out = {}
    for name in CONTROLS:
        for k, t in enumerate(titles):
            if t.strip().lower().startswith(name.lower()):
                out[name] = page.locator(".noUi-handle").nth(k)
                break
    return out


async def change(page, handle, presses: int, key: str, timeout: float):
    """Press ``key`` ``presses`` times on ``handle``; seconds from the last press to a changed table."""
    before = await table_text(page)
    await handle.focus()
    for _ in range(presses):
        await handle.press(key)
    t0 = time.perf_counter()

    async def changed():
        return (await table_text(page)) not in ("", before)

    ok = await wait_for(changed, timeout, 0.05)
    return time.perf_counter() - t0 if ok else None


async def session_loop(browser, url: str, index: int, duration: float, stats: dict, timeout: float):
    rng = random.Random(index)
    record = {"latencies": [], "timeouts": 0, "first_table_s": None, "errors": []}
    stats[index] = record
    context, page, t_table, _, errors = await open_session(browser, url)
    record["first_table_s"] = t_table
    handles = await slider_handles(page)
    record["controls"] = sorted(handles)
    record["failures"] = []
    values = {"Wind speed": 11.4, "Wind shear exponent": 0.0}
    until = time.monotonic() + duration  # changes for ``duration`` s once the page is there
    try:
        while time.monotonic() < until and handles:
            # sliders may appear or disappear with the settings (relevance): find them each time
            handles = await slider_handles(page) or handles
            name = rng.choice(sorted(handles))
            lo, hi, step = CONTROLS[name]
            presses = rng.randint(1, 5)
            up = rng.random() < 0.5
            if values[name] + presses * step > hi:
                up = False
            if values[name] - presses * step < lo:
                up = True
            values[name] += (1 if up else -1) * presses * step
            try:
                latency = await change(page, handles[name], presses, "ArrowRight" if up else "ArrowLeft", timeout)
            except Exception as exc:  # the browser did not take the key presses in time
                record["failures"].append(f"{type(exc).__name__}: {str(exc).splitlines()[0]}")
                await asyncio.sleep(1.0)
                continue
            if latency is None:
                record["timeouts"] += 1
            else:
                record["latencies"].append(latency)
            await asyncio.sleep(rng.uniform(1.0, 3.0))
    finally:
        record["errors"] = errors
        await context.close()


def num(x) -> float:
    return float("nan") if x is None else float(x)


def pct(values, q):
    if not values:
        return float("nan")
    v = sorted(values)
    return v[min(len(v) - 1, int(round(q * (len(v) - 1))))]


async def run(args) -> dict:
    from playwright.async_api import async_playwright
    out = {"baseline": args.baseline, "commit": subprocess.run(["git", "rev-parse", "--short", "HEAD"], cwd=ROOT,
                                                                capture_output=True, text=True).stdout.strip()}
    (ROOT / "tests" / "artifacts").mkdir(parents=True, exist_ok=True)  # git-ignored
    suffix = "_" + str(args.baseline) if args.baseline else ""
    log_path = ROOT / "tests" / "artifacts" / f"bench_load_server{suffix}.log"
    server = Server(args.baseline, args.workers, log_path)
    out["server_start_s"] = server.start_seconds
    mode = "workers" if not args.baseline else "plain" if args.baseline == "plain" else "baseline: threads"
    print(f"server up in {server.start_seconds:.1f} s ({mode}), {server.url}", flush=True)
    try:
        async with async_playwright() as p:
            browser = await p.chromium.launch(executable_path=CHROMIUM, headless=True, args=CHROMIUM_ARGS)
            # 1. cold first page
            context, page, t_table, t_sweep, errors = await open_session(browser, server.url)
            out["cold_first_page"] = {"table_s": t_table, "campbell_s": t_sweep, "page_errors": errors}
            print(f"cold first page: mode table {t_table:.2f} s, Campbell sweep {t_sweep:.2f} s", flush=True)
            await context.close()
            await asyncio.sleep(6)  # the server discards the closed session
            out["rss_after_first_session"] = server.rss()
            # 2. 30 sessions opened, one change each, closed
            t0 = time.perf_counter()
            handles_found = 0
            for k in range(args.open_close):
                context, page, _, _, _ = await open_session(browser, server.url)
                handles = await slider_handles(page)
                if "Wind speed" in handles:
                    handles_found += 1
                    await change(page, handles["Wind speed"], 1 + k % 5, "ArrowRight" if k % 2 else "ArrowLeft", 60)
                await context.close()
            await asyncio.sleep(6)
            out["rss_after_open_close"] = server.rss()
            out["open_close"] = {"sessions": args.open_close, "seconds": time.perf_counter() - t0,
                                 "with_change": handles_found}
            d = out["rss_after_open_close"]["server_mb"] - out["rss_after_first_session"]["server_mb"]
            print(f"server RSS after the first session {out['rss_after_first_session']['server_mb']:.0f} MB, after "
                  f"{args.open_close} more sessions {out['rss_after_open_close']['server_mb']:.0f} MB "
                  f"(+{d:.0f} MB); workers {out['rss_after_open_close']['children_mb']:.0f} MB", flush=True)
            # 3. load
            stats: dict = {}
            rss_samples = []
            running = [True]

            async def sample():
                while running[0]:
                    rss_samples.append(server.rss())
                    await asyncio.sleep(1.0)

            sampler = asyncio.create_task(sample())
            await asyncio.gather(*(session_loop(browser, server.url, i, args.duration, stats, args.timeout)
                                   for i in range(args.sessions)))
            running[0] = False
            await sampler
            await browser.close()
        lat = [x for r in stats.values() for x in r["latencies"]]
        per = {i: {"changes": len(r["latencies"]), "timeouts": r["timeouts"],
                   "median_s": statistics.median(r["latencies"]) if r["latencies"] else None,
                   "max_s": max(r["latencies"]) if r["latencies"] else None,
                   "first_table_s": r["first_table_s"], "page_errors": len(r["errors"]),
                   "controls": r.get("controls", []), "browser_failures": r.get("failures", [])}
               for i, r in stats.items()}
        starved = [i for i, r in per.items() if r["changes"] == 0 or r["timeouts"] > 0]
        out["load"] = {"sessions": args.sessions, "duration_s": args.duration, "changes": len(lat),
                       "median_s": statistics.median(lat) if lat else None, "p95_s": pct(lat, 0.95),
                       "max_s": max(lat) if lat else None, "starved": starved, "per_session": per,
                       "server_rss_max_mb": max((s["server_mb"] for s in rss_samples), default=None),
                       "workers_rss_max_mb": max((s["children_mb"] for s in rss_samples), default=None)}
        ld = out["load"]
        print(f"load: {args.sessions} sessions x {args.duration:.0f} s: {ld['changes']} changes, median "
              f"{num(ld['median_s']):.2f} s, p95 {num(ld['p95_s']):.2f} s, max {num(ld['max_s']):.2f} s; "
              f"starved: {starved or 'none'}; server RSS max {num(ld['server_rss_max_mb']):.0f} MB, "
              f"workers {num(ld['workers_rss_max_mb']):.0f} MB", flush=True)
        for i, r in per.items():
            print(f"  session {i}: {r['changes']} changes, median {num(r['median_s']):.2f} s, "
                  f"max {num(r['max_s']):.2f} s, timeouts {r['timeouts']}, first table "
                  f"{num(r['first_table_s']):.1f} s, page errors {r['page_errors']}")
    finally:
        server.stop()
    return out


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--quick", action="store_true", help="30 s of load, 10 open/close sessions")
    ap.add_argument("--baseline", action="store_true", help="computations in server threads (no workers)")
    ap.add_argument("--plain", action="store_true",
                    help="the checkout's own defaults, no start-up precompute (run a copy of this script in an "
                         "older checkout to measure it)")
    ap.add_argument("--sessions", type=int, default=10)
    ap.add_argument("--duration", type=float, default=150.0, help="seconds of load")
    ap.add_argument("--open-close", type=int, default=30, help="sessions opened and closed for the memory check")
    ap.add_argument("--workers", type=int, default=None, help="worker processes (default: the app's default)")
    ap.add_argument("--timeout", type=float, default=60.0, help="a change without a new table after this is a timeout")
    ap.add_argument("--json", type=Path, default=None)
    args = ap.parse_args()
    if args.plain:
        args.baseline = "plain"
    if args.quick:
        args.duration = min(args.duration, 30.0)
        args.open_close = min(args.open_close, 10)
    out = asyncio.run(run(args))
    text = json.dumps(out, indent=1, default=float)
    print(text)
    if args.json:
        args.json.write_text(text)


if __name__ == "__main__":
    main()
