"""Reading a user's text file with a byte cap: the one way input files (.lin, CSV) are read.

``os.path.getsize`` is not a bound: a device or a pipe (``/dev/zero``, ``/dev/stdin``) reports 0
bytes and never ends. :func:`read_text` reads in chunks, stops as soon as the cap is passed, and
refuses what is not text (a NUL byte, invalid UTF-8, e.g. a UTF-16 or binary file) at the first
chunk that shows it, so a wrong file is refused after at most one chunk of reading.
"""
from __future__ import annotations

import codecs
import os

from engine.core.limits import MAX_TEXT_FILE_BYTES, format_bytes
from engine.core.validation import InputError

__all__ = ["read_text", "CHUNK_BYTES"]

#: read size, bytes
CHUNK_BYTES = 1024 * 1024


def _hint(head: bytes) -> str:
    """A note for a UTF-16 file (byte-order mark, or ASCII with NUL high bytes)."""
    utf16 = head.startswith((codecs.BOM_UTF16_LE, codecs.BOM_UTF16_BE)) or (
        len(head) >= 4 and head[1:2] == head[3:4] == b"\0" and head[:1].isascii() and head[:1] != b"\0")
    return " (UTF-16 text? save it as UTF-8)" if utf16 else ""


def read_text(path, what: str, limit: int | None = None) -> str:
    """The UTF-8 text of file ``path`` (a leading byte-order mark dropped).

    Parameters
    ----------
    path : str or os.PathLike
    what : str
        What the file should be, for messages (``"CSV file"``, ``"linearisation file"``).
    limit : int, optional
        Largest accepted size in bytes (default :data:`engine.core.limits.MAX_TEXT_FILE_BYTES`).

    Raises
    ------
    InputError
        Unreadable, larger than ``limit``, or not UTF-8 text; the message names the file.
    """
    name = os.fspath(path)
    limit = MAX_TEXT_FILE_BYTES if limit is None else int(limit)
    decoder = codecs.getincrementaldecoder("utf-8-sig")(errors="strict")
    parts, total, head = [], 0, b""
    try:
        with open(name, "rb") as fh:
            while True:
                chunk = fh.read(min(CHUNK_BYTES, limit + 1 - total))
                if not chunk:
                    break
                if not head:
                    head = chunk[:4]
                total += len(chunk)
                if total > limit:
                    raise InputError(f"{what} {name!r} is larger than the limit of {format_bytes(limit)}")
                if b"\0" in chunk:
                    raise InputError(f"{what} {name!r} is not a text file (it contains NUL bytes){_hint(head)}")
                try:
                    parts.append(decoder.decode(chunk))
                except UnicodeDecodeError as exc:
                    raise InputError(f"{what} {name!r} is not a text file (invalid UTF-8 at byte "
                                     f"{total - len(chunk) + exc.start}){_hint(head)}") from None
            parts.append(decoder.decode(b"", final=True))
    except UnicodeDecodeError:
        raise InputError(f"{what} {name!r} is not a text file (invalid UTF-8 at its end)") from None
    except IsADirectoryError:
        raise InputError(f"cannot read {what} {name!r}: it is a directory") from None
    except OSError as exc:
        raise InputError(f"cannot read {what} {name!r}: {exc.strerror or exc}") from None
    return "".join(parts)
