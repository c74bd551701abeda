"""Load benchmark of the served dashboard: a classroom of concurrent browser sessions.

Serves the app (``panel serve app/main.py`` in a subprocess, the Dockerfile's options, bound to
127.0.0.1 and a free port) and drives it with Debian's Chromium through Playwright (TESTING.md):

1. **Cold first page**: the first visitor's page, from navigation to a complete view (mode table,
   then the Campbell diagram with its sweep), after a fresh server start.
2. **Memory**: server RSS after that first session closed, and after 30 more sessions opened the
   default page, changed the wind speed once and closed (the server has discarded them).
3. **Load**: ``--sessions`` (10) sessions open their pages together (the time to each first table
   is reported, and the CPU seconds of the browsers, the server and its workers until all are
   open), then all change turbine controls (wind speed and shear exponent sliders by
   arrow-key presses, a random walk) for ``--duration`` seconds; each waits for its updated mode
   table, then pauses 1-3 s. Reports the median and 95th percentile of the time from the last key
   press of a change to the changed table, per-session counts (a session with a timed-out change
   or none at all is starved), the server's RSS (workers separately), the CPU seconds per change
   of the browsers, the server and its workers, each page's main-thread time, and the server's
   timing log (``ROTORMODES_TIMING``: queue waits and run times per task class, event-loop waits).

The table is watched inside each page (a MutationObserver), not polled from here: polling 20
times a second per page cost the ten browsers one of the machine's two cores.

``--baseline`` runs the same with ``ROTORMODES_WORKERS=0`` (computations in the server's threads,
as before the worker processes) and no start-up precompute. The machine is shared: compare the two
in one run; the browsers themselves use much of the CPU of a small machine.

Run: ``.venv/bin/python benchmarks/bench_load.py [--quick] [--baseline] [--sessions 10] [--duration 150]
[--workers N] [--browser-nice N]``;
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
from dataclasses import dataclass
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
CHROMIUM = "/usr/bin/chromium"
CHROMIUM_ARGS = ["--headless", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
                 "--disable-background-networking", "--disable-component-update", "--disable-sync"]
#: s without a connection after which the server discards a session: Bokeh's default, the
#: Dockerfile's. A session is built when its page is requested, before the page's websocket
#: connects: a shorter lifetime also discards the sessions of pages still loading, which the
#: server then builds a second time (with 2 s, every one of ten pages opened together was built twice)
SESSION_LIFETIME_S = 15
#: s between the server's looks for unused sessions
CHECK_UNUSED_S = 1
SESSION_OPTIONS = ["--check-unused-sessions", str(1000 * CHECK_UNUSED_S)]
#: s from the last discarded session to Panel's garbage collection (``panel.io.document.GC_DEBOUNCE``)
PANEL_GC_DELAY_S = 5
#: s to wait after closing pages until the server has discarded their sessions and freed them
DISCARD_WAIT_S = SESSION_LIFETIME_S + CHECK_UNUSED_S + PANEL_GC_DELAY_S + 2
FREQ = ".tabulator-cell[tabulator-field='frequency (Hz)']"
TABLE = ".tabulator-cell[tabulator-field='damping ratio (%)']"
#: slider title -> (low, high, step) of the random walk
CONTROLS = {"Wind speed": (6.0, 20.0, 0.1), "Wind shear exponent": (0.0, 0.3, 0.01)}
#: the controls' values on a new page
START_VALUES = {"Wind speed": 11.4, "Wind shear exponent": 0.0}


def browser_executable(nice: int) -> str:
    """Chromium, or a wrapper that starts it at nice value ``nice`` (its page processes inherit it)."""
    if not nice:
        return CHROMIUM
    wrapper = ROOT / "tests" / "artifacts" / f"chromium_nice{nice}.sh"
    wrapper.parent.mkdir(parents=True, exist_ok=True)
    wrapper.write_text(f'#!/bin/sh\nexec nice -n {int(nice)} {CHROMIUM} "$@"\n')
    wrapper.chmod(0o755)
    return str(wrapper)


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


def cpu_seconds(pid: int) -> float:
    """User + system CPU seconds of process ``pid`` so far (NaN if it is gone)."""
    try:
        fields = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()
        return (int(fields[11]) + int(fields[12])) / os.sysconf("SC_CLK_TCK")
    except (OSError, IndexError, ValueError):
        return float("nan")


def descendants(pid: int) -> list:
    out, todo = [], [pid]
    while todo:
        kids = children(todo.pop())
        out += kids
        todo += kids
    return out


def find_process(marker: str) -> int | None:
    """The process whose command line holds ``marker``."""
    for p in Path("/proc").iterdir():
        if p.name.isdigit():
            try:
                if marker.encode() in p.joinpath("cmdline").read_bytes():
                    return int(p.name)
            except OSError:
                continue
    return None


class CpuMeter:
    """CPU seconds per class (browser, server, workers) between :meth:`start` and the last
    :meth:`sample`, per process, so processes that end in between still count up to their last sample."""

    def __init__(self, server_pid: int, browser_pid: int | None):
        self.server_pid, self.browser_pid = server_pid, browser_pid
        self.first: dict = {}
        self.last: dict = {}

    def _classes(self) -> dict:
        out = {self.server_pid: "server"}
        out.update({p: "workers" for p in children(self.server_pid)})
        if self.browser_pid:
            out.update({p: "browser" for p in [self.browser_pid, *descendants(self.browser_pid)]})
        return out

    def sample(self, start: bool = False):
        for pid, cls in self._classes().items():
            t = cpu_seconds(pid)
            if t == t:
                if start:
                    self.first[pid] = (cls, t)
                self.first.setdefault(pid, (cls, 0.0))
                self.last[pid] = (cls, t)

    def start(self):
        self.first, self.last = {}, {}
        self.sample(start=True)

    def totals(self) -> dict:
        out = {"browser": 0.0, "server": 0.0, "workers": 0.0}
        for pid, (cls, t) in self.last.items():
            out[cls] += t - self.first[pid][1]
        return out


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
        env = dict(os.environ, OMP_NUM_THREADS="1", OPENBLAS_NUM_THREADS="1", PYTHONPATH=str(ROOT),
                   ROTORMODES_TIMING="1")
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


#: In-page watcher of the mode table (installed in every page before its scripts run). The table
#: is rendered inside Bokeh's shadow roots, so the cells are found by a walk over the open shadow
#: roots. A change is seen by MutationObservers on those roots (a re-scan every second catches a table
#: that was re-created), so waiting costs the page nothing while nothing happens. Polling the
#: page from here instead (20 locator round trips per second and session) kept one of the two
#: cores busy in the ten browsers with nothing else happening (measured: 0.04 cores idle, 1.0
#: polled), which is the benchmark's own load, not the dashboard's.
WATCHER_JS = """
(() => {
  const FREQ = "%s", TABLE = "%s";
  function roots(root, out) {
    out.push(root);
    for (const el of root.querySelectorAll("*")) if (el.shadowRoot) roots(el.shadowRoot, out);
    return out;
  }
  function cells(sel, all) { const out = []; for (const r of all) out.push(...r.querySelectorAll(sel)); return out; }
  function text(all) {  // the mode table's damping and frequency cells in the roots ``all``
    const freq = cells(FREQ, all);
    if (!freq.length) return "";
    return cells(TABLE, all).map(c => c.innerText).join("|") + "#" + freq.map(c => c.innerText).join("|");
  }
  window.__rmTableText = () => text(roots(document, []));
  window.__rmModelTable = () => {  // the mode table as the page's Bokeh models hold it (diagnostics)
    const out = [];
    for (const doc of (window.Bokeh ? window.Bokeh.documents : [])) {
      for (const m of doc._all_models.values()) {
        const src = m.source, data = src && src.data;
        if (!data || !(data instanceof Map ? data.has("frequency (Hz)") : "frequency (Hz)" in data)) continue;
        const col = data instanceof Map ? data.get("frequency (Hz)") : data["frequency (Hz)"];
        out.push(m.type + ":" + Array.from(col).slice(0, 6).map(v => Number(v).toFixed(5)).join(","));
      }
    }
    return out.join(" / ");
  };
  const SHOWN = ["operating point:", "wind shear exponent:"];
  function shownItems(all) {  // the "Operating state" list: what the shown result is for
    const out = [];
    for (const r of all) for (const li of r.querySelectorAll("li")) {
      const t = li.textContent.trim();
      if (SHOWN.some(p => t.startsWith(p))) out.push(t);
    }
    return out;
  }
  window.__rmShown = () => shownItems(roots(document, [])).join("; ");
  // resolves true once the mode table differs from ``before`` (not empty) and, if ``shown`` is
  // given, the operating state lists each of its lines' beginnings: the table is the result for
  // the slider values, not a late result of an earlier change
  window.__rmWaitTable = (before, timeoutMs, shown) => new Promise(resolve => {
    const observers = [];
    let done = false;
    function finish(ok) {
      if (done) return;
      done = true;
      observers.forEach(o => o.disconnect());
      clearInterval(rescan); clearTimeout(timer);
      resolve(ok);
    }
    let watched = [];  // the shadow roots that hold the table or the operating state
    function check() {
      const t = text(watched);
      if (t === "" || t === before) return;
      if (shown) {
        const items = shownItems(watched);
        if (!shown.every(s => items.some(i => i.startsWith(s)))) return;
      }
      finish(true);
    }
    function observe() {
      observers.forEach(o => o.disconnect());
      observers.length = 0;
      watched = roots(document, []).filter(r => r.querySelector(".tabulator") || shownItems([r]).length);
      for (const r of watched) {
        const o = new MutationObserver(check);
        o.observe(r, {subtree: true, childList: true, characterData: true});
        observers.push(o);
      }
    }
    const rescan = setInterval(() => { observe(); check(); }, 1000);
    const timer = setTimeout(() => finish(false), timeoutMs);
    observe(); check();
  });
})();
""" % (FREQ.replace('"', '\\"'), TABLE.replace('"', '\\"'))


async def table_text(page) -> str:
    try:
        return await page.evaluate("window.__rmTableText ? window.__rmTableText() : ''")
    except Exception:
        return ""


async def model_table(page) -> str:
    try:
        return await page.evaluate("window.__rmModelTable ? window.__rmModelTable() : ''")
    except Exception as exc:
        return f"error {exc}"


async def shown_state(page) -> str:
    try:
        return await page.evaluate("window.__rmShown ? window.__rmShown() : ''")
    except Exception as exc:
        return f"error {exc}"


def shown_lines(values: dict) -> list:
    """The beginnings of the operating-state lines of a result for the control ``values``."""
    return [f"operating point: {values['Wind speed']:.2f} m/s",
            f"wind shear exponent: {values['Wind shear exponent']:.2f}"]


async def slider_values(page, fallback: dict) -> dict:
    """The controls' values as their sliders show them (``fallback`` for one not read)."""
    out = dict(fallback)
    for name in CONTROLS:
        try:
            out[name] = float((await slider_title(page, name)).rsplit(":", 1)[1])
        except (IndexError, ValueError):
            pass
    return out


