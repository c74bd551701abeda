"""Campbell diagrams from OpenFAST linearisations at several operating points.

One set of ``.lin`` files per operating point (one wind speed or rotor speed, several azimuths).
A directory is split into sets by OpenFAST's file naming ``<case>.<k>.lin`` (``ws03.0.13.lin`` is
azimuth step 13 of case ``ws03.0``), or given as one sub-directory per operating point. Each set is
analysed (:func:`engine.models.openfast_lin.modes.lin_modes`) and the modes are tracked across the operating
points by mode-shape similarity with the engine's tracker (:func:`engine.sweep.campbell.track_modes`).
Points are ordered by wind speed when every file gives one, else by rotor speed.
"""
from __future__ import annotations

import math
import os
import re
from dataclasses import dataclass, field
from typing import Callable, Optional, Sequence


from engine.modal.results import ModalResult
from engine.sweep.campbell import CampbellResult, tracked_campbell
from engine.sweep.runner import sweep
from engine.core.validation import InputError, require
from engine.models.openfast_lin.lin_set import LinSet, load_lin_set
from engine.models.openfast_lin.modes import lin_modes

__all__ = ["group_lin_files", "lin_campbell", "LinSetPoint"]

_CASE_RE = re.compile(r"^(.*)\.(\d+)\.lin$", re.IGNORECASE)


def group_lin_files(directory) -> list:
    """Lists of paths, one per operating point, from a directory (see module docstring)."""
    d = os.fspath(directory)
    require(os.path.isdir(d), f"--lin-dir {d!r} is not a directory")
    subdirs = sorted(os.path.join(d, n) for n in os.listdir(d) if os.path.isdir(os.path.join(d, n)))
    groups = []
    for sd in subdirs:
        files = sorted(os.path.join(sd, n) for n in os.listdir(sd) if n.lower().endswith(".lin"))
        if files:
            groups.append(files)
    cases = {}
    for n in sorted(os.listdir(d)):
        if not n.lower().endswith(".lin") or not os.path.isfile(os.path.join(d, n)):
            continue
        m = _CASE_RE.match(n)
        cases.setdefault(m.group(1) if m else n, []).append(os.path.join(d, n))
    groups += list(cases.values())
    require(bool(groups), f"directory {d!r} contains no .lin files (directly or in sub-directories)")
    return groups


@dataclass(frozen=True)
class LinSetPoint:
    """Picklable sweep point: the modes of one :class:`LinSet` (:func:`lin_modes`), cut to
    ``|j| <= max_harmonic`` in the worker when given."""

    method: str = "mbc-average"
    fit_harmonics: Optional[int] = None
    options: dict = field(default_factory=dict)
    max_harmonic: Optional[int] = None

    def __call__(self, linset: LinSet) -> ModalResult:
        result = lin_modes(linset, self.method, fit_harmonics=self.fit_harmonics, **self.options)
        return result if self.max_harmonic is None else result.compact(self.max_harmonic)


def lin_campbell(sets: Sequence, method: str = "mbc-average", fit_harmonics=None, *, executor=None,
                 max_in_flight: Optional[int] = None, progress: Optional[Callable] = None,
                 should_stop: Optional[Callable] = None, **options) -> CampbellResult:
    """Tracked modes over operating points; ``sets`` are :class:`LinSet` objects or path lists, or a
    directory (:func:`group_lin_files`). The points run through :func:`engine.sweep.runner.sweep`
    (``executor``, ``max_in_flight``, ``progress``, ``should_stop`` as there)."""
    if isinstance(sets, (str, os.PathLike)):
        sets = group_lin_files(sets)
    linsets = [s if isinstance(s, LinSet) else load_lin_set(s) for s in sets]
    require(len(linsets) >= 1, "a Campbell diagram needs at least one operating point")
    ref = linsets[0]
    for s in linsets[1:]:
        if s.layout.state_names != ref.layout.state_names:
            raise InputError(f"operating points {s.paths[0]} and {ref.paths[0]} have different state lists "
                             f"({s.n_states} vs {ref.n_states} states); a Campbell diagram needs one model")
    by_wind = (all(math.isfinite(s.wind_speed) for s in linsets)
               and len({round(s.wind_speed, 6) for s in linsets}) == len(linsets))
    key = (lambda s: s.wind_speed) if by_wind else (lambda s: s.rotor_speed)
    linsets.sort(key=key)
    point = LinSetPoint(method, fit_harmonics, dict(options))
    results = sweep(point, linsets, executor, max_in_flight, progress, should_stop)
    # whirl names from rotating points where there are any
    return tracked_campbell(results, method, "wind_speed" if by_wind else "rotor_speed", [key(s) for s in linsets],
                            model="openfast", label_fallback=[s.is_standstill for s in linsets])
