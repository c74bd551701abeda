"""An archive's files held in memory, as a small read-only file system for the deck readers.

:class:`DeckArchive` maps normalised relative paths (``IEA/Airfoils/a.dat``) to their bytes;
:class:`ArchivePath` is a path into it with the part of :class:`pathlib.Path` the OpenFAST readers
use (``/``, ``parent``, ``name``, ``stem``, ``suffix``, ``is_file()``, ``exists()``, ``open("rb")``).
The readers take either kind of path (:func:`as_input_path`); their byte caps apply to both.

References are resolved lexically inside the archive: ``..`` climbs towards its root, and a
reference that is absolute or climbs above the root is a path *outside* that names no file (the
reader's "not found" error names the file, line and field that gave it). An archive's deck can
never read a file of the machine.

A :class:`DeckArchive` pickles as its name, its SHA-256 digest and its members compressed once;
unpickling in a process that already holds the archive of that digest returns that one
(:func:`archive_by_key`): a worker process decompresses each deck once. The process holds an
archive while something refers to it (a session's upload, a loaded turbine, a model).
"""
from __future__ import annotations

import io
import pickle
import posixpath
import re
import threading
import weakref
import zlib
from dataclasses import dataclass
from pathlib import Path, PurePath, PurePosixPath
from typing import Optional

from engine.core.validation import InputError

__all__ = ["ArchivePath", "DeckArchive", "archive_by_key", "hold_archive", "as_input_path", "is_archive_key",
           "ARCHIVE_KEY_PREFIX"]

#: prefix of the name of an archive held in memory (``zip:<16 hex digits of its SHA-256>``)
ARCHIVE_KEY_PREFIX = "zip:"

_DRIVE = re.compile(r"^[A-Za-z]:")


@dataclass(frozen=True, eq=False)
class DeckArchive:
    """The files of a zip archive, decompressed in memory.

    Attributes
    ----------
    name : str
        The archive's file name (for messages).
    digest : str
        SHA-256 (hex) of the archive's bytes.
    members : dict
        Normalised relative path (``IEA/Airfoils/a.dat``) -> file content (bytes). Once the deck is
        loaded, only the members it read are kept (:meth:`keep_read_only`).
    """

    name: str
    digest: str
    members: dict

    def __post_init__(self):
        object.__setattr__(self, "_folders", _parents(self.members))
        object.__setattr__(self, "_packed", None)
        object.__setattr__(self, "_read", set())

    @property
    def key(self) -> str:
        """``zip:<first 16 hex digits of the digest>``: the name under which the archive is held."""
        return ARCHIVE_KEY_PREFIX + self.digest[:16]

    @property
    def root(self) -> "ArchivePath":
        return ArchivePath(self, ())

    def files(self, suffix: str) -> list:
        """Member paths ending in ``suffix`` (any case), sorted."""
        return sorted(m for m in self.members if m.lower().endswith(suffix.lower()))

    def is_folder(self, member: str) -> bool:
        return member == "" or member in self._folders

    def read(self, member: str) -> bytes:
        """The content of ``member`` (KeyError if absent); remembered as read."""
        data = self.members[member]
        self._read.add(member)
        return data

    def keep_read_only(self) -> int:
        """Drop the members no reader has read (a deck's archive may carry anything besides the
        deck: only what the deck uses is kept in memory and sent to worker processes); returns the
        bytes dropped. Reading the deck again reads the same members."""
        unread = [m for m in self.members if m not in self._read]
        dropped = sum(len(self.members[m]) for m in unread)
        with _LOCK:
            for m in unread:
                del self.members[m]
            object.__setattr__(self, "_packed", None)
        return dropped

    # ---- pickling: name, digest and the members compressed once ---------------------------------
    def _pack(self) -> bytes:
        packed = self._packed
        if packed is None:
            packed = zlib.compress(pickle.dumps(self.members, protocol=pickle.HIGHEST_PROTOCOL), 6)
            object.__setattr__(self, "_packed", packed)
        return packed

    def __reduce__(self):
        return (_unpack_archive, (self.name, self.digest, self._pack()))

    def __repr__(self):
        return f"DeckArchive({self.name!r}, {len(self.members)} files, sha256 {self.digest[:16]})"


def _parents(members) -> frozenset:
    out = set()
    for m in members:
        d = posixpath.dirname(m)
        while d:
            out.add(d)
            d = posixpath.dirname(d)
    return frozenset(out)


_ARCHIVES: "weakref.WeakValueDictionary[str, DeckArchive]" = weakref.WeakValueDictionary()
_LOCK = threading.Lock()