@dataclass
class Wait:
    """A wait for the mode table: ``answered`` within the time, else the last ``error`` if the
    page could not be asked."""

    answered: bool
    error: str | None = None


async def wait_table(page, before: str, timeout: float, shown: list | None = None) -> Wait:
    """Whether, within ``timeout``, the page's mode table differs from ``before`` (and is not
    empty) and its operating state begins with the lines ``shown`` (if given). A wait whose
    promise Chromium collected ("Resulting promise was garbage collected": the promise of
    Playwright's own wrapper is held weakly), or whose page was replaced while it was asked (a
    page just navigated to), is started again for the time left."""
    until = time.monotonic() + timeout
    while True:
        try:
            return Wait(bool(await page.evaluate("([b, t, s]) => window.__rmWaitTable(b, t, s)",
                                                 [before, 1000 * max(until - time.monotonic(), 0.0), shown])))
        except Exception as exc:
            error = f"{type(exc).__name__}: {exc}"[:300]
            retried = "garbage collected" in str(exc) or "context was destroyed" in str(exc)  # a new page
            if not retried or time.monotonic() >= until:
                return Wait(False, error)


async def open_session(browser, url: str, timeout: float = 120.0, campbell: bool = True):
    """A new page; returns (context, page, seconds to the table, seconds to the Campbell sweep, errors)."""
    context = await browser.new_context(viewport={"width": 1600, "height": 1300})
    await context.add_init_script(WATCHER_JS)
    page = await context.new_page()
    errors = []
    page.on("pageerror", lambda exc: errors.append(str(exc)))
    page.on("console", lambda m: errors.append("console: " + m.text[:300]) if m.type == "error" else None)
    t0 = time.perf_counter()
    await page.goto(url, timeout=1000 * timeout, wait_until="commit")
    first = await wait_table(page, "", timeout)
    t_table = time.perf_counter() - t0 if first.answered else float("nan")
    if not first.answered:  # why, among the page's errors
        errors.append(f"first table not shown: {first.error or 'timed out'}")
    t_sweep = float("nan")
    if campbell:
        try:
            await page.get_by_text("Campbell sweep:").first.wait_for(state="visible", timeout=1000 * timeout)
            t_sweep = time.perf_counter() - t0
        except Exception:
            pass
    return context, page, t_table, t_sweep, errors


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


