"""Picklable jobs for the runner and scheduler tests (tests/app/test_runners*.py): worker processes
import them by module name, which test modules (imported by pytest's importlib mode) lack."""
import os
import time
from dataclasses import dataclass


def pid_job(should_stop, progress):
    return os.getpid()


@dataclass(frozen=True)
class Value:
    """Returns ``value``; with ``marker``, first creates that file (proof that it started)."""

    value: object
    marker: str = ""

    def __call__(self, should_stop=None, progress=None):
        if self.marker:
            open(self.marker, "w").close()
        return self.value


@dataclass(frozen=True)
class Sleep:
    """Sleeps ``seconds`` without polling ``should_stop`` (a computation that cannot stop); returns
    ``(value, pid, start, end)`` (monotonic clock of the machine)."""

    seconds: float
    value: object = None
    marker: str = ""

    def __call__(self, should_stop=None, progress=None):
        start = time.monotonic()
        if self.marker:
            open(self.marker, "w").close()
        time.sleep(self.seconds)
        return (self.value, os.getpid(), start, time.monotonic())


@dataclass(frozen=True)
class Stages:
    """Reports progress 0.25, 0.5, 0.75, 1 with pauses, then returns ``value``."""

    value: object
    pause: float = 0.15

    def __call__(self, should_stop, progress):
        for k in range(1, 5):
            time.sleep(self.pause)
            progress(k / 4)
        return self.value


@dataclass(frozen=True)
class Cached:
    """A job whose outcome the server already has (``cached()``): no worker runs it."""

    value: object
    marker: str

    def __call__(self, should_stop=None, progress=None):
        open(self.marker, "w").close()
        return "computed"

    def cached(self):
        return self.value


@dataclass(frozen=True)
class Fails:
    """Raises in the worker; ``failed(message)`` gives the outcome to show."""

    def __call__(self, should_stop=None, progress=None):
        raise ValueError("rotor_speed must be > 0")

    def failed(self, message):
        return "failed: " + message


def timed_point(label, seconds):
    """A sweep point: ``(label, pid, start, end)``."""
    return Sleep(seconds, label)()


@dataclass(frozen=True)
class Shareable(Sleep):
    """A :class:`Sleep` that is a pure function of its fields (it has a ``cached`` hook, with
    nothing cached): equal jobs of several sessions are computed once."""

    def cached(self):
        return None


@dataclass(frozen=True)
class Computing:
    """Computes for ``seconds`` in Python without ever asking ``should_stop`` (a long stage of
    an engine computation); writes ``marker`` when it starts and ``done_marker`` if it reaches its
    end."""

    seconds: float
    marker: str
    done_marker: str

    def __call__(self, should_stop=None, progress=None):
        open(self.marker, "w").close()
        end = time.monotonic() + self.seconds
        x = 0.0
        while time.monotonic() < end:
            x += sum(range(1000)) * 1e-9
        open(self.done_marker, "w").close()
        return x


@dataclass(frozen=True)
class Busy(Computing):
    """:class:`Computing`, declared interruptible (as an engine point is)."""

    interruptible = True


@dataclass(frozen=True)
class Settings:
    """The worker's warning filters and numpy's error handling (what a job may leave changed)."""

    def __call__(self, should_stop=None, progress=None):
        import warnings

        import numpy as np
        return len(warnings.filters), tuple(warnings.filters[:1]), np.geterr()


@dataclass(frozen=True)
class BusyChangingSettings(Busy):
    """:class:`Busy` after changing the warning filters and numpy's error handling without
    restoring them (as an interruption inside ``warnings.catch_warnings`` or ``np.errstate``
    leaves them)."""

    def __call__(self, should_stop=None, progress=None):
        import warnings

        import numpy as np
        warnings.simplefilter("ignore")
        np.seterr(all="ignore")
        return super().__call__(should_stop, progress)
