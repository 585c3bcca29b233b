"""The cable robot as the user describes it, and its JSON file format.

Any units: the engine solves every robot in its own dimensionless frame (origin at the
centroid of the base anchors, lengths divided by the mean cable length, forces by |load|)
and gives its results back in the robot's units, so they scale with the input. Magnitudes
are bounded so that the results stay representable in double precision: every coordinate,
length and load component at most MAX_MAGNITUDE, the mean cable length and |load| at least
MIN_MAGNITUDE, every coordinate within MAX_RELATIVE_SIZE mean cable lengths of the origin.
"""

from __future__ import annotations

import json
import numbers
import os
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any, Callable, Union

import numpy as np
import numpy.typing as npt

from . import _core
from .engine import shown

MAX_CABLES = 6

# Largest coordinate, cable length or load component: results up to 1e8 times the robot's
# size or its load (far solutions, large tensions) stay finite.
MAX_MAGNITUDE = 1e300
# Smallest mean cable length and |load|: results keep their digits (no subnormal numbers).
MIN_MAGNITUDE = 1e-300
# Largest coordinate in mean cable lengths: the dimensionless robot's squares stay finite.
MAX_RELATIVE_SIZE = 1e150
# Deepest nesting of lists read as an array (an (n, 3) array is two deep).
MAX_DEPTH = 8

PathLike = Union[str, "os.PathLike[str]"]


def _first_non_number(value: Any, where: str, depth: int = 0) -> str | None:
    """Where the first entry that is not a real number sits, e.g. "a[1][2] is 'x'"."""
    if isinstance(value, bool) or value is None or isinstance(value, (str, bytes, dict)):
        return f"{where} is {shown(value)}, not a number"
    if isinstance(value, (list, tuple)):
        if depth >= MAX_DEPTH:
            return f"{where} is a list nested more than {MAX_DEPTH} deep, not an array of numbers"
        for i, item in enumerate(value):
            found = _first_non_number(item, f"{where}[{i}]", depth + 1)
            if found:
                return found
        return None
    if isinstance(value, numbers.Integral):
        try:
            float(value)
        except OverflowError:
            return f"{where} is an integer too large for a floating-point number ({shown(value)})"
    if isinstance(value, numbers.Real):
        return None
    if isinstance(value, np.ndarray):
        return None if value.dtype.kind in "iuf" else f"{where} has dtype {value.dtype}, not numbers"
    return f"{where} is {shown(value)}, not a number"


def _float_array(value: Any, name: str) -> np.ndarray:
    """A read-only float64 copy; strings, booleans and None are refused rather than coerced."""
    problem = _first_non_number(value, name)
    if problem:
        raise ValueError(problem)
    try:
        array = np.array(value, dtype=np.float64)
    except (TypeError, ValueError, OverflowError) as exc:
        raise ValueError(f"{name}: not a regular array of numbers ({exc})") from None
    array.flags.writeable = False
    return array


def norm(v: np.ndarray) -> float:
    """Euclidean norm without overflow or underflow of the squares (for 1e200 or 1e-200)."""
    v = np.asarray(v, dtype=np.float64)
    big = float(np.max(np.abs(v))) if v.size else 0.0
    if big == 0.0 or not np.isfinite(big):
        return big
    return big * float(np.sqrt(np.sum(np.square(v / big))))


def mean_length(lengths: np.ndarray) -> float:
    """The mean of positive numbers, without overflow (mean of 1.5e308 and 1.7e308)."""
    big = float(np.max(lengths))
    return big * float(np.mean(lengths / big))


def column_format(unit: float, decimals: int) -> Callable[[float], str]:
    """How a table prints numbers of the size of `unit`: with `decimals` decimals for
    ordinary sizes (1e-3 to 1e9), else in exponent notation (no 300-digit columns, no
    columns of zeros)."""
    if 1e-3 <= abs(unit) < 1e9:
        return lambda v: f"{v:.{decimals}f}"
    return lambda v: f"{v:.{decimals}e}"


def to_user_units(values: Any, unit: float, what: str) -> np.ndarray:
    """Dimensionless results times their unit; a ValueError where that leaves the
    floating-point range (what: "position", "tension", ...)."""
    with np.errstate(over="ignore", invalid="ignore"):
        return finite_results(np.asarray(values) * unit, what)


def finite_results(values: Any, what: str) -> np.ndarray:
    """The engine's results in the robot's units as an array; a ValueError where they left
    the floating-point range (what: "position", "tension", ...)."""
    out = np.asarray(values)
    if not np.all(np.isfinite(out)):
        kind = "force" if what.startswith("tension") else "length"
        raise ValueError(
            f"a solution's {what} is beyond the floating-point range (1.8e308) in these units:"
            f" give the robot in a larger unit of {kind}"
        )
    return out