async def slider_title(page, name: str) -> str:
    """The title (with its value) of the slider whose title starts with ``name``."""
    try:
        titles = await page.locator(".bk-slider-title").all_inner_texts()
    except Exception:
        return ""
    return next((t.strip() for t in titles if t.strip().lower().startswith(name.lower())), "")


@dataclass
class Change:
    """One change's answer: whether it was ``answered`` within the time, the s ``waited`` from the
    last key press, the control ``values`` the sliders then showed and, to tell why a change was
    not answered, the wait's ``error``, the table shown before the presses and when they ended
    (epoch s, to find them in the server's log)."""

    answered: bool
    waited: float
    values: dict
    error: str | None
    pressed_at: float
    table_before: str

    @property
    def latency(self) -> float | None:
        """Seconds from the last key press to the answer (None if there was none in time)."""
        return self.waited if self.answered else None


async def change(page, handle, presses: int, key: str, timeout: float, values: dict = START_VALUES) -> Change:
    """Press ``key`` ``presses`` times on ``handle``; time from the last press to the changed table
    of the result for the values the sliders then show (``values`` where one is not read).
    Not only a changed table: with the presses of one change reaching the server seconds apart,
    the table changed first with an earlier, late result, and the next change then started from
    values the page did not show yet (such a change can end where the table already is)."""
    before = await table_text(page)
    await handle.focus()
    for _ in range(presses):
        await handle.press(key)
    t0, pressed_at = time.perf_counter(), time.time()
    shown = await slider_values(page, values)
    wait = await wait_table(page, before, timeout, shown_lines(shown))
    return Change(wait.answered, time.perf_counter() - t0, shown, wait.error, pressed_at, before)


