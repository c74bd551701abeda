"""The one JSON serialiser of the command line: every command's document goes through :func:`dumps`.

:func:`to_jsonable` converts, recursively: dataclasses (their fields, or ``to_dict()`` when they
define it), mappings (keys as strings), tuples, lists and numpy arrays (lists), numpy scalars
(Python numbers), complex numbers (``{"real": x, "imag": y}``), and non-finite floats (NaN, inf)
to ``null``. Anything else is an error (a result that cannot be written is a bug, not output).
"""
from __future__ import annotations

import dataclasses
import json
from collections.abc import Mapping

from engine.core.units import finite_or_none as _float

__all__ = ["to_jsonable", "dumps"]


def to_jsonable(obj):
    """A structure of dict, list, str, int, float (finite), bool and None equal to ``obj``."""
    if obj is None or isinstance(obj, (str, bool)):
        return obj
    if isinstance(obj, int):
        return int(obj)
    if isinstance(obj, float):
        return _float(float(obj))
    if isinstance(obj, complex):
        return {"real": _float(obj.real), "imag": _float(obj.imag)}
    if isinstance(obj, Mapping):
        return {str(k): to_jsonable(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [to_jsonable(v) for v in obj]
    if dataclasses.is_dataclass(obj) and not isinstance(obj, type):
        if callable(getattr(obj, "to_dict", None)):
            return to_jsonable(obj.to_dict())
        return {f.name: to_jsonable(getattr(obj, f.name)) for f in dataclasses.fields(obj)}
    # numpy without importing it: scalars have item(), arrays tolist()
    if hasattr(obj, "tolist") and hasattr(obj, "dtype"):
        return to_jsonable(obj.tolist())
    raise TypeError(f"cannot write {type(obj).__name__} as JSON")


def dumps(doc) -> str:
    """``doc`` as one line of strict JSON (no NaN)."""
    return json.dumps(to_jsonable(doc), allow_nan=False)