def _check_magnitudes(robot: Robot) -> None:
    """Refuse the magnitudes whose results could not be represented (see the module's
    docstring); what the engine refuses anyway (values that are not finite, lengths that are
    not positive, a zero load) is left to its messages."""
    arrays = [robot.a, robot.b, robot.g, robot.load, robot.lengths]
    if not all(np.all(np.isfinite(x)) for x in arrays) or not np.all(robot.lengths > 0) or not np.any(robot.load):
        return
    limit = f"{MAX_MAGNITUDE:.0e}"
    for name, label in (("a", "A"), ("b", "B")):
        values = np.abs(getattr(robot, name))
        if values.max() > MAX_MAGNITUDE:
            i = int(np.argmax(values.max(axis=1)))
            raise ValueError(
                f"{name}: a coordinate of {label}{i + 1} is {values.max():.3g}, larger than {limit}:"
                " give the robot in a larger unit of length"
            )
    if np.abs(robot.g).max() > MAX_MAGNITUDE:
        raise ValueError(
            f"g: a coordinate of G is {np.abs(robot.g).max():.3g}, larger than {limit}:"
            " give the robot in a larger unit of length"
        )
    if robot.lengths.max() > MAX_MAGNITUDE:
        i = int(np.argmax(robot.lengths))
        raise ValueError(
            f"lengths: the length of cable {i + 1} is {robot.lengths[i]:.3g}, larger than {limit}:"
            " give the robot in a larger unit of length"
        )
    if np.abs(robot.load).max() > MAX_MAGNITUDE:
        raise ValueError(
            f"load: a component of the load is {np.abs(robot.load).max():.3g}, larger than {limit}"
            " (tensions are multiples of it): give the load in a larger unit of force"
        )
    if robot.force_unit < MIN_MAGNITUDE:
        raise ValueError(
            f"load: |load| is {robot.force_unit:.3g}, smaller than {MIN_MAGNITUDE:.0e}:"
            " give the load in a smaller unit of force"
        )
    unit = robot.length_unit
    if unit < MIN_MAGNITUDE:
        raise ValueError(
            f"lengths: the mean cable length is {unit:.3g}, smaller than {MIN_MAGNITUDE:.0e}:"
            " give the robot in a smaller unit of length"
        )
    for name, label in (("a", "A"), ("b", "B"), ("g", "G")):
        values = np.abs(getattr(robot, name)).reshape(-1, 3)
        if values.max() > MAX_RELATIVE_SIZE * unit:
            i = int(np.argmax(values.max(axis=1)))
            point = label if name == "g" else f"{label}{i + 1}"
            with np.errstate(over="ignore"):
                ratio = values.max() / unit
            raise ValueError(
                f"{name}: {point} is {ratio:.3g} mean cable lengths from the origin,"
                f" more than {MAX_RELATIVE_SIZE:.0e}: no equilibrium can be computed so far out"
            )


def read_json(path: PathLike) -> Any:
    """A JSON file's contents; a file that cannot be read or parsed is a ValueError naming it."""
    try:
        with open(path, encoding="utf-8") as f:
            return json.load(f)
    except OSError as exc:
        raise ValueError(f"{os.fspath(path)}: cannot read: {exc.strerror or exc}") from None
    except (json.JSONDecodeError, UnicodeDecodeError) as exc:
        raise ValueError(f"{os.fspath(path)}: not valid JSON: {exc}") from None
    except RecursionError:
        raise ValueError(f"{os.fspath(path)}: not valid JSON here: lists or objects nested too deeply") from None


@dataclass(frozen=True, eq=False, init=False)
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

    def __init__(
        self,
        a: npt.ArrayLike,
        b: npt.ArrayLike,
        g: npt.ArrayLike,
        load: npt.ArrayLike,
        lengths: npt.ArrayLike,
    ):
        for name, value in (("a", a), ("b", b), ("g", g), ("load", load), ("lengths", lengths)):
            object.__setattr__(self, name, _float_array(value, name))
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
        _check_magnitudes(self)
        _core.validate_robot(self)

    @property
    def cables(self) -> int:
        """Number of cables n."""
        return int(self.a.shape[0])

    @property
    def length_unit(self) -> float:
        """The unit of the dimensionless form: the mean cable length."""
        return mean_length(self.lengths)

    @property
    def force_unit(self) -> float:
        """The unit of forces of the dimensionless form: |load|."""
        return norm(self.load)

    def dimensionless(self) -> Robot:
        """The same robot with lengths divided by length_unit and forces by force_unit:
        positions scale back by length_unit, tensions by force_unit; rotations, flags and
        stability are the same."""
        length, force = self.length_unit, self.force_unit
        return Robot(
            a=self.a / length,
            b=self.b / length,
            g=self.g / length,
            load=self.load / force,
            lengths=self.lengths / length,
        )

    def __eq__(self, other: object) -> bool:
        if not isinstance(other, Robot):
            return NotImplemented
        return all(np.array_equal(getattr(self, k), getattr(other, k)) for k in ("a", "b", "g", "load", "lengths"))

    __hash__ = None  # type: ignore[assignment]  # equal robots need not hash alike

    @classmethod
    def from_dict(cls, d: Mapping[str, Any]) -> Robot:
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
    def from_json(cls, path: PathLike) -> Robot:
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


# The engine's first look at a numpy array fetches numpy's array API, running Python code of
# numpy's (once per process); a signal's KeyboardInterrupt raised in there makes the engine
# panic with a traceback. So it is done now, while the package is imported: the `dgpsolver`
# program's start-up handlers end it cleanly during the imports (errors.at_program_start).
_core.validate_robot(
    {
        "a": np.array([[0.0, 0.0, 1.0]]),
        "b": np.zeros((1, 3)),
        "g": np.zeros(3),
        "load": np.array([0.0, 0.0, 1.0]),
        "lengths": np.array([1.0]),
    }
)
