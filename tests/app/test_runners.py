"""The served dashboard's scheduling without a browser: computations in worker processes (not the
server's), cancellation of superseded work, fairness between sessions, fallbacks and hooks.

Assertions are about order and identity (which process, what was delivered, what started), never
about durations."""
import os
import threading
import time

import pytest
from runner_jobs import (Busy, BusyChangingSettings, Cached, Computing, Fails, Settings, Sleep, Stages, Value, pid_job,
                         timed_point)

from app.runners import ProcessRunner
from app.scheduler import SWEEP, Scheduler


def wait_for(predicate, timeout=30.0):
    deadline = time.time() + timeout
    while time.time() < deadline:
        if predicate():
            return True
        time.sleep(0.01)
    raise AssertionError("condition not met within %.0f s" % timeout)


@pytest.fixture
def scheduler():
    s = Scheduler(1, max_queued=4, cancel_grace=0.3, warm_up=None)
    yield s
    s.shutdown()


def runner_of(scheduler, delivered):
    return ProcessRunner(scheduler, deliver=lambda cb: cb()), delivered


def test_points_run_in_a_worker_process_not_the_server(scheduler):
    delivered = []
    runner = ProcessRunner(scheduler, deliver=lambda cb: cb())
    runner.submit("point", pid_job, delivered.append)
    wait_for(lambda: delivered)
    assert delivered[0] != os.getpid()
    assert delivered[0] in scheduler.worker_pids()
    runner.shutdown()


def test_superseded_results_are_never_delivered_and_queued_ones_never_start(scheduler, tmp_path):
    delivered = []
    runner = ProcessRunner(scheduler, deliver=lambda cb: cb())
    running, queued = tmp_path / "running", tmp_path / "queued"
    runner.submit("point", Sleep(1.5, "old", marker=str(running)), delivered.append)
    wait_for(running.exists)  # the old job runs in the only worker
    runner.submit("point", Value("queued", marker=str(queued)), delivered.append)
    runner.submit("point", Value("newest"), delivered.append)
    wait_for(lambda: delivered)
    time.sleep(0.2)
    assert delivered == ["newest"]
    assert not queued.exists()  # superseded while queued: never started
    # the old job could not stop: its worker was terminated after the grace time and replaced
    assert scheduler.stats["terminated"] == 1
    runner.submit("point", pid_job, delivered.append)
    wait_for(lambda: len(delivered) == 2)
    assert delivered[1] in scheduler.worker_pids()
    runner.shutdown()


def test_a_cancelled_short_job_is_dropped_and_its_worker_kept(tmp_path):
    s = Scheduler(1, cancel_grace=float("inf"), warm_up=None)
    try:
        delivered = []
        runner = ProcessRunner(s, deliver=lambda cb: cb())
        started = tmp_path / "started"
        pids = s.worker_pids()
        runner.submit("point", Sleep(0.3, "old", marker=str(started)), delivered.append)
        wait_for(started.exists)
        runner.submit("point", Value("new"), delivered.append)
        wait_for(lambda: delivered)
        assert delivered == ["new"] and s.stats["dropped"] == 1 and s.stats["terminated"] == 0
        assert s.worker_pids() == pids
    finally:
        s.shutdown()


@pytest.fixture
def patient():
    """(scheduler, runner, delivered): one worker that is never terminated for a cancelled task,
    and a session whose results are appended to ``delivered`` (skipped without a stop signal)."""
    from app.scheduler import STOP_SIGNAL

    if STOP_SIGNAL is None:
        pytest.skip("no SIGUSR1 on this platform")
    s = Scheduler(1, cancel_grace=float("inf"), warm_up=None)
    delivered = []
    runner = ProcessRunner(s, deliver=lambda cb: cb())
    yield s, runner, delivered
    s.shutdown()


