"""The one JSON serialiser of the command line (engine.cli.json_output)."""
import json
from dataclasses import dataclass

import numpy as np
import pytest

from engine.cli.json_output import dumps, to_jsonable


@dataclass
class Point:
    x: float
    values: np.ndarray


@dataclass
class WithToDict:
    a: int

    def to_dict(self):
        return {"a_twice": 2 * self.a}


def test_numbers_arrays_and_non_finite():
    doc = {"f": np.float64(1.5), "i": np.int64(3), "b": np.bool_(True), "nan": float("nan"),
           "inf": np.inf, "arr": np.array([[1.0, np.nan], [np.inf, -2.0]]), "t": (1, 2), 4: "key"}
    assert to_jsonable(doc) == {"f": 1.5, "i": 3, "b": True, "nan": None, "inf": None,
                                "arr": [[1.0, None], [None, -2.0]], "t": [1, 2], "4": "key"}
    assert type(to_jsonable(np.int64(3))) is int and type(to_jsonable(np.bool_(False))) is bool


def test_complex_and_dataclasses():
    assert to_jsonable(1 + 2j) == {"real": 1.0, "imag": 2.0}
    assert to_jsonable(np.array([1j])) == [{"real": 0.0, "imag": 1.0}]
    assert to_jsonable(Point(1.0, np.array([2.0, np.nan]))) == {"x": 1.0, "values": [2.0, None]}
    assert to_jsonable(WithToDict(2)) == {"a_twice": 4}


def test_dumps_is_strict_json():
    text = dumps({"x": float("nan"), "y": [np.float32(0.5)]})
    assert json.loads(text) == {"x": None, "y": [0.5]} and "NaN" not in text


def test_unknown_objects_are_refused():
    with pytest.raises(TypeError, match="cannot write object as JSON"):
        to_jsonable(object())
