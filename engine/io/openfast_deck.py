"""Reader for OpenFAST's line-oriented text input format, with located errors.

OpenFAST input files (ElastoDyn and its blade and tower files; AeroDyn, airfoil tables, InflowWind)
hold one parameter per line as ``VALUE  KEY  - description`` and numeric tables either after a
count parameter or after a ``---- SECTION ----`` line with column headers. :class:`OpenFastFile`
finds values by key (case-insensitive, first match at or after a start line) and reads both kinds
of table; every failure raises :class:`engine.core.validation.InputError` naming the file, the 1-based
line number and the field.

Why a hand-written reader: the PyPI package ``openfast-io`` (5.0.0, tried) reads these files by
line position for each file version and assumes the current 5-column blade table; on the NREL 5-MW
blade file shipped here (6 columns, with ``PitchAxis``) it silently returns the pitch-axis column as
structural twist and the twist as mass density, and it reports malformed values as bare Python
exceptions without file or line.
"""
from __future__ import annotations

import dataclasses
import math
import re
from dataclasses import dataclass
from pathlib import Path
from typing import Optional

import numpy as np

from engine.core.validation import InputError
from engine.io.archive_path import as_input_path

__all__ = ["OpenFastFile", "read_openfast_file", "read_text_capped", "MessageFormat", "NAME_COLON_FORMAT",
           "PATH_COMMA_FORMAT", "MAX_INPUT_FILE_BYTES"]

#: largest OpenFAST input file read (bytes): the largest file of a turbine deck (an airfoil file
#: with several tables, a blade file with hundreds of stations) is well below 1 MB
MAX_INPUT_FILE_BYTES = 8 * 2 ** 20

_SECTION = re.compile(r"^\s*-{3,}")
_TOKEN = re.compile(r'"[^"]*"|\'[^\']*\'|\S+')  # whitespace-separated, quoted strings kept whole
_TRUE = {"true", "t"}
_FALSE = {"false", "f"}


@dataclass(frozen=True)
class MessageFormat:
    """How an error names its place: templates filled with ``where`` (file, then ``, line N`` when
    known), ``field``, ``message``, ``path`` and ``reason``.

    Two formats exist because the structural and the aerodynamic loaders were written separately
    and their tests pin the punctuation of each; both carry the same information.
    """

    full_path: bool  # name the file by its full path (else by its name only)
    located: str     # an error about one field
    missing: str     # a required key that is not in the file
    unreadable: str  # a file that cannot be read

    def file(self, path: Path) -> str:
        return str(path) if self.full_path else path.name


#: ``Blade.dat, line 9: field BMassDen: ...`` (ElastoDyn readers; as engine/models/turbine/schedule.py).
NAME_COLON_FORMAT = MessageFormat(
    full_path=False, located="{where}: field {field}: {message}",
    missing="{where}: required field {field!r} not found",
    unreadable="cannot read turbine input file {path!r}: {reason}")
#: ``/dir/AeroDyn.dat, line 17, field AirDens: ...`` (the AeroDyn, airfoil and InflowWind loaders).
PATH_COMMA_FORMAT = MessageFormat(
    full_path=True, located="{where}, field {field}: {message}",
    missing="{where}, field {field}: parameter not found",
    unreadable="{where}: cannot read file ({reason})")


def _strip_quotes(token: str) -> str:
    if len(token) >= 2 and token[0] == token[-1] and token[0] in "\"'":
        return token[1:-1]
    return token