async def _main_thread_seconds(cdp) -> float:
    metrics = (await cdp.send("Performance.getMetrics"))["metrics"]
    return next(m["value"] for m in metrics if m["name"] == "TaskDuration")


async def session_loop(browser, url: str, index: int, duration: float, stats: dict, timeout: float,
                       opened: asyncio.Barrier | None = None, on_all_open=None):
    rng = random.Random(index)
    record = {"timeouts": 0, "first_table_s": None, "errors": [], "changes": []}
    stats[index] = record
    context, page, t_table, _, errors = await open_session(browser, url, campbell=False)
    record["first_table_s"] = t_table
    handles = await slider_handles(page)
    record["controls"] = sorted(handles)
    record["failures"] = []
    values = dict(START_VALUES)
    cdp = await page.context.new_cdp_session(page)  # the page's main-thread time (Performance metrics)
    await cdp.send("Performance.enable")
    if opened is not None:  # every session changes controls only once all pages are open
        if await opened.wait() == 0 and on_all_open is not None:
            on_all_open()
    busy0 = await _main_thread_seconds(cdp)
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
            values[name] = round(values[name] + (1 if up else -1) * presses * step, 6)
            title_before = await slider_title(page, name)
            try:
                answer = await change(page, handles[name], presses, "ArrowRight" if up else "ArrowLeft", timeout,
                                      values)
            except Exception as exc:  # the browser did not take the key presses in time
                record["failures"].append(f"{type(exc).__name__}: {str(exc).splitlines()[0]}")
                await asyncio.sleep(1.0)
                continue
            if not answer.answered:  # what the page showed then, to tell why
                record["timeouts"] += 1
                record.setdefault("timeout_details", []).append(
                    {"control": name, "presses": presses, "up": up, "walk_value": round(values[name], 4),
                     "slider_before": title_before, "slider_after": await slider_title(page, name),
                     "pressed_epoch": answer.pressed_at, "waited": answer.waited, "error": answer.error,
                     "dom_before": answer.table_before[:200],
                     "dom_after": (await table_text(page))[:200], "model_after": (await model_table(page))[:300],
                     "shown_after": await shown_state(page)})
            else:
                record["changes"].append({"control": name, "presses": presses, "latency_s": answer.latency,
                                          "walk_value": round(values[name], 4),
                                          "at_s": round(time.monotonic() - until + duration, 1)})
            values = dict(answer.values)  # the walk goes on from what the sliders show
            await asyncio.sleep(rng.uniform(1.0, 3.0))
        record["main_thread_s"] = await _main_thread_seconds(cdp) - busy0
    finally:
        record["errors"] = errors
        await context.close()


