"""A turbine deck in a zip archive, read in memory (nothing is written to disk).

:func:`read_deck_zip` checks the archive's directory against the limits below, decompresses its
members into a :class:`engine.io.archive_path.DeckArchive` and reads the deck's main file
(:func:`engine.io.fst_deck.read_fst`) through :class:`engine.io.archive_path.ArchivePath`, so the
deck's relative references (``../IEA-15-240-RWT/Airfoils/x.dat``) resolve inside the archive.

Limits (module constants; checked on the zip directory before anything is decompressed, and
again on the bytes actually decompressed, which never exceed the declared sizes):

- :data:`MAX_ZIP_BYTES`: the archive itself (10 MiB; the reference decks zip to well under 1 MiB);
- :data:`MAX_MEMBERS`: files in the archive (500);
- :data:`MAX_MEMBER_BYTES`: one decompressed file (8 MiB, the cap of one OpenFAST input file);
- :data:`MAX_TOTAL_BYTES`: all decompressed files together (64 MiB);
- :data:`MAX_RATIO`: decompressed/compressed size of a file above 64 KiB (200: text tables
  compress 3-10 times, a zip bomb by thousands).

A member name that is absolute (``/x``, ``C:/x``), contains ``..`` or a control character, occurs
twice (in any case), is a symbolic link or is encrypted is refused. The main file is the archive's
one ``.fst`` file; an operating schedule is its one ``.csv`` file (optional: without one, rpm and
pitch are set by hand).
"""
from __future__ import annotations

import hashlib
import io
import re
import stat
import zipfile
import zlib
from dataclasses import dataclass
from typing import Optional

from engine.core.limits import format_bytes
from engine.core.validation import InputError
from engine.io.archive_path import ARCHIVE_KEY_PREFIX, ArchivePath, DeckArchive, archive_by_key, hold_archive
from engine.io.fst_deck import FstDeck, read_fst

__all__ = ["ZipDeck", "read_deck_zip", "read_deck_zip_file", "open_deck_archive", "archive_deck",
           "MAX_ZIP_BYTES", "MAX_MEMBERS", "MAX_MEMBER_BYTES", "MAX_TOTAL_BYTES",
           "MAX_RATIO"]

#: largest zip archive, bytes
MAX_ZIP_BYTES = 10 * 2 ** 20
#: most files in an archive
MAX_MEMBERS = 500
#: largest decompressed file, bytes (the cap of one OpenFAST input file)
MAX_MEMBER_BYTES = 8 * 2 ** 20
#: largest total of the decompressed files, bytes
MAX_TOTAL_BYTES = 64 * 2 ** 20
#: largest decompressed/compressed size ratio of a file above :data:`_RATIO_FLOOR` bytes
MAX_RATIO = 200
_RATIO_FLOOR = 64 * 2 ** 10

_BAD_CHARS = re.compile(r"[\x00-\x1f\x7f]")
_DRIVE = re.compile(r"^[A-Za-z]:")


def _clean_member_name(zip_name: str, raw: str) -> str:
    """The member's path, normalised (``/`` separators), or InputError for a name that is not a
    plain relative path inside the archive."""
    name = raw.replace("\\", "/")
    shown = _BAD_CHARS.sub("?", raw)
    if _BAD_CHARS.search(name):
        raise InputError(f"{zip_name}: member {shown!r}: a file name with control characters is not accepted")
    if name.startswith("/") or _DRIVE.match(name):
        raise InputError(f"{zip_name}: member {shown!r}: absolute paths are not accepted (the deck must be a "
                         f"tree of relative paths)")
    parts = [p for p in name.split("/") if p not in ("", ".")]
    if ".." in parts:
        raise InputError(f"{zip_name}: member {shown!r}: '..' in a file name is not accepted (it would "
                         f"leave the archive)")
    return "/".join(parts)


@dataclass(frozen=True)
class ZipDeck:
    """A deck read from a zip archive: its archive, its main file (read and resolved) and its
    operating schedule file if it holds one.

    Attributes
    ----------
    archive : DeckArchive
    fst : engine.io.fst_deck.FstDeck
        The main file's module files (paths into the archive).
    schedule : ArchivePath or None
        The archive's ``.csv`` file (operating schedule), or None.
    """

    archive: DeckArchive
    fst: FstDeck
    schedule: Optional[ArchivePath]


def _directory(zip_name: str, zf: zipfile.ZipFile) -> list:
    """The archive's file entries after the checks on names, count and declared sizes."""
    infos = [i for i in zf.infolist() if not i.is_dir()]
    if len(infos) > MAX_MEMBERS:
        raise InputError(f"{zip_name}: the archive holds {len(infos)} files, more than the limit of "
                         f"{MAX_MEMBERS}")
    total, seen, out = 0, {}, []
    for info in infos:
        name = _clean_member_name(zip_name, info.filename)
        mode = (info.external_attr >> 16) & 0o170000
        if mode and stat.S_ISLNK(mode):
            raise InputError(f"{zip_name}: member {name!r} is a symbolic link; the deck must hold the files "
                             f"themselves")
        if info.flag_bits & 0x1:
            raise InputError(f"{zip_name}: member {name!r} is encrypted; give an archive without a password")
        key = name.lower()
        if key in seen:
            raise InputError(f"{zip_name}: member {name!r} occurs twice (also as {seen[key]!r})")
        seen[key] = name
        if info.file_size > MAX_MEMBER_BYTES:
            raise InputError(f"{zip_name}: member {name!r} is {format_bytes(info.file_size)} uncompressed, "
                             f"larger than the limit of {format_bytes(MAX_MEMBER_BYTES)} per file")
        if info.file_size > _RATIO_FLOOR and info.file_size > MAX_RATIO * max(info.compress_size, 1):
            raise InputError(f"{zip_name}: member {name!r} expands {info.file_size / max(info.compress_size, 1):.0f} "
                             f"times ({format_bytes(info.compress_size)} to {format_bytes(info.file_size)}), more "
                             f"than the limit of {MAX_RATIO} (a zip bomb?)")
        total += info.file_size
        if total > MAX_TOTAL_BYTES:
            raise InputError(f"{zip_name}: the files of the archive total more than the limit of "
                             f"{format_bytes(MAX_TOTAL_BYTES)} uncompressed")
        out.append((name, info))
    return out