@dataclass(frozen=True)
class OpenFastFile:
    """The lines of one OpenFAST-format text file.

    Attributes
    ----------
    path : Path
        File the lines come from (used in error messages).
    lines : tuple of str
        Raw lines without line terminators.
    messages : MessageFormat
        Form of the error messages.
    """

    path: Path
    lines: tuple
    messages: MessageFormat = NAME_COLON_FORMAT
    # lower-case key -> indices of the lines that give it, in file order
    _keys: dict = dataclasses.field(init=False, repr=False, compare=False)

    def __post_init__(self):
        keys = {}
        for i, raw in enumerate(self.lines):
            if _SECTION.match(raw):
                continue
            tokens = _TOKEN.findall(raw)
            if len(tokens) >= 2:
                keys.setdefault(tokens[1].lower(), []).append(i)
        object.__setattr__(self, "_keys", keys)

    # ------------------------------------------------------------------------------------------
    def error(self, line_index: Optional[int], field: Optional[str], message: str) -> InputError:
        """An :class:`InputError` naming the file, line ``line_index + 1`` (if known) and ``field``
        (if given; otherwise ``"<file>, line <n>: <message>"``)."""
        where = self.messages.file(self.path)
        if line_index is not None:
            where += f", line {line_index + 1}"
        if field is None:
            return InputError(f"{where}: {message}")
        return InputError(self.messages.located.format(where=where, field=field, message=message))

    def find(self, key: str, start: int = 0) -> int:
        """Index of the first line at or after ``start`` whose second token is ``key`` (any case;
        ``---`` section lines are not searched)."""
        for i in self._keys.get(key.lower(), ()):
            if i >= start:
                return i
        where = self.messages.file(self.path)
        raise InputError(self.messages.missing.format(where=where, field=key))

    def has(self, key: str, start: int = 0) -> bool:
        """Whether a line at or after ``start`` gives ``key`` (any case)."""
        return any(i >= start for i in self._keys.get(key.lower(), ()))

    def key_of(self, *keys: str, start: int = 0) -> str:
        """The first of ``keys`` the file gives (spellings of one field in different file versions,
        ``BldFile(1)`` / ``BldFile1``); the first key when none is there (its error names it)."""
        return next((k for k in keys if self.has(k, start)), keys[0])

    def raw(self, key: str, start: int = 0) -> tuple:
        """``(token, line_index)`` of the value of ``key`` (quotes removed)."""
        i = self.find(key, start)
        return _strip_quotes(_TOKEN.search(self.lines[i]).group(0)), i

    def number(self, key: str, low: float = -math.inf, high: float = math.inf, *,
               default: Optional[float] = None, start: int = 0) -> float:
        """Value of ``key`` as a finite float in ``[low, high]``; ``"default"`` gives ``default``
        (if one is allowed). A trailing comma (Fortran list-directed input) is accepted."""
        token, i = self.raw(key, start)
        if token.lower() == "default":
            if default is None:
                raise self.error(i, key, "\"default\" is not allowed here; give a number")
            return float(default)
        try:
            value = float(token.rstrip(","))
        except ValueError:
            raise self.error(i, key, f"expected a number, got {token!r}") from None
        if not math.isfinite(value) or not (low <= value <= high):
            raise self.error(i, key,
                             f"must be a finite number in [{low:g}, {high:g}], got {token!r}")
        return value

    def integer(self, key: str, low: int = 0, high: Optional[int] = None, *, start: int = 0) -> int:
        """Value of ``key`` as an integer ``>= low`` (and ``<= high`` if given)."""
        token, i = self.raw(key, start)
        try:
            value = int(token)
        except ValueError:
            raise self.error(i, key, f"expected an integer, got {token!r}") from None
        if high is None and value < low:
            raise self.error(i, key, f"must be >= {low}, got {value}")
        if high is not None and not (low <= value <= high):
            raise self.error(i, key, f"must be in [{low}, {high}], got {value}")
        return value

    def flag(self, key: str, start: int = 0) -> bool:
        """Boolean value of ``key`` (True/False, T/F, any case)."""
        token, i = self.raw(key, start)
        t = token.lower()
        if t in _TRUE:
            return True
        if t in _FALSE:
            return False
        raise self.error(i, key, f"expected True or False, got {token!r}")

    def string(self, key: str, start: int = 0) -> str:
        """Value of ``key`` as text (quotes removed)."""
        return self.raw(key, start)[0]

    # ------------------------------------------------------------------------------------------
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
                raise self.error(i, f"{table_name} row {len(rows) + 1}", f"expected {n_cols} "
                                 f"numbers ({', '.join(columns)}), got {len(tokens)}")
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

    def section_table(self, section_title: str, n_rows: int, columns: tuple) -> dict:
        """Numeric table following the section line containing ``section_title``.

        The section line is followed by a header line of column names, a units line and
        ``n_rows`` rows. Returns ``{column: array}`` for the requested ``columns`` (found by name in
        the header, so extra or reordered columns are handled).
        """
        start = next((i for i, raw in enumerate(self.lines)
                      if _SECTION.match(raw) and section_title.lower() in raw.lower()), None)
        if start is None:
            raise self.error(None, None, f"section {section_title!r} not found")
        if start + 3 + n_rows > len(self.lines):
            raise self.error(start, None, f"table {section_title!r} needs {n_rows} rows, file "
                                          f"ends after {max(0, len(self.lines) - start - 3)}")
        header = self.lines[start + 1].split()
        for c in columns:
            if c not in header:
                raise self.error(start + 1, None, f"table {section_title!r}: column {c!r} not "
                                                  f"found in header {header}")
        index = [header.index(c) for c in columns]
        data = np.empty((n_rows, len(columns)))
        for r in range(n_rows):
            i = start + 3 + r
            tokens = self.lines[i].split()
            if len(tokens) < len(header):
                raise self.error(i, None, f"table {section_title!r}: expected {len(header)} "
                                          f"columns ({' '.join(header)}), got {len(tokens)}")
            for k, c in enumerate(columns):
                tok = tokens[index[k]]
                try:
                    v = float(tok)
                except ValueError:
                    v = math.nan
                if not math.isfinite(v):
                    raise self.error(i, f"{c} (row {r + 1})",
                                     f"expected a finite number, got {tok!r}")
                data[r, k] = v
        return {c: data[:, k].copy() for k, c in enumerate(columns)}