def change_summary(changes: list) -> dict:
    """Median and 95th percentile of the latencies per control and per number of key presses."""
    groups: dict = {}
    for c in changes:
        groups.setdefault(c["control"], []).append(c["latency_s"])
        groups.setdefault("1 press" if c["presses"] == 1 else "2-5 presses", []).append(c["latency_s"])
    return {k: {"n": len(v), "median_s": statistics.median(v), "p95_s": pct(v, 0.95)}
            for k, v in sorted(groups.items())}


def timing_summary(log_path: Path, since: float) -> dict:
    """Medians and 95th percentiles of the server's timing log (app/timing.py) after ``since``
    (epoch s): scheduler queue wait and run time per task class, a result's wait for its
    session's event loop, a point's time from request to applied."""
    groups: dict = {}
    for line in log_path.read_text(errors="replace").splitlines():
        parts = line.split()
        if len(parts) < 3 or parts[1] != "timing":
            continue
        try:
            if float(parts[0]) < since:
                continue
        except ValueError:
            continue
        fields = dict(p.split("=", 1) for p in parts[2:] if "=" in p)
        if parts[2] == "task" and "dropped" in parts:
            groups.setdefault(f"task {fields.get('kind')} dropped (superseded while running) run", []).append(
                float(fields["run"]))
            if "after_cancel" in fields:  # from the cancellation to the worker's answer
                groups.setdefault(f"task {fields.get('kind')} dropped: after its cancellation", []).append(
                    float(fields["after_cancel"]))
        elif parts[2] == "task":
            name = f"{fields.get('kind')} ({fields.get('worker')})"
            for k in ("wait", "run"):
                groups.setdefault(f"task {name} {k}", []).append(float(fields[k]))
        elif parts[2] == "deliver":
            for k in ("wait", "run"):
                groups.setdefault(f"deliver {k}", []).append(float(fields[k]))
        elif parts[2] == "point":
            groups.setdefault("point requested->applied", []).append(float(fields["requested->applied"]))
            groups.setdefault("point apply", []).append(float(fields["apply"]))
    return {k: {"n": len(v), "median_s": statistics.median(v), "p95_s": pct(v, 0.95)}
            for k, v in sorted(groups.items())}


