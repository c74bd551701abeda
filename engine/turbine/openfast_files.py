"""Reader for OpenFAST-format ``value  Name  - description`` input files (ElastoDyn and its blade
and tower files).

Why a hand-written reader: the PyPI package ``openfast-io`` (5.0.0, tried) reads these files by
line position and assumes the current 5-column blade table; on the NREL 5-MW blade file shipped here
(6 columns, with ``PitchAxis``) it silently returns the pitch-axis column as structural twist and the
twist as mass density, and it reports no file/line on malformed values. This reader finds every
field by name, reads tables by their column headers, and raises :class:`InputError` naming the file,
the line and the field.
"""
from __future__ import annotations

import math
import re
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..validation import InputError

__all__ = ["OpenFastFile", "read_openfast_file"]

_SECTION = re.compile(r"^\s*-{3,}")


@dataclass(frozen=True)
class _Entry:
    value: str
    line: int  # 1-based


class OpenFastFile:
    """Parsed OpenFAST input file: named scalar fields and the raw lines for tables.

    Parameters
    ----------
    path : pathlib.Path
        File that was read (used in error messages).
    lines : list of str
        The file's lines.
    """

    def __init__(self, path: Path, lines: list):
        self.path = Path(path)
        self.lines = lines
        self._fields: dict = {}
        for i, raw in enumerate(lines, start=1):
            if _SECTION.match(raw) or not raw.strip():
                continue
            tokens = _split(raw)
            if len(tokens) < 2:
                continue
            name = tokens[1]
            # field names look like identifiers, possibly with an index: PreCone(1), BldFile(2)
            if re.fullmatch(r"[A-Za-z_][A-Za-z0-9_]*(\(\d+\))?", name) and name not in self._fields:
                self._fields[name] = _Entry(tokens[0], i)

    # ---------------------------------------------------------------------------------------------
    def _where(self, line: int) -> str:
        return f"{self.path.name}, line {line}"

    def _entry(self, name: str) -> _Entry:
        if name not in self._fields:
            raise InputError(f"{self.path.name}: required field {name!r} not found")
        return self._fields[name]

    def has(self, name: str) -> bool:
        return name in self._fields

    def float(self, name: str, low: float = -math.inf, high: float = math.inf) -> float:
        """Field ``name`` as a finite float in ``[low, high]``."""
        e = self._entry(name)
        try:
            v = float(e.value.rstrip(","))
        except ValueError:
            raise InputError(f"{self._where(e.line)}: field {name}: expected a number, got {e.value!r}") from None
        if not math.isfinite(v) or not (low <= v <= high):
            raise InputError(f"{self._where(e.line)}: field {name}: must be a finite number in "
                             f"[{low:g}, {high:g}], got {e.value!r}")
        return v

    def int(self, name: str, low: int = 1) -> int:
        e = self._entry(name)
        try:
            v = int(e.value)
        except ValueError:
            raise InputError(f"{self._where(e.line)}: field {name}: expected an integer, got {e.value!r}") from None
        if v < low:
            raise InputError(f"{self._where(e.line)}: field {name}: must be >= {low}, got {v}")
        return v

    def bool(self, name: str) -> bool:
        e = self._entry(name)
        v = e.value.strip('"').lower()
        if v in ("true", "t"):
            return True
        if v in ("false", "f"):
            return False
        raise InputError(f"{self._where(e.line)}: field {name}: expected True or False, got {e.value!r}")

    def string(self, name: str) -> str:
        return self._entry(name).value.strip('"').strip("'")

    def line_of(self, name: str) -> int:
        return self._entry(name).line

    def table(self, section_title: str, n_rows: int, columns: tuple) -> dict:
        """Numeric table following the section line containing ``section_title``.

        The section line is followed by a header line of column names, a units line and
        ``n_rows`` rows. Returns ``{column: array}`` for the requested ``columns`` (found by name in
        the header, so extra or reordered columns are handled).
        """
        start = None
        for i, raw in enumerate(self.lines):
            if _SECTION.match(raw) and section_title.lower() in raw.lower():
                start = i
                break
        if start is None:
            raise InputError(f"{self.path.name}: section {section_title!r} not found")
        if start + 3 + n_rows > len(self.lines):
            raise InputError(f"{self._where(start + 1)}: table {section_title!r} needs {n_rows} rows, "
                             f"file ends after {max(0, len(self.lines) - start - 3)}")
        header = self.lines[start + 1].split()
        index = {}
        for c in columns:
            if c not in header:
                raise InputError(f"{self._where(start + 2)}: table {section_title!r}: column {c!r} not "
                                 f"found in header {header}")
            index[c] = header.index(c)
        data = np.empty((n_rows, len(columns)))
        for r in range(n_rows):
            lineno = start + 4 + r
            tokens = self.lines[lineno - 1].split()
            if len(tokens) < len(header):
                raise InputError(f"{self._where(lineno)}: table {section_title!r}: expected {len(header)} "
                                 f"columns ({' '.join(header)}), got {len(tokens)}")
            for k, c in enumerate(columns):
                tok = tokens[index[c]]
                try:
                    v = float(tok)
                except ValueError:
                    v = math.nan
                if not math.isfinite(v):
                    raise InputError(f"{self._where(lineno)}: field {c} (row {r + 1}): expected a finite "
                                     f"number, got {tok!r}")
                data[r, k] = v
        return {c: data[:, k].copy() for k, c in enumerate(columns)}


def _split(line: str) -> list:
    """Split on whitespace, keeping quoted strings whole."""
    return [m.group(0) for m in re.finditer(r'"[^"]*"|\'[^\']*\'|\S+', line)]


def read_openfast_file(path) -> OpenFastFile:
    """Read an OpenFAST input file; missing or unreadable files raise :class:`InputError`."""
    p = Path(path)
    try:
        text = p.read_text(encoding="utf-8", errors="replace")
    except OSError as exc:
        raise InputError(f"cannot read turbine input file {str(p)!r}: {exc.strerror}") from None
    return OpenFastFile(p, text.splitlines())