def test_a_superseded_interruptible_job_stops_where_it_is_and_its_worker_is_kept(patient, tmp_path):
    """An interruptible job (an engine point) that never asks should_stop is stopped by the stop
    signal: it does not reach its end (60 s of computing), the newer point is delivered by the
    same worker, nothing is terminated, and the worker goes on with later tasks."""
    from app.jobs import PointJob

    assert PointJob.interruptible and not getattr(Sleep, "interruptible", False)
    s, runner, delivered = patient
    started, finished = tmp_path / "started", tmp_path / "finished"
    pids = s.worker_pids()
    runner.submit("point", Busy(60.0, str(started), str(finished)), delivered.append)
    wait_for(started.exists)
    runner.submit("point", Value("new"), delivered.append)
    wait_for(lambda: delivered, timeout=20.0)  # far less than the old job's 60 s
    assert delivered == ["new"] and not finished.exists()
    assert s.stats["dropped"] == 1 and s.stats["terminated"] == 0 and s.worker_pids() == pids
    runner.submit("point", pid_job, delivered.append)
    wait_for(lambda: len(delivered) == 2)
    assert delivered[1] == pids[0]


def test_an_interrupted_job_leaves_its_worker_s_warning_and_error_settings_as_they_were(patient, tmp_path):
    """A job stopped inside its changes to the process-wide warning filters or numpy's error
    handling (here: made and never undone) does not pass them on to the worker's next job."""
    s, runner, delivered = patient
    runner.submit("point", Settings(), delivered.append)
    wait_for(lambda: delivered)
    before = delivered.pop()
    assert before[2]["invalid"] != "ignore"
    started, finished = tmp_path / "started", tmp_path / "finished"
    runner.submit("point", BusyChangingSettings(60.0, str(started), str(finished)), delivered.append)
    wait_for(started.exists)
    runner.submit("point", Settings(), delivered.append)  # supersedes it, in the same worker
    wait_for(lambda: delivered, timeout=20.0)
    assert delivered == [before] and not finished.exists() and s.stats["dropped"] == 1


def test_a_stop_signal_outside_an_interruptible_job_changes_nothing(patient, tmp_path):
    """The stop signal reaches a worker that is idle, or runs a job that is not interruptible (it
    then ends as it would): the worker carries on and the job's result is delivered."""
    from app.scheduler import STOP_SIGNAL

    s, runner, delivered = patient
    runner.submit("point", pid_job, delivered.append)
    wait_for(lambda: delivered)  # the worker is ready (its handler is installed before that)
    pid = delivered.pop()
    os.kill(pid, STOP_SIGNAL)  # idle
    started = tmp_path / "started"
    runner.submit("point", Sleep(0.5, "slept", marker=str(started)), delivered.append)
    wait_for(started.exists)
    os.kill(pid, STOP_SIGNAL)  # a job that is not interruptible: its own stop flag is not raised
    wait_for(lambda: delivered)
    assert delivered[0][0] == "slept" and s.worker_pids() == [pid] and s.stats["crashed"] == 0


def test_another_sessions_point_waits_for_at_most_one_sweep_point(scheduler, tmp_path):
    a, b = ProcessRunner(scheduler, deliver=lambda cb: cb()), ProcessRunner(scheduler, deliver=lambda cb: cb())
    executor = a.executor("sweep")
    sweep = [executor.submit(timed_point, f"sweep-{k}", 0.3) for k in range(4)]
    wait_for(lambda: scheduler.stats["started"] >= 1)
    delivered = []
    b.submit("point", Sleep(0.05, "b-point"), delivered.append)
    wait_for(lambda: delivered)
    results = [f.result(120) for f in sweep]
    b_start = delivered[0][2]
    started_before = [r for r in results if r[2] < b_start]
    # B's point started as soon as the worker finished the sweep point it was running
    assert len(started_before) == 1
    assert all(r[3] <= b_start + 1e-3 for r in started_before)
    a.shutdown()
    b.shutdown()


def test_sweeps_of_two_sessions_take_turns(scheduler):
    a, b = ProcessRunner(scheduler, deliver=lambda cb: cb()), ProcessRunner(scheduler, deliver=lambda cb: cb())
    fa = [a.executor().submit(timed_point, f"a{k}", 0.05) for k in range(3)]
    fb = [b.executor().submit(timed_point, f"b{k}", 0.05) for k in range(3)]
    order = [r[0] for r in sorted((f.result(30) for f in fa + fb), key=lambda r: r[2])]
    assert order == ["a0", "b0", "a1", "b1", "a2", "b2"]  # one point of each session in turn
    a.shutdown()
    b.shutdown()


