"""Uploaded OpenFAST linearisation files as a source of the dashboard (no panel).

The user uploads ``.lin`` files; :func:`parse_uploads` parses them in memory (no file is written)
with :func:`engine.models.openfast_lin.parse_lin_text`, groups them into operating points by OpenFAST's
naming ``<case>.<k>.lin`` (``ws03.0.13.lin`` is azimuth step 13 of case ``ws03.0``) and checks each
group with :func:`engine.models.openfast_lin.lin_set_from_files`. The result, an :class:`LinUpload`, belongs
to one session (``AppState.upload``): the registry entry ``openfast`` is shared, but it only
analyses the ``source`` its session passes, and the caches are keyed by a digest of the file
contents, so one session's files never appear in another's.

Methods: ``mbc-average`` (OpenFAST's convention: MBC3 per file, averaged over azimuth) and
``floquet`` (periodic fit of A(psi) over the azimuths, then the engine's Floquet analysis).
A Campbell diagram needs several operating points; with one set the page shows that point only.
"""
from __future__ import annotations

import hashlib
import math
import re
import warnings
from dataclasses import dataclass, field

import numpy as np

from engine.core.units import rad_s_to_rpm
from engine.core.validation import InputError, require
from engine.io.lin_file import MAX_LIN_FILE_BYTES
from engine.models.openfast_lin import lin_modes, lin_set_from_files, parse_lin_text

from .sweep import MAX_HARMONIC, SWEEP_HARMONIC, SweepPlan

__all__ = ["LinUpload", "parse_uploads", "upload_point", "upload_sweep_plan", "MAX_UPLOAD_FILE_BYTES",
           "MAX_UPLOAD_TOTAL_BYTES", "MAX_UPLOAD_FILES", "SINGLE_SET_NOTE", "NO_UPLOAD"]

#: per-file limit (the browser sends the files over the websocket, whose default limit is 20 MiB)
MAX_UPLOAD_FILE_BYTES = min(MAX_LIN_FILE_BYTES, 10 * 1024 * 1024)
#: limit of one upload: the browser sends the files base64-encoded (4 bytes per 3) in one websocket
#: message, so 14 MiB of files make about 18.7 MiB, within the default 20 MiB (app.upload_guard)
MAX_UPLOAD_TOTAL_BYTES = 14 * 1024 * 1024
MAX_UPLOAD_FILES = 200

SINGLE_SET_NOTE = ("One operating point uploaded: a Campbell diagram needs linearisations at several wind or "
                   "rotor speeds, so only the operating point is shown.")

_CASE_RE = re.compile(r"^(.*)\.(\d+)\.lin$", re.IGNORECASE)


@dataclass(frozen=True, eq=False)
class LinUpload:
    """Linearisation sets uploaded by one session, sorted by wind speed (else rotor speed).

    Attributes
    ----------
    sets : tuple of engine.models.openfast_lin.LinSet
    names : tuple of str
        Case name of each set (file name without ``.<k>.lin``).
    key : str
        SHA-256 of the uploaded names and contents (cache key).
    parameter : str
        ``wind_speed`` when every set gives a distinct wind speed, else ``rotor_speed``.
    """

    sets: tuple
    names: tuple
    key: str
    parameter: str = "wind_speed"
    warnings: tuple = field(default=())

    def point_titles(self) -> list:
        out = []
        for name, s in zip(self.names, self.sets):
            ws = f"{s.wind_speed:g} m/s, " if math.isfinite(s.wind_speed) else ""
            out.append(f"{name}: {ws}{rad_s_to_rpm(s.rotor_speed):.2f} rpm, {s.n_files} file(s)")
        return out


