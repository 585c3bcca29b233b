"""The cable robot as the user describes it, and its JSON file format."""

from __future__ import annotations

import json
import numbers
import os
from dataclasses import dataclass
from typing import Any, Mapping, Union

import numpy as np

from . import _core

MAX_CABLES = 6

PathLike = Union[str, "os.PathLike[str]"]


def _first_non_number(value: Any, where: str) -> str | None:
    """Where the first entry that is not a real number sits, e.g. "a[1][2] is 'x'"."""
    if isinstance(value, bool) or value is None or isinstance(value, (str, bytes, dict)):
        return f"{where} is {value!r}, not a number"
    if isinstance(value, (list, tuple)):
        for i, item in enumerate(value):
            found = _first_non_number(item, f"{where}[{i}]")
            if found:
                return found
        return None
    if isinstance(value, numbers.Real):
        return None
    if isinstance(value, np.ndarray):
        return None if value.dtype.kind in "iuf" else f"{where} has dtype {value.dtype}, not numbers"
    return f"{where} is {value!r}, not a number"


def _float_array(value: Any, name: str) -> np.ndarray:
    """A read-only float64 copy; strings, booleans and None are refused rather than coerced."""
    problem = _first_non_number(value, name)
    if problem:
        raise ValueError(problem)
    try:
        array = np.array(value, dtype=np.float64)
    except (TypeError, ValueError) as exc:
        raise ValueError(f"{name}: not a regular array of numbers ({exc})") from None
    array.flags.writeable = False
    return array


def read_json(path: PathLike) -> Any:
    """A JSON file's contents; a file that cannot be read or parsed is a ValueError naming it."""
    try:
        with open(path, encoding="utf-8") as f:
            return json.load(f)
    except OSError as exc:
        raise ValueError(f"{os.fspath(path)}: cannot read: {exc.strerror or exc}") from None
    except (json.JSONDecodeError, UnicodeDecodeError) as exc:
        raise ValueError(f"{os.fspath(path)}: not valid JSON: {exc}") from None


@dataclass(frozen=True, eq=False)
class Robot:
    """An n-cable robot (1 <= n <= 6).

    a: (n, 3) base anchors A_i in the fixed frame; b: (n, 3) platform anchors B_i in the
    platform frame; g: (3,) load point G in the platform frame; load: (3,) load vector in the
    fixed frame; lengths: (n,) cable lengths. Construction checks shapes here and the rest
    (finite values, positive lengths, nonzero load, distinct anchors) in the engine.
    """

    a: np.ndarray
    b: np.ndarray
    g: np.ndarray
    load: np.ndarray
    lengths: np.ndarray

    def __post_init__(self) -> None:
        for name in ("a", "b", "g", "load", "lengths"):
            object.__setattr__(self, name, _float_array(getattr(self, name), name))
        a, b = self.a, self.b
        if a.shape == (0,):
            n = 0  # an empty list: no cables
        elif a.ndim == 2 and a.shape[1] == 3:
            n = a.shape[0]
        else:
            raise ValueError(f"a must have shape (n, 3), got shape {a.shape}")
        if not 1 <= n <= MAX_CABLES:
            raise ValueError(f"{n} cables given, between 1 and {MAX_CABLES} are supported")
        if b.shape != (n, 3):
            raise ValueError(f"b must have shape ({n}, 3) like a, got shape {b.shape}")
        if self.lengths.shape != (n,):
            raise ValueError(f"lengths must have shape ({n},), one per cable, got shape {self.lengths.shape}")
        for name in ("g", "load"):
            if getattr(self, name).shape != (3,):
                raise ValueError(f"{name} must have shape (3,), got shape {getattr(self, name).shape}")
        _core.validate_robot(self.a, self.b, self.g, self.load, self.lengths)

    @property
    def cables(self) -> int:
        """Number of cables n."""
        return int(self.a.shape[0])

    def __eq__(self, other: object) -> bool:
        if not isinstance(other, Robot):
            return NotImplemented
        return all(
            np.array_equal(getattr(self, k), getattr(other, k)) for k in ("a", "b", "g", "load", "lengths")
        )

    __hash__ = None  # type: ignore[assignment]  # equal robots need not hash alike

    @classmethod
    def from_dict(cls, d: Mapping[str, Any]) -> "Robot":
        """A robot from {"a", "b", "g" (optional, default origin), "load", "lengths"}."""
        if not isinstance(d, Mapping):
            raise ValueError(f"expected an object with keys a, b, g, load, lengths, got {type(d).__name__}")
        for key in ("a", "b", "load", "lengths"):
            if key not in d:
                raise ValueError(f"missing key '{key}'")
        return cls(a=d["a"], b=d["b"], g=d.get("g", [0.0, 0.0, 0.0]), load=d["load"], lengths=d["lengths"])

    def to_dict(self) -> dict[str, Any]:
        """Plain lists, the inverse of from_dict (and JSON-serialisable)."""
        return {k: getattr(self, k).tolist() for k in ("a", "b", "g", "load", "lengths")}

    @classmethod
    def from_json(cls, path: PathLike) -> "Robot":
        """Read a robot file; every problem is a ValueError "<path>: <problem>"."""
        data = read_json(path)
        try:
            return cls.from_dict(data)
        except ValueError as exc:
            raise ValueError(f"{os.fspath(path)}: {exc}") from None

    def to_json(self, path: PathLike) -> None:
        """Write the robot in the format from_json reads."""
        with open(path, "w", encoding="utf-8") as f:
            json.dump(self.to_dict(), f, indent=1)
            f.write("\n")