def hold_archive(archive: DeckArchive) -> DeckArchive:
    """The archive of this digest already held in this process (else ``archive``, now held)."""
    with _LOCK:
        held = _ARCHIVES.get(archive.key)
        if held is not None and held.digest == archive.digest:
            return held
        _ARCHIVES[archive.key] = archive
        return archive


def _unpack_archive(name: str, digest: str, packed: bytes) -> DeckArchive:
    held = archive_by_key(ARCHIVE_KEY_PREFIX + digest[:16])
    if held is not None and held.digest == digest:
        return held
    return hold_archive(DeckArchive(name=name, digest=digest, members=pickle.loads(zlib.decompress(packed))))


def archive_by_key(key: str) -> Optional[DeckArchive]:
    """The archive named ``key`` (:attr:`DeckArchive.key`) while this process holds it (while
    something refers to it: a session's upload, a loaded turbine, a model), else None."""
    with _LOCK:
        return _ARCHIVES.get(key)


def is_archive_key(name) -> bool:
    """Whether ``name`` is the name of an archive held in memory (``zip:<hex>``)."""
    return isinstance(name, str) and name.startswith(ARCHIVE_KEY_PREFIX)


@dataclass(frozen=True, eq=False)
class ArchivePath:
    """A path inside a :class:`DeckArchive`, with the part of :class:`pathlib.Path` the deck readers
    use. ``parts`` are the normalised components below the archive's root; ``outside`` marks a
    reference that is absolute or leaves the archive (it names no file)."""

    archive: DeckArchive
    parts: tuple
    outside: str = ""

    # ---- pure path ---------------------------------------------------------------------------
    @property
    def member(self) -> str:
        return "/".join(self.parts)

    @property
    def name(self) -> str:
        return self.parts[-1] if self.parts else ""

    @property
    def stem(self) -> str:
        return PurePosixPath(self.name).stem if self.name else ""

    @property
    def suffix(self) -> str:
        return PurePosixPath(self.name).suffix if self.name else ""

    @property
    def parent(self) -> "ArchivePath":
        if self.outside:
            return self
        return ArchivePath(self.archive, self.parts[:-1])

    def is_absolute(self) -> bool:
        return False

    def joinpath(self, other) -> "ArchivePath":
        if self.outside:
            return self
        text = str(other).replace("\\", "/") if isinstance(other, (str, PurePath)) else None
        if text is None:
            return NotImplemented
        if text.startswith("/") or _DRIVE.match(text):
            return ArchivePath(self.archive, (), outside=text)
        parts = list(self.parts)
        for p in text.split("/"):
            if p in ("", "."):
                continue
            if p == "..":
                if not parts:
                    return ArchivePath(self.archive, (), outside=text)
                parts.pop()
            else:
                parts.append(p)
        return ArchivePath(self.archive, tuple(parts))

    __truediv__ = joinpath

    # ---- file system ---------------------------------------------------------------------------
    def is_file(self) -> bool:
        return not self.outside and self.member in self.archive.members

    def exists(self) -> bool:
        return not self.outside and (self.is_file() or self.archive.is_folder(self.member))

    def is_dir(self) -> bool:
        return not self.outside and self.archive.is_folder(self.member)

    def read_bytes(self) -> bytes:
        if not self.is_file():
            raise FileNotFoundError(2, "No such file in the archive", str(self))
        return self.archive.read(self.member)

    def open(self, mode: str = "rb"):
        if mode != "rb":
            raise InputError(f"{self}: the files of an archive are read only, in binary mode")
        return io.BytesIO(self.read_bytes())

    def stat(self):
        raise OSError(f"{self}: a file inside an archive has no file-system status")

    # ---- identity and text ---------------------------------------------------------------------
    def __eq__(self, other):
        return (isinstance(other, ArchivePath) and other.archive is self.archive and other.parts == self.parts
                and other.outside == self.outside)

    def __hash__(self):
        return hash((id(self.archive), self.parts, self.outside))

    def __str__(self):
        if self.outside:
            return f"{self.archive.name}:{self.outside}"
        return f"{self.archive.name}:{self.member}" if self.parts else f"{self.archive.name}:"

    def __repr__(self):
        return f"ArchivePath({str(self)!r})"


def as_input_path(path):
    """``path`` as the deck readers handle it: an :class:`ArchivePath` as it is, anything else as a
    :class:`pathlib.Path`."""
    return path if isinstance(path, ArchivePath) else Path(path)