def parse_uploads(files) -> LinUpload:
    """Parse uploaded ``(name, bytes)`` pairs into operating-point sets.

    Raises InputError naming the file (and line, from the parser) for files that are too large,
    not text, malformed or that do not belong together.
    """
    files = list(files)
    require(len(files) >= 1, "no .lin files uploaded")
    require(len(files) <= MAX_UPLOAD_FILES, f"at most {MAX_UPLOAD_FILES} files per upload, got {len(files)}")
    total = sum(len(b) for _, b in files)
    require(total <= MAX_UPLOAD_TOTAL_BYTES,
            f"the upload is {total / 1e6:.1f} MB; the limit is {MAX_UPLOAD_TOTAL_BYTES / 1e6:.0f} MB in total")
    digest = hashlib.sha256()
    groups: dict = {}
    for name, data in sorted(files, key=lambda f: f[0]):
        name = str(name)
        if len(data) > MAX_UPLOAD_FILE_BYTES:
            raise InputError(f"{name}: file is {len(data)} bytes, more than the upload limit of "
                             f"{MAX_UPLOAD_FILE_BYTES} bytes")
        if not name.lower().endswith(".lin"):
            raise InputError(f"{name}: not a .lin file (OpenFAST linearisation files end in .lin)")
        try:
            text = bytes(data).decode("utf-8")
        except UnicodeDecodeError:
            raise InputError(f"{name}: not a text file (invalid UTF-8); expected an OpenFAST .lin file") from None
        digest.update(name.encode() + b"\0" + bytes(data) + b"\0")
        m = _CASE_RE.match(name)
        groups.setdefault(m.group(1) if m else name, []).append(parse_lin_text(text, name))
    sets = [(case, lin_set_from_files(lins)) for case, lins in groups.items()]
    ref = sets[0][1]
    for case, s in sets[1:]:
        if s.layout.state_names != ref.layout.state_names:
            raise InputError(f"operating points {sets[0][0]} and {case} have different state lists ({ref.n_states} "
                             f"vs {s.n_states} states); upload the files of one model")
    winds = [s.wind_speed for _, s in sets]
    by_wind = all(math.isfinite(w) for w in winds) and len({round(w, 6) for w in winds}) == len(winds)
    sets.sort(key=lambda cs: cs[1].wind_speed if by_wind else cs[1].rotor_speed)
    return LinUpload(sets=tuple(s for _, s in sets), names=tuple(c for c, _ in sets), key=digest.hexdigest(),
                     parameter="wind_speed" if by_wind else "rotor_speed",
                     warnings=tuple(w for _, s in sets for w in s.warnings))


def _analyze_set(linset, method: str, max_harmonic: int = MAX_HARMONIC):
    """Modes of one set; the azimuth-fit warnings come back as text."""
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        result = lin_modes(linset, method)
    notes = tuple(dict.fromkeys(str(w.message) for w in caught))
    return result.compact(max_harmonic), notes


@dataclass(frozen=True)
class LinSetPoint:
    """Picklable sweep point: set number ``index`` of ``sets`` analysed with ``method``."""

    sets: tuple
    method: str

    def __call__(self, index: int):
        return _analyze_set(self.sets[int(index)], self.method, SWEEP_HARMONIC)[0]


NO_UPLOAD = ("no OpenFAST linearisation files uploaded yet: choose .lin files (one set per operating point, "
             "all azimuths) with the upload button")


def _source(source) -> LinUpload:
    if not isinstance(source, LinUpload):
        raise InputError(NO_UPLOAD)
    return source


def upload_point(upload, k: int, method: str):
    """Modes of uploaded set ``k``: ``(result, details, wind_speed)``; ``details`` (label -> text)
    lists the files, the operating point, the azimuths and the fit warnings."""
    up = _source(upload)
    require(0 <= k < len(up.sets), f"operating point {k} not uploaded (0 to {len(up.sets) - 1})")
    s = up.sets[k]
    result, notes = _analyze_set(s, method)
    details = {"files": ", ".join(f.path for f in s.files),
               "operating point": (f"{s.wind_speed:g} m/s, " if math.isfinite(s.wind_speed) else "")
               + f"{rad_s_to_rpm(s.rotor_speed):.3f} rpm ({s.rotor_speed:.4f} rad/s)",
               "azimuths": ", ".join(f"{math.degrees(a):.1f}" for a in s.azimuths) + " deg (OpenFAST: 0 = blade 1 up)",
               "states": f"{s.n_states}"}
    natural = getattr(result.diagnostics, "natural_frequencies_hz", ())
    if natural:
        details["OpenFAST natural frequencies"] = ", ".join(f"{f:.3f}" for f in natural[:8]) + " Hz ..."
    for i, n in enumerate(notes + tuple(s.warnings)):
        details[f"note {i + 1}"] = n
    return result, details, s.wind_speed


def upload_sweep_plan(upload, method: str) -> SweepPlan:
    """The Campbell sweep over the uploaded operating points (InputError :data:`SINGLE_SET_NOTE`
    with one set)."""
    up = _source(upload)
    if len(up.sets) < 2:
        raise InputError(SINGLE_SET_NOTE)
    values = np.array([s.wind_speed if up.parameter == "wind_speed" else s.rotor_speed for s in up.sets])
    return SweepPlan(LinSetPoint(up.sets, method), tuple(range(len(up.sets))), values, up.parameter)