def test_queue_limit_per_session(scheduler):
    runner = ProcessRunner(scheduler, deliver=lambda cb: cb())
    sid = runner.sid
    runner.executor().submit(timed_point, "running", 0.5)
    wait_for(lambda: scheduler.stats["started"] >= 1)
    for k in range(scheduler.max_queued):
        scheduler.submit(sid, "sweep", 0, timed_point, (f"q{k}", 0.01), priority=SWEEP)
    assert scheduler.queued(sid) == scheduler.max_queued
    blocked = threading.Event()

    def one_more():
        runner.executor().submit(timed_point, "extra", 0.01)
        blocked.set()

    threading.Thread(target=one_more, daemon=True).start()
    time.sleep(0.1)
    assert not blocked.is_set() and scheduler.queued(sid) == scheduler.max_queued  # waits for room
    wait_for(blocked.is_set)
    runner.shutdown()


def test_progress_from_the_worker_and_failure_hook(scheduler):
    delivered, fractions = [], []
    runner = ProcessRunner(scheduler, deliver=lambda cb: cb(), progress_interval=0.0)
    runner.submit("point", Stages("done"), delivered.append, fractions.append)
    wait_for(lambda: delivered)
    assert delivered == ["done"] and fractions and fractions[-1] == 1.0 and fractions == sorted(fractions)
    runner.submit("other", Fails(), delivered.append)
    wait_for(lambda: len(delivered) == 2)
    assert delivered[1].startswith("failed: ValueError: rotor_speed must be > 0")
    runner.shutdown()


def test_cached_and_unpicklable_jobs(scheduler, tmp_path, caplog):
    delivered = []
    runner = ProcessRunner(scheduler, deliver=lambda cb: cb())
    marker = tmp_path / "computed"
    runner.submit("point", Cached("from cache", str(marker)), delivered.append)
    assert delivered == ["from cache"] and not marker.exists()
    here = os.getpid()
    with caplog.at_level("WARNING", logger="rotormodes.runners"):
        runner.submit("sysid", lambda stop, progress: ("thread", os.getpid()), delivered.append)  # a closure
        wait_for(lambda: len(delivered) == 2)
    assert delivered[1] == ("thread", here)
    assert "cannot be sent to a worker process" in caplog.text
    runner.shutdown()


def test_closed_session_is_forgotten(scheduler, tmp_path):
    delivered = []
    runner = ProcessRunner(scheduler, deliver=lambda cb: cb())
    other = ProcessRunner(scheduler, deliver=lambda cb: cb())
    marker = tmp_path / "queued"
    other.submit("point", Sleep(0.3, "other"), delivered.append)
    runner.submit("point", Value("never", marker=str(marker)), delivered.append)
    for k in range(3):
        runner.executor().submit(timed_point, f"p{k}", 0.01)
    n = scheduler.sessions
    runner.shutdown()
    assert scheduler.sessions == n - 1 and scheduler.queued(runner.sid) == 0
    wait_for(lambda: delivered)
    time.sleep(0.2)
    assert [d[0] for d in delivered] == ["other"] and not marker.exists()
    other.shutdown()


def test_dashboard_state_computes_in_workers_like_in_process():
    """The modal-analysis state on a served session's runner: the single point and the sweep's
    points run in a worker (with the default warm-up) and give the in-process numbers."""
    import numpy as np

    from app.state import AppState, clear_caches
    scheduler = Scheduler(1, warm_up=None)
    try:
        runner = ProcessRunner(scheduler, deliver=lambda cb: cb())
        settings = dict(model="flapwise", method="floquet", sweep_points=4,
                        settings={"rotor_speed_rpm": 12.0, "blade_stiffness_factors_1": 1.1})
        clear_caches()
        served = AppState(runner=runner, sweep_executor=runner.executor(), sweep_in_flight=2, **settings)
        wait_for(lambda: not served.point_running and not served.sweep_running, 60)
        assert scheduler.stats["completed"] >= 1 + 2 * 4  # the point, the sweep and its isotropic reference
        clear_caches()
        local = AppState(**settings)
        np.testing.assert_allclose([m.eigenvalue for m in served.result.modes],
                                   [m.eigenvalue for m in local.result.modes], rtol=1e-12)
        np.testing.assert_allclose(served.campbell.eigenvalues, local.campbell.eigenvalues, rtol=1e-12)
        assert served.reference is not None and served.campbell_reference is not None
        runner.shutdown()
    finally:
        scheduler.shutdown()