def num(x) -> float:
    return float("nan") if x is None else float(x)


def pct(values, q):
    if not values:
        return float("nan")
    v = sorted(values)
    return v[min(len(v) - 1, int(round(q * (len(v) - 1))))]


async def run(args) -> dict:
    from playwright.async_api import async_playwright
    commit = subprocess.run(["git", "rev-parse", "--short", "HEAD"], cwd=ROOT, capture_output=True, text=True)
    out = {"baseline": args.baseline, "browser_nice": args.browser_nice, "commit": commit.stdout.strip()}
    (ROOT / "tests" / "artifacts").mkdir(parents=True, exist_ok=True)  # git-ignored
    suffix = "_" + str(args.baseline) if args.baseline else ""
    log_path = ROOT / "tests" / "artifacts" / f"bench_load_server{suffix}.log"
    server = Server(args.baseline, args.workers, log_path)
    out["server_start_s"] = server.start_seconds
    mode = "workers" if not args.baseline else "plain" if args.baseline == "plain" else "baseline: threads"
    print(f"server up in {server.start_seconds:.1f} s ({mode}), {server.url}", flush=True)
    try:
        async with async_playwright() as p:
            marker = f"--rotormodes-bench={server.port}"  # finds the browser's processes
            browser = await p.chromium.launch(executable_path=browser_executable(args.browser_nice), headless=True,
                                              args=[*CHROMIUM_ARGS, marker])
            # 1. cold first page
            context, page, t_table, t_sweep, errors = await open_session(browser, server.url)
            out["cold_first_page"] = {"table_s": t_table, "campbell_s": t_sweep, "page_errors": errors}
            print(f"cold first page: mode table {t_table:.2f} s, Campbell sweep {t_sweep:.2f} s", flush=True)
            await context.close()
            await asyncio.sleep(DISCARD_WAIT_S)  # the server discards the closed session
            out["rss_after_first_session"] = server.rss()
            # 2. 30 sessions opened, one change each, closed
            t0 = time.perf_counter()
            handles_found = 0
            for k in range(args.open_close):
                context, page, _, _, _ = await open_session(browser, server.url, campbell=False)
                handles = await slider_handles(page)
                if "Wind speed" in handles:
                    handles_found += 1
                    await change(page, handles["Wind speed"], 1 + k % 5, "ArrowRight" if k % 2 else "ArrowLeft", 60)
                await context.close()
            await asyncio.sleep(DISCARD_WAIT_S)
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

            meter = CpuMeter(server.proc.pid, find_process(marker))
            opening = CpuMeter(server.proc.pid, find_process(marker))   # while the pages open
            opening.start()
            load_start = [time.time()]

            def all_open():
                load_start[0] = time.time()
                opening.sample()
                meter.start()

            async def sample():
                while running[0]:
                    rss_samples.append(server.rss())
                    meter.sample()
                    await asyncio.sleep(1.0)

            sampler = asyncio.create_task(sample())
            barrier = asyncio.Barrier(args.sessions)
            await asyncio.gather(*(session_loop(browser, server.url, i, args.duration, stats, args.timeout,
                                                barrier, all_open)
                                   for i in range(args.sessions)))
            running[0] = False
            await sampler
            await browser.close()
        for r in stats.values():
            r["latencies"] = [c["latency_s"] for c in r["changes"]]
        lat = [x for r in stats.values() for x in r["latencies"]]
        per = {i: {"changes": len(r["latencies"]), "timeouts": r["timeouts"],
                   "median_s": statistics.median(r["latencies"]) if r["latencies"] else None,
                   "max_s": max(r["latencies"]) if r["latencies"] else None,
                   "first_table_s": r["first_table_s"], "page_errors": len(r["errors"]),
                   "main_thread_s": r.get("main_thread_s"), "page_error_texts": r["errors"][:5],
                   "controls": r.get("controls", []), "browser_failures": r.get("failures", []),
                   "timeout_details": r.get("timeout_details", []), "changes_detail": r["changes"]}
               for i, r in stats.items()}
        starved = [i for i, r in per.items() if r["changes"] == 0 or r["timeouts"] > 0]
        out["load"] = {"sessions": args.sessions, "duration_s": args.duration, "changes": len(lat),
                       "median_s": statistics.median(lat) if lat else None, "p95_s": pct(lat, 0.95),
                       "max_s": max(lat) if lat else None, "starved": starved, "per_session": per,
                       "server_rss_max_mb": max((s["server_mb"] for s in rss_samples), default=None),
                       "workers_rss_max_mb": max((s["children_mb"] for s in rss_samples), default=None)}
        ld = out["load"]
        ld["by_change"] = change_summary([c for r in stats.values() for c in r["changes"]])
        ld["server_timing"] = timing_summary(log_path, load_start[0])
        ld["cpu_s"] = meter.totals()
        ld["cpu_s_per_change"] = {k: v / max(1, len(lat)) for k, v in ld["cpu_s"].items()}
        ld["first_table_s"] = {"median": statistics.median([r["first_table_s"] for r in per.values()]),
                               "max": max(r["first_table_s"] for r in per.values())}
        ld["cpu_s_opening"] = opening.totals()
        print(f"load: {args.sessions} sessions x {args.duration:.0f} s: {ld['changes']} changes, median "
              f"{num(ld['median_s']):.2f} s, p95 {num(ld['p95_s']):.2f} s, max {num(ld['max_s']):.2f} s; "
              f"starved: {starved or 'none'}; server RSS max {num(ld['server_rss_max_mb']):.0f} MB, "
              f"workers {num(ld['workers_rss_max_mb']):.0f} MB", flush=True)
        print(f"  {args.sessions} pages opened together: first table median {ld['first_table_s']['median']:.1f} s, "
              f"max {ld['first_table_s']['max']:.1f} s (CPU s until all were open: " +
              ", ".join(f"{k} {v:.1f}" for k, v in ld["cpu_s_opening"].items()) +
              "); CPU s per change while changing: " +
              ", ".join(f"{k} {v:.2f}" for k, v in ld["cpu_s_per_change"].items()))
        for k, v in ld["by_change"].items():
            print(f"  {k}: n {v['n']}, median {num(v['median_s']):.2f} s, p95 {num(v['p95_s']):.2f} s")
        for k, v in ld["server_timing"].items():
            print(f"  server {k}: n {v['n']}, median {v['median_s']:.3f} s, p95 {v['p95_s']:.3f} s")
        for i, r in per.items():
            print(f"  session {i}: {r['changes']} changes, median {num(r['median_s']):.2f} s, "
                  f"max {num(r['max_s']):.2f} s, timeouts {r['timeouts']}, first table "
                  f"{num(r['first_table_s']):.1f} s, page errors {r['page_errors']}, browser main thread "
                  f"{num(r['main_thread_s']):.1f} s")
            for t in r["timeout_details"]:
                print(f"    timed out: {t['presses']} x {'up' if t['up'] else 'down'} on {t['control']} "
                      f"(walk {t['walk_value']}), slider {t['slider_before']!r} -> {t['slider_after']!r}")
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
    ap.add_argument("--browser-nice", type=int, default=0,
                    help="run the browsers at this nice value: the server and its interactive workers first, as "
                         "when the browsers are the students' own machines (default 0: equal priority)")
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
