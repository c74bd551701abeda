"""Timing log of the served dashboard (no panel): where a slider step's time goes.

``ROTORMODES_TIMING=1`` in the server's environment writes one line per event to stderr:
a task's queue wait and run time in the scheduler, the wait of a result for its session's event
loop, and a point's time from request to applied. Off by default (nothing is formatted then).
"""
from __future__ import annotations

import logging
import os
import sys

__all__ = ["timing_log"]

timing_log = logging.getLogger("rotormodes.timing")

if os.environ.get("ROTORMODES_TIMING", "").strip() not in ("", "0"):
    _handler = logging.StreamHandler(sys.stderr)
    _handler.setFormatter(logging.Formatter("%(created).3f timing %(message)s"))
    timing_log.addHandler(_handler)
    timing_log.setLevel(logging.INFO)
    timing_log.propagate = False