def read_text_capped(path, max_bytes: int = MAX_INPUT_FILE_BYTES, what: str = "input file") -> str:
    """Text of ``path`` (UTF-8, undecodable bytes replaced), at most ``max_bytes`` read: a larger
    file, a missing or unreadable one raises :class:`InputError` naming the file. ``path``: a file's
    path or a path into a zipped deck (:class:`engine.io.archive_path.ArchivePath`)."""
    p = as_input_path(path)
    try:
        with p.open("rb") as fh:
            data = fh.read(max_bytes + 1)
    except OSError as exc:
        raise InputError(f"cannot read {what} {str(p)!r}: {exc.strerror or exc}") from None
    if len(data) > max_bytes:
        raise InputError(f"{what} {str(p)!r} is larger than {max_bytes} bytes; not read")
    return data.decode("utf-8", errors="replace")


def read_openfast_file(path, messages: MessageFormat = NAME_COLON_FORMAT,
                       max_bytes: int = MAX_INPUT_FILE_BYTES) -> OpenFastFile:
    """Read an OpenFAST input file (at most ``max_bytes``); a missing, unreadable or too large
    file raises :class:`InputError`. ``path``: a file's path or a path into a zipped deck
    (:class:`engine.io.archive_path.ArchivePath`)."""
    p = as_input_path(path)
    try:
        with p.open("rb") as fh:
            data = fh.read(max_bytes + 1)
    except OSError as exc:
        raise InputError(messages.unreadable.format(where=messages.file(p), path=str(p),
                                                    reason=exc.strerror or exc)) from None
    if len(data) > max_bytes:
        raise InputError(messages.unreadable.format(
            where=messages.file(p), path=str(p),
            reason=f"larger than {max_bytes} bytes, the limit of an input file"))
    text = data.decode("utf-8", errors="replace")
    return OpenFastFile(path=p, lines=tuple(text.splitlines()), messages=messages)
