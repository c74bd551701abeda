"""Browser fixtures (tests marked ``browser``): the dashboard served by ``panel serve`` on a free
127.0.0.1 port in a subprocess, and Debian's Chromium driven by Playwright (TESTING.md)."""
import os
import signal
import socket
import subprocess
import sys
import time
import urllib.request
from contextlib import contextmanager
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
CHROMIUM = "/usr/bin/chromium"
CHROMIUM_ARGS = ["--headless", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
                 "--disable-background-networking", "--disable-component-update", "--disable-sync"]


#: pytest-xdist groups of the browser test files (the other browser files: "browser-page"): the
#: tests of the other tabs (lessons, map, response, identification; the lesson files also share the
#: lessons' comparisons, :func:`lesson_checks`), about half of the browser tests' time
BROWSER_TAB_FILES = {"test_lessons_browser.py", "test_lesson_run_browser.py", "test_map_browser.py",
                     "test_response_browser.py", "test_sysid_browser.py"}


def pytest_collection_modifyitems(config, items):
    """With pytest-xdist (``-n 2 --dist loadgroup``, .ci/run): the browser tests run in two groups,
    each in one worker, one test after another, so one served app and one Chromium per worker serve
    the group (the session fixtures below, on ports of their own); the two groups start first
    (the largest units) and the other tests fill both workers as they finish."""
    if not config.pluginmanager.hasplugin("xdist"):
        return
    for item in items:
        if item.get_closest_marker("browser") is not None:
            tabs = item.path.name in BROWSER_TAB_FILES
            item.add_marker(pytest.mark.xdist_group("browser-tabs" if tabs else "browser-page"))


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


@contextmanager
def served_app(setup: str = "app/warmup.py", log_name: str = "server", env: dict | None = None):
    """``with served_app() as url:`` the Dockerfile's start command, bound to 127.0.0.1 and a free
    port (a wildcard websocket origin with an explicit port is rejected, TESTING.md), with the
    server start-up script ``setup``; its output goes to tests/artifacts/<log_name>.log when that
    directory exists."""
    port = _free_port()
    cmd = [sys.executable, "-m", "panel", "serve", "app/main.py", "--address", "127.0.0.1", "--port", str(port),
           f"--allow-websocket-origin=127.0.0.1:{port}", "--setup", setup, "--liveness", "--num-procs", "1"]
    artifacts = ROOT / "tests" / "artifacts"
    log = open(artifacts / f"{log_name}.log", "w") if artifacts.is_dir() else subprocess.DEVNULL
    proc = subprocess.Popen(cmd, cwd=ROOT, stdout=log, stderr=subprocess.STDOUT, start_new_session=True,
                            env={**os.environ, **(env or {})})
    url = f"http://127.0.0.1:{port}/main"
    deadline = time.time() + 180
    try:
        while True:
            if proc.poll() is not None:
                raise RuntimeError(f"panel serve exited with code {proc.returncode}")
            try:
                urllib.request.urlopen(f"http://127.0.0.1:{port}/liveness", timeout=2)  # the Docker healthcheck
                break
            except OSError:
                if time.time() > deadline:
                    raise RuntimeError("panel serve did not answer within 180 s")
                time.sleep(0.3)
        yield url
    finally:
        os.killpg(proc.pid, signal.SIGTERM)
        try:
            proc.wait(timeout=15)
        except subprocess.TimeoutExpired:  # a loaded machine: the server's clean-up is not the test
            os.killpg(proc.pid, signal.SIGKILL)
            proc.wait(timeout=15)


@pytest.fixture(scope="session")
def app_url():
    """URL of the served app (:func:`served_app`; pytest-xdist: one log per worker process)."""
    worker = os.environ.get("PYTEST_XDIST_WORKER")
    with served_app(log_name=f"server-{worker}" if worker else "server") as url:
        yield url


@pytest.fixture
def browser_page(chromium):
    """``with browser_page(url, "name", ready=...) as (page, errors):`` the served dashboard in a new
    browser context (:func:`browser_helpers.open_page`: screenshot, closed context, no page errors)."""
    from browser_helpers import open_page
    return lambda url, name, **kw: open_page(chromium, url, name, **kw)


@pytest.fixture(scope="session")
def chromium():
    if not os.path.exists(CHROMIUM):
        pytest.skip("Debian chromium not installed (apt-get install chromium)")
    from playwright.sync_api import sync_playwright
    with sync_playwright() as p:
        browser = p.chromium.launch(executable_path=CHROMIUM, headless=True, args=CHROMIUM_ARGS)
        yield browser
        browser.close()


@pytest.fixture(scope="session")
def lesson_checks():
    """Every lesson's comparison (engine.lessons.check_lesson), computed once per test run: the
    lessons' engine tests and the Lessons browser test compare against the same values."""
    from engine.lessons import LESSONS, check_lesson
    return {x.id: check_lesson(x) for x in LESSONS}