def test_equal_jobs_of_two_sessions_are_computed_once(scheduler):
    from runner_jobs import Shareable
    a, b = ProcessRunner(scheduler, deliver=lambda cb: cb()), ProcessRunner(scheduler, deliver=lambda cb: cb())
    got_a, got_b = [], []
    a.submit("point", Shareable(0.3, "same"), got_a.append)
    b.submit("point", Shareable(0.3, "same"), got_b.append)
    wait_for(lambda: got_a and got_b)
    assert got_a == got_b and scheduler.stats["started"] == 1
    # the session that submitted it moves on: the other one still gets it (computed again for it)
    a.submit("point", Shareable(0.3, "x"), got_a.append)
    b.submit("point", Shareable(0.3, "x"), got_b.append)  # joins a's task
    a.submit("point", Value("a-newest"), got_a.append)  # cancels a's task
    wait_for(lambda: len(got_b) == 2 and len(got_a) == 2, 30)
    assert got_b[1][0] == "x" and got_a[1] == "a-newest"
    a.shutdown()
    b.shutdown()


def _process_priority(pid: int) -> tuple:
    """(scheduling policy, nice value) of process ``pid``."""
    return os.sched_getscheduler(pid), os.getpriority(os.PRIO_PROCESS, pid)


def test_background_workers_run_only_sweep_points_at_idle_priority():
    s = Scheduler(1, warm_up=None, background_workers=2)
    try:
        interactive, background = s.worker_pids(background=False), s.worker_pids(background=True)
        assert len(interactive) == 1 and len(background) == 2 and not set(interactive) & set(background)
        sid = s.open_session()
        points = [s.submit(sid, "point", 0, os.getpid) for _ in range(4)]
        sweep = [s.submit(sid, "sweep", 0, os.getpid, priority=SWEEP) for _ in range(6)]
        assert {f.result(120) for f in points} == set(interactive)  # points never in a background worker
        ran = {f.result(120) for f in sweep}
        assert ran <= set(background)  # sweep points only there
        for pid in ran:  # the idle policy, or failing that the lowest nice value (set before "ready")
            policy, nice = _process_priority(pid)
            assert policy == os.SCHED_IDLE or nice == 19
        assert _process_priority(interactive[0]) == (os.SCHED_OTHER, os.getpriority(os.PRIO_PROCESS, 0))
    finally:
        s.shutdown()


def test_worker_nice_lowers_the_single_point_workers_only():
    """The server's event loop gets a core before a computation: the single-point workers run
    ``worker_nice`` above the server's nice value, a replacement too; background workers idle."""
    own = os.getpriority(os.PRIO_PROCESS, 0)
    s = Scheduler(1, warm_up=None, background_workers=1, cancel_grace=0.0, worker_nice=5)
    try:
        sid = s.open_session()
        (interactive,), (background,) = s.worker_pids(background=False), s.worker_pids(background=True)
        assert s.submit(sid, "point", 0, os.getpid).result(60) == interactive  # ready: its priority is set
        assert s.submit(sid, "sweep", 0, os.getpid, priority=SWEEP).result(60) == background
        assert _process_priority(interactive) == (os.SCHED_OTHER, min(own + 5, 19))
        policy, nice = _process_priority(background)
        assert policy == os.SCHED_IDLE or nice == 19
        s.submit(sid, "point", 1, time.sleep, (60,))
        wait_for(lambda: s.stats["started"] == 3, 30)
        s.cancel(sid, "point", 2)  # terminated at once (no grace): a new worker replaces it
        wait_for(lambda: s.worker_pids(background=False) != [interactive], 30)
        (replacement,) = s.worker_pids(background=False)
        assert s.submit(sid, "point", 2, os.getpid).result(60) == replacement
        assert _process_priority(replacement) == (os.SCHED_OTHER, min(own + 5, 19))
    finally:
        s.shutdown()