def _members(zip_name: str, data: bytes) -> dict:
    try:
        zf = zipfile.ZipFile(io.BytesIO(data))
    except (zipfile.BadZipFile, zipfile.LargeZipFile, ValueError, EOFError) as exc:
        raise InputError(f"{zip_name}: not a readable zip archive ({exc})") from None
    members, total = {}, 0
    with zf:
        for name, info in _directory(zip_name, zf):
            try:
                with zf.open(info) as fh:
                    content = fh.read(MAX_MEMBER_BYTES + 1)
            except NotImplementedError as exc:
                raise InputError(f"{zip_name}: member {name!r}: {exc}") from None
            except (zipfile.BadZipFile, EOFError, OSError, zlib.error, ValueError) as exc:
                raise InputError(f"{zip_name}: member {name!r} cannot be decompressed ({exc})") from None
            total += len(content)
            if len(content) > MAX_MEMBER_BYTES or total > MAX_TOTAL_BYTES:  # never past the declared sizes
                raise InputError(f"{zip_name}: member {name!r} decompresses beyond the limits")
            members[name] = content
    return members


def _one(archive: DeckArchive, suffix: str, what: str, required: bool) -> Optional[ArchivePath]:
    found = archive.files(suffix)
    if len(found) > 1:
        listed = ", ".join(found[:6]) + (", ..." if len(found) > 6 else "")
        raise InputError(f"{archive.name}: the archive holds {len(found)} {suffix} files ({listed}); it must "
                         f"hold one {what}")
    if not found:
        if required:
            raise InputError(f"{archive.name}: the archive holds no {suffix} file; it must hold the deck's "
                             f"{what}")
        return None
    return archive.root / found[0]


def open_deck_archive(data: bytes, name: str = "deck.zip") -> DeckArchive:
    """The files of the zip archive ``data`` in memory, after the checks of the module docstring
    (the archive of the same bytes already held in this process is returned as it is)."""
    if not isinstance(data, (bytes, bytearray, memoryview)):
        raise InputError(f"deck archive must be bytes, got {type(data).__name__}")
    name = _BAD_CHARS.sub("?", str(name)) or "deck.zip"
    data = bytes(data)
    if len(data) > MAX_ZIP_BYTES:
        raise InputError(f"{name} is {format_bytes(len(data))}, larger than the limit of "
                         f"{format_bytes(MAX_ZIP_BYTES)} for a zipped deck")
    digest = hashlib.sha256(data).hexdigest()
    held = archive_by_key(ARCHIVE_KEY_PREFIX + digest[:16])
    if held is not None and held.digest == digest:
        return held  # the same bytes read before (by this or another session): decompressed once
    return hold_archive(DeckArchive(name=name, digest=digest, members=_members(name, data)))


def archive_deck(archive: DeckArchive) -> ZipDeck:
    """The deck of an archive: its one ``.fst`` file read (module files resolved inside the
    archive) and its ``.csv`` file, if any."""
    main = _one(archive, ".fst", "main file (.fst)", required=True)
    schedule = _one(archive, ".csv", "operating schedule (.csv)", required=False)
    return ZipDeck(archive=archive, fst=read_fst(main), schedule=schedule)


def read_deck_zip(data: bytes, name: str = "deck.zip") -> ZipDeck:
    """Read an OpenFAST deck from the bytes of a zip archive, in memory.

    Parameters
    ----------
    data : bytes
        The archive (at most :data:`MAX_ZIP_BYTES`).
    name : str
        Its file name, for messages (``myturbine.zip``).

    Returns
    -------
    ZipDeck
        The archive, its main file read (module files resolved inside the archive) and its
        schedule CSV, if any. The module files are read by the turbine's loaders
        (:func:`engine.models.turbine.catalog.load_deck_zip`).

    Raises
    ------
    InputError
        A limit exceeded, a bad member name, not a zip archive, no or several ``.fst`` files, a
        missing module file (naming the main file, line and field), a malformed main file.
    """
    return archive_deck(open_deck_archive(data, name))


def read_deck_zip_file(path) -> ZipDeck:
    """:func:`read_deck_zip` of a file (at most :data:`MAX_ZIP_BYTES` are read)."""
    name = str(path)
    try:
        with open(name, "rb") as fh:
            data = fh.read(MAX_ZIP_BYTES + 1)
    except OSError as exc:
        raise InputError(f"cannot read zipped deck {name!r}: {exc.strerror or exc}") from None
    return read_deck_zip(data, name)
