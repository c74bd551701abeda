"""Reader for OpenFAST's line-oriented text input format, with located errors.

OpenFAST input files (AeroDyn, InflowWind, airfoil tables) hold one parameter per line as
``VALUE  KEY  - description`` and numeric tables after a count parameter. This module finds values
by key and reads tables, and every failure raises :class:`engine.validation.InputError` naming the
file, the 1-based line number and the field.

Why not ``openfast-io``: its readers depend on fixed line positions for each file version, report
malformed values as bare Python exceptions without the file and line, and pull in a large
dependency tree; the four small formats needed here are read in ~100 lines with precise errors.
"""
from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Optional

import numpy as np

from engine.validation import InputError

__all__ = ["FastTextFile"]

_TRUE = {"true", "t"}
_FALSE = {"false", "f"}


def _strip_quotes(token: str) -> str:
    if len(token) >= 2 and token[0] == token[-1] and token[0] in "\"'":
        return token[1:-1]
    return token


@dataclass(frozen=True)
class FastTextFile:
    """The lines of one OpenFAST-format text file.

    Attributes
    ----------
    path : Path
        File the lines come from (used in error messages).
    lines : tuple of str
        Raw lines without line terminators.
    """

    path: Path
    lines: tuple

    @classmethod
    def read(cls, path) -> "FastTextFile":
        """Read ``path``; a missing or unreadable file raises :class:`InputError`."""
        p = Path(path)
        try:
            text = p.read_text(encoding="utf-8", errors="replace")
        except OSError as exc:
            raise InputError(f"{p}: cannot read file ({exc.strerror or exc})") from None
        return cls(path=p, lines=tuple(text.splitlines()))

    # ------------------------------------------------------------------------------------------
    def error(self, line_index: Optional[int], field: str, message: str) -> InputError:
        """An :class:`InputError` ``"<file>, line <n>, field <field>: <message>"``."""
        where = f"{self.path}" + (f", line {line_index + 1}" if line_index is not None else "")
        return InputError(f"{where}, field {field}: {message}")

    def find(self, key: str, start: int = 0) -> int:
        """Index of the first line at or after ``start`` whose second token is ``key``."""
        k = key.lower()
        for i in range(start, len(self.lines)):
            tokens = self.lines[i].split()
            if len(tokens) >= 2 and tokens[1].lower() == k:
                return i
        raise self.error(None, key, "parameter not found")

    def raw(self, key: str, start: int = 0) -> tuple:
        """``(token, line_index)`` of the value of ``key`` (quotes removed)."""
        i = self.find(key, start)
        return _strip_quotes(self.lines[i].split()[0]), i

    def number(self, key: str, default: Optional[float] = None, start: int = 0,
               low: float = -np.inf, high: float = np.inf) -> float:
        """Numeric value of ``key``; ``"default"`` gives ``default`` (if one is allowed)."""
        token, i = self.raw(key, start)
        if token.lower() == "default":
            if default is None:
                raise self.error(i, key, "\"default\" is not allowed here; give a number")
            return float(default)
        try:
            value = float(token)
        except ValueError:
            raise self.error(i, key, f"expected a number, got {token!r}") from None
        if not np.isfinite(value) or not (low <= value <= high):
            raise self.error(i, key, f"must be a finite number in [{low:g}, {high:g}], got {token!r}")
        return value

    def integer(self, key: str, start: int = 0, low: int = 0, high: int = 10**6) -> int:
        """Integer value of ``key`` in ``[low, high]``."""
        token, i = self.raw(key, start)
        try:
            value = int(token)
        except ValueError:
            raise self.error(i, key, f"expected an integer, got {token!r}") from None
        if not (low <= value <= high):
            raise self.error(i, key, f"must be in [{low}, {high}], got {value}")
        return value

    def flag(self, key: str, start: int = 0) -> bool:
        """Boolean value of ``key`` (True/False)."""
        token, i = self.raw(key, start)
        t = token.lower()
        if t in _TRUE:
            return True
        if t in _FALSE:
            return False
        raise self.error(i, key, f"expected True or False, got {token!r}")

    def string(self, key: str, start: int = 0) -> str:
        return self.raw(key, start)[0]

    def table(self, first_line: int, n_rows: int, columns: tuple, table_name: str,
              skip_comments: bool = True) -> tuple:
        """Read ``n_rows`` numeric rows of ``len(columns)`` leading numbers from ``first_line`` on.

        Blank lines and (if ``skip_comments``) lines starting with ``!`` before and between rows are
        skipped. Returns ``(array of shape (n_rows, n_cols), line indices)``. Extra trailing tokens
        on a row are ignored (OpenFAST allows comments there).
        """
        n_cols = len(columns)
        rows, where = [], []
        i = first_line
        while len(rows) < n_rows:
            if i >= len(self.lines):
                raise self.error(None, table_name,
                                 f"table ends after {len(rows)} of {n_rows} rows (end of file)")
            line = self.lines[i].strip()
            if not line or (skip_comments and line.startswith("!")):
                i += 1
                continue
            tokens = line.split()
            if len(tokens) < n_cols:
                raise self.error(i, f"{table_name} row {len(rows) + 1}",
                                 f"expected {n_cols} numbers ({', '.join(columns)}), got {len(tokens)}")
            values = []
            for name, tok in zip(columns, tokens[:n_cols]):
                try:
                    v = float(tok)
                except ValueError:
                    raise self.error(i, f"{table_name} row {len(rows) + 1} column {name}",
                                     f"expected a number, got {tok!r}") from None
                if not np.isfinite(v):
                    raise self.error(i, f"{table_name} row {len(rows) + 1} column {name}",
                                     f"must be finite, got {tok!r}")
                values.append(v)
            rows.append(values)
            where.append(i)
            i += 1
        return np.array(rows, dtype=float).reshape(n_rows, n_cols), tuple(where)