def test_without_background_workers_the_workers_run_sweep_points_after_single_points():
    s = Scheduler(1, warm_up=None)
    try:
        sid = s.open_session()
        sweep = s.submit(sid, "sweep", 0, os.getpid, priority=SWEEP)
        assert sweep.result(30) == s.worker_pids()[0]
        assert s.worker_pids(background=True) == []
    finally:
        s.shutdown()


def test_a_background_worker_is_never_terminated_for_a_cancelled_point_and_keeps_its_class_when_replaced():
    s = Scheduler(1, warm_up=None, background_workers=1, cancel_grace=0.0)
    try:
        sid = s.open_session()
        old = s.worker_pids(background=True)
        s.submit(sid, "sweep", 1, time.sleep, (1.0,), priority=SWEEP)
        wait_for(lambda: s.stats["started"] == 1)
        s.cancel(sid, "sweep", 2)  # no grace, but a background worker finishes and is kept
        assert s.submit(sid, "sweep", 2, os.getpid, priority=SWEEP).result(120) == old[0]
        assert s.stats["terminated"] == 0 and s.stats["dropped"] == 1
        os.kill(old[0], 9)  # a crashed background worker is replaced by another background worker
        wait_for(lambda: s.worker_pids(background=True) != old)
        new = s.worker_pids(background=True)[0]
        assert s.submit(sid, "sweep", 2, os.getpid, priority=SWEEP).result(120) == new
        policy, nice = _process_priority(new)
        assert policy == os.SCHED_IDLE or nice == 19
    finally:
        s.shutdown()


def test_a_debounced_point_replaced_within_its_delay_never_starts(tmp_path):
    s = Scheduler(1, warm_up=None)
    try:
        delivered = []
        runner = ProcessRunner(s, deliver=lambda cb: cb(), debounce={"point": 0.5})
        first, second = tmp_path / "first", tmp_path / "second"
        runner.submit("point", Value("first", marker=str(first)), delivered.append)
        runner.submit("point", Value("second", marker=str(second)), delivered.append)  # the next key press
        runner.submit("point", Value("last"), delivered.append)
        wait_for(lambda: delivered)
        assert delivered == ["last"] and not first.exists() and not second.exists()
        assert s.stats["started"] == 1
        runner.submit("sweep-less", Value("other kind"), delivered.append)  # other kinds start at once
        wait_for(lambda: len(delivered) == 2)
        assert delivered[1] == "other kind"
    finally:
        s.shutdown()


def test_a_superseded_sweep_point_is_interrupted_in_its_background_worker(tmp_path):
    """A session's sweep points go to the workers declared interruptible: cancelled, a long one
    stops where it is (its end is never reached) and the same background worker, not terminated,
    takes the next sweep's point."""
    from app.runners import SessionExecutor
    from app.scheduler import STOP_SIGNAL, Interruptible

    if STOP_SIGNAL is None:
        pytest.skip("no SIGUSR1 on this platform")
    s = Scheduler(1, warm_up=None, background_workers=1, cancel_grace=float("inf"))
    try:
        runner = ProcessRunner(s, deliver=lambda cb: cb())
        executor = SessionExecutor(runner)
        pid = s.submit(runner.sid, "sweep", 0, os.getpid, priority=SWEEP).result(120)  # the worker is ready
        started, finished = tmp_path / "started", tmp_path / "finished"
        assert not getattr(Computing, "interruptible", False)  # the executor declares it so
        executor.submit(Computing(60.0, str(started), str(finished)))
        wait_for(started.exists)
        s.cancel(runner.sid, "sweep", runner.current("sweep") + 1)
        assert s.submit(runner.sid, "sweep", runner.current("sweep") + 1, os.getpid, priority=SWEEP).result(20) == pid
        assert not finished.exists() and s.stats["terminated"] == 0 and s.stats["dropped"] == 1
        assert Interruptible(os.getpid).interruptible and Interruptible(abs)(-2) == 2
        runner.shutdown()
    finally:
        s.shutdown()
