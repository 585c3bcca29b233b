"""Inverse geometrico-static problems (IGP): assign n pose variables of an n-cable robot, get
every compatible equilibrium with its cable lengths and tensions (thesis sections 3.1, 4.1).

Input file (TOML or JSON; `examples/igp_*.toml`)::

    a = [[0, 0, 0], [8, 0, 5], [9, 7, 6], [1, 8, 4]]   # base anchors, fixed frame
    b = [[-3, 4, 3], [3, -2, 1], [2, 1, 0], [3, 1, 2]] # platform anchors, platform frame
    g = [0, 0, 0]                                      # load point G, platform frame (default 0)
    load = [0, 0, 10]                                  # load vector, fixed frame

    [assign]
    # 3 to 6 cables: an orientation (3 variables) and/or constraints on points (1 each)
    rotation = [[1, 0, 0], [0, 1, 0], [0, 0, 1]]  # or rodrigues = [e1, e2, e3], quaternion = [q0, q1, q2, q3]
    position = [x, y, z]                          # G assigned (3 variables)
    line = { point = [..], direction = [..] }     # G on a line (2)
    planes = [{ normal = [..], offset = d, point = [..] }]  # point (platform frame, default G) on n.P = d (1 each)

    # 2 cables (section 4.1.1), in the vertical plane through A_1 and A_2: x horizontal
    # from A_1 towards A_2, z along the load; theta turns the platform about y.
    theta_deg = 10          # or theta (radians); with mode = "I" or "II" and one of
    x = 4.0                 #   x, z or nearest = [x, z]
    plane_position = [x, z] # instead: G assigned (both modes, no theta)

Every problem in a file is a ValueError "<file>:<line>: <where>: <problem>", where names the
field as written in the file (e.g. `[assign] planes[0].normal`) and the line is where that
field is written (found in the text: without it when it cannot be found).

Any units: the engine solves the problem in its own dimensionless frame (lengths divided by
the RMS distance of the base anchors to their centroid, forces by |load|, as
`IgpProblem.dimensionless` does); the magnitudes are bounded as a robot's (dgpsolver.robot).
"""

from __future__ import annotations

import math
import os
import re
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
import numpy.typing as npt

from .. import _core
from ..engine import shown
from ..robot import MAX_MAGNITUDE, MAX_RELATIVE_SIZE, MIN_MAGNITUDE, PathLike, _float_array, norm

# ---- orientations ---------------------------------------------------------------------


def rotation_from_rodrigues(e: npt.ArrayLike) -> np.ndarray:
    """R = (I - S)^-1 (I + S), S = skew(e): the thesis' Rodrigues parameters (e0 = 1)."""
    v = np.asarray(e, dtype=float)
    s = np.array([[0, -v[2], v[1]], [v[2], 0, -v[0]], [-v[1], v[0], 0]])
    return np.asarray(np.linalg.solve(np.eye(3) - s, np.eye(3) + s))


def rotation_from_quaternion(q: npt.ArrayLike) -> np.ndarray:
    q0, q1, q2, q3 = np.asarray(q, dtype=float) / np.linalg.norm(q)
    return np.array(
        [
            [q0 * q0 + q1 * q1 - q2 * q2 - q3 * q3, 2 * (q1 * q2 - q0 * q3), 2 * (q1 * q3 + q0 * q2)],
            [2 * (q1 * q2 + q0 * q3), q0 * q0 - q1 * q1 + q2 * q2 - q3 * q3, 2 * (q2 * q3 - q0 * q1)],
            [2 * (q1 * q3 - q0 * q2), 2 * (q2 * q3 + q0 * q1), q0 * q0 - q1 * q1 - q2 * q2 + q3 * q3],
        ]
    )


# ---- the problem ----------------------------------------------------------------------


@dataclass(frozen=True, eq=False)
class IgpProblem:
    """A robot without lengths and its assignment, in the engine's form (`assignment`)."""

    a: np.ndarray
    b: np.ndarray
    g: np.ndarray
    load: np.ndarray
    assignment: dict[str, Any]
    source: str = "<memory>"

    @property
    def cables(self) -> int:
        return int(self.a.shape[0])

    @property
    def length_unit(self) -> float:
        """The unit of lengths of the dimensionless form: the RMS distance of the base
        anchors to their centroid (1 for base anchors at one point, which the engine refuses)."""
        centred = self.a - self.a.mean(axis=0)
        big = float(np.abs(centred).max()) if centred.size else 0.0
        if big == 0.0 or not math.isfinite(big):
            return 1.0
        return big * float(np.sqrt(np.mean(np.sum(np.square(centred / big), axis=1))))

    @property
    def force_unit(self) -> float:
        unit = norm(self.load)
        return unit if unit > 0 else 1.0

    def dimensionless(self) -> IgpProblem:
        """The same problem with lengths divided by length_unit and forces by force_unit."""
        length, force = self.length_unit, self.force_unit
        return IgpProblem(
            a=self.a / length,
            b=self.b / length,
            g=self.g / length,
            load=self.load / force,
            assignment=scale_assignment(self.assignment, 1.0 / length),
            source=self.source,
        )


# The lengths in each form of the engine's assignment (the other entries are angles,
# directions or rotations).
_ASSIGNMENT_LENGTHS = {
    "AngleAndX": ("x",),
    "AngleAndZ": ("z",),
    "AngleAndNearest": ("x", "z"),
    "PlanarPosition": ("x", "z"),
}


def scale_assignment(assignment: Mapping[str, Any], factor: float) -> dict[str, Any]:
    """The engine's assignment with every length multiplied by `factor`."""
    ((kind, spec),) = assignment.items()
    if kind == "Spatial":
        planes = [
            {"point": [factor * v for v in p["point"]], "normal": list(p["normal"]), "offset": factor * p["offset"]}
            for p in spec["planes"]
        ]
        return {kind: {"rotation": spec["rotation"], "planes": planes}}
    return {kind: {k: factor * v if k in _ASSIGNMENT_LENGTHS[kind] else v for k, v in spec.items()}}


class FieldError(ValueError):
    """A problem with one field of the input, `where` as the messages name it: "a",
    "[assign] rodrigues", "[assign] planes[0].normal"; read_igp adds the file and the line."""

    def __init__(self, where: str, message: str):
        super().__init__(message)
        self.where = where


# Lengths of the assignment, for the bounds of _check_magnitudes: (where, what it is, if
# not the field's value itself, magnitude).
Lengths = list[tuple[str, str, float]]


def _check_magnitudes(problem: IgpProblem, lengths: Lengths) -> None:
    """The bounds of dgpsolver.robot, with the base anchors' spread as the unit of length;
    `lengths`: those of the assignment, named by the field that gives them."""
    limit = f"{MAX_MAGNITUDE:.0e}"
    if not all(np.all(np.isfinite(getattr(problem, name))) for name in ("a", "b", "g", "load")):
        return  # the engine names the value that is not finite
    for name in ("a", "b", "g", "load"):
        values = np.abs(getattr(problem, name))
        if values.size and values.max() > MAX_MAGNITUDE:
            what = "force" if name == "load" else "length"
            raise FieldError(
                name, f"{name}: a value is {values.max():.3g}, larger than {limit}: give it in a larger unit of {what}"
            )
    if problem.cables >= 2:
        unit = problem.length_unit
        if 0 < unit < MIN_MAGNITUDE:
            raise FieldError(
                "a",
                f"a: the base anchors' spread is {unit:.3g}, smaller than {MIN_MAGNITUDE:.0e}:"
                " give the robot in a smaller unit of length",
            )
        force = norm(problem.load)
        if 0 < force < MIN_MAGNITUDE:
            raise FieldError(
                "load",
                f"load: |load| is {force:.3g}, smaller than {MIN_MAGNITUDE:.0e}:"
                " give the load in a smaller unit of force",
            )
        values = [(name, "", float(np.abs(getattr(problem, name)).max())) for name in ("a", "b", "g")]
        for name, what, value in values + lengths:
            if value > MAX_RELATIVE_SIZE * unit:
                with np.errstate(over="ignore"):
                    ratio = value / unit
                raise FieldError(
                    name,
                    f"{name}{what}: {value:.3g} is {ratio:.3g} times the base anchors' spread,"
                    f" more than {MAX_RELATIVE_SIZE:.0e}: no equilibrium can be computed so far out",
                )


def _field_array(value: Any, where: str) -> np.ndarray:
    try:
        return _float_array(value, where)
    except ValueError as exc:
        raise FieldError(where, str(exc)) from None


def _vector(value: Any, where: str, size: int = 3) -> list[float]:
    array = _field_array(value, where)
    if array.shape != (size,):
        raise FieldError(where, f"{where} must have {size} numbers, got shape {array.shape}")
    if not np.all(np.isfinite(array)):
        raise FieldError(where, f"{where} has a non-finite value")
    return [float(v) for v in array]


def _number(value: Any, where: str) -> float:
    array = _field_array(value, where)
    if array.shape != () or not math.isfinite(float(array)):
        raise FieldError(where, f"{where} must be one finite number")
    return float(array)


def _plane_through(point: npt.ArrayLike, normal: npt.ArrayLike, on: Sequence[float]) -> dict[str, Any]:
    """The platform point `on` constrained to the plane through `point` with `normal`."""
    return {
        "point": list(on),
        "normal": [float(v) for v in np.asarray(normal, dtype=float)],
        "offset": float(np.dot(normal, point)),
    }


def _assignment(spec: Mapping[str, Any], g: list[float], cables: int) -> tuple[dict[str, Any], Lengths]:
    """The engine's assignment, and its lengths named by the fields that give them."""
    known = {
        "rotation",
        "rodrigues",
        "quaternion",
        "position",
        "line",
        "planes",
        "theta",
        "theta_deg",
        "mode",
        "x",
        "z",
        "nearest",
        "plane_position",
    }
    unknown = sorted(set(spec) - known)
    if unknown:
        raise ValueError(f"[assign]: unknown key {shown(unknown[0])} (known: {', '.join(sorted(known))})")
    planar_keys = {"theta", "theta_deg", "mode", "x", "z", "nearest", "plane_position"} & set(spec)
    if planar_keys:
        spatial_keys = set(spec) - planar_keys
        if spatial_keys:
            raise ValueError(f"[assign]: '{sorted(spatial_keys)[0]}' cannot be combined with the two-cable keys")
        planar = _planar_assignment(spec)
        ((kind, values),) = planar.items()
        return planar, [(f"[assign] {k}", "", abs(values[k])) for k in _ASSIGNMENT_LENGTHS[kind]]
    orientations = [k for k in ("rotation", "rodrigues", "quaternion") if k in spec]
    if len(orientations) > 1:
        raise ValueError(f"[assign]: give one orientation, not both '{orientations[0]}' and '{orientations[1]}'")
    rotation = None
    if orientations:
        key = orientations[0]
        if key == "rotation":
            r = _field_array(spec[key], "[assign] rotation")
            if r.shape != (3, 3):
                raise FieldError(key, f"[assign] rotation must be a 3 x 3 matrix (rows), got shape {r.shape}")
            with np.errstate(all="ignore"):
                error = float(np.abs(r.T @ r - np.eye(3)).max()) if np.all(np.isfinite(r)) else math.inf
                det = float(np.linalg.det(r)) if np.all(np.isfinite(r)) else math.nan
            if not error <= 1e-6 or not det > 0:
                raise FieldError(
                    "[assign] rotation",
                    f"[assign] rotation is not a rotation matrix (|R^T R - I| = {error:.1e}, det R = {det:.6g})",
                )
            rotation = r
        elif key == "rodrigues":
            e = _vector(spec[key], "[assign] rodrigues")
            with np.errstate(all="ignore"):
                rotation = rotation_from_rodrigues(e)
            if not np.all(np.isfinite(rotation)):  # R = (I - S)^-1 (I + S) overflows
                raise FieldError(
                    "[assign] rodrigues",
                    f"[assign] rodrigues {_listed(e)}: too large to give a"
                    " rotation (a turn by nearly 180 degrees): give it as a quaternion or a rotation",
                )
        else:
            q = _vector(spec[key], "[assign] quaternion", 4)
            with np.errstate(over="ignore"):
                length = float(np.linalg.norm(q))
            if length == 0:
                raise FieldError("[assign] quaternion", "[assign] quaternion is zero")
            if not math.isfinite(length):  # its norm overflows: the same turn, scaled down
                q = list(np.asarray(q) / float(np.max(np.abs(q))))
            rotation = rotation_from_quaternion(q)
    planes: list[dict[str, Any]] = []
    lengths: Lengths = []
    if "position" in spec:
        p = _vector(spec["position"], "[assign] position")
        planes += [_plane_through(p, np.eye(3)[k], g) for k in range(3)]
        lengths.append(("[assign] position", "", max(abs(v) for v in p)))
    if "line" in spec:
        line = spec["line"]
        if not isinstance(line, Mapping) or "point" not in line or "direction" not in line:
            raise FieldError("[assign] line", "[assign] line needs 'point' and 'direction'")
        p = _vector(line["point"], "[assign] line.point")
        u = np.asarray(_vector(line["direction"], "[assign] line.direction"))
        with np.errstate(over="ignore"):
            overflows = not math.isfinite(float(np.linalg.norm(u)))
        if overflows:  # the same direction, scaled down
            u = u / float(np.max(np.abs(u)))
        if np.linalg.norm(u) == 0:
            raise FieldError("[assign] line.direction", "[assign] line.direction has zero length")
        u = u / np.linalg.norm(u)
        helper = np.eye(3)[int(np.argmin(np.abs(u)))]
        n1 = np.cross(u, helper)
        n1 /= np.linalg.norm(n1)
        through = [_plane_through(p, n, g) for n in (n1, np.cross(u, n1))]
        lengths += [("[assign] line.point", "", abs(q["offset"]) / max(abs(v) for v in q["normal"])) for q in through]
        planes += through
    for k, plane in enumerate(spec.get("planes", [])):
        where = f"[assign] planes[{k}]"
        if not isinstance(plane, Mapping):
            raise FieldError(where, f"{where} must be a table with normal, offset and (optionally) point")
        for key in ("normal", "offset"):
            if key not in plane:
                raise FieldError(where, f"{where}: missing '{key}'")
        normal = _vector(plane["normal"], f"{where}.normal")
        if not any(normal):
            raise FieldError(f"{where}.normal", f"{where}.normal has zero length")
        if float(np.dot(normal, normal)) == 0.0:  # the engine would find no length in it
            raise FieldError(
                f"{where}.normal",
                f"{where}.normal {_listed(normal)} is too short (its squares"
                " vanish in floating point): scale the normal and the offset alike",
            )
        scale = max(abs(v) for v in normal)
        point = _vector(plane["point"], f"{where}.point") if "point" in plane else list(g)
        if "point" in plane:
            lengths.append((f"{where}.point", "", max(abs(v) for v in point)))
        offset = _number(plane["offset"], f"{where}.offset")
        lengths.append(
            (
                where,
                " (offset / largest component of the normal: how far the plane is from the origin)",
                abs(offset) / scale,
            )
        )
        planes.append({"point": point, "normal": normal, "offset": offset})
    assigned = 3 * (rotation is not None) + len(planes)
    if assigned != cables:
        raise ValueError(
            f"[assign]: a {cables}-cable robot needs {cables} assigned pose variables, got {assigned}"
            " (orientation 3, position 3, line 2, each plane 1)"
        )
    return {"Spatial": {"rotation": None if rotation is None else rotation.tolist(), "planes": planes}}, lengths


def _listed(values: Any) -> str:
    return "[" + ", ".join(repr(float(v)) for v in values) + "]"


def _planar_assignment(spec: Mapping[str, Any]) -> dict[str, Any]:
    if "plane_position" in spec:
        extra = sorted(set(spec) - {"plane_position"})
        if extra:
            raise ValueError(f"[assign]: plane_position assigns G; '{extra[0]}' is not needed")
        x, z = _vector(spec["plane_position"], "[assign] plane_position", 2)
        return {"PlanarPosition": {"x": x, "z": z}}
    if ("theta" in spec) == ("theta_deg" in spec):
        raise ValueError("[assign]: give the angle as theta (radians) or theta_deg")
    theta = (
        _number(spec["theta"], "[assign] theta")
        if "theta" in spec
        else math.radians(_number(spec["theta_deg"], "[assign] theta_deg"))
    )
    mode = spec.get("mode")
    if mode not in ("I", "II"):
        raise ValueError(f'[assign] mode must be "I" or "II" (operation mode), got {shown(mode)}')
    given = [k for k in ("x", "z", "nearest") if k in spec]
    if len(given) != 1:
        raise ValueError("[assign]: with theta give exactly one of x, z or nearest = [x, z]")
    if given[0] == "x":
        return {"AngleAndX": {"theta": theta, "mode": mode, "x": _number(spec["x"], "[assign] x")}}
    if given[0] == "z":
        return {"AngleAndZ": {"theta": theta, "mode": mode, "z": _number(spec["z"], "[assign] z")}}
    x, z = _vector(spec["nearest"], "[assign] nearest", 2)
    return {"AngleAndNearest": {"theta": theta, "mode": mode, "x": x, "z": z}}


def igp_problem(
    a: Any, b: Any, load: Any, assign: Mapping[str, Any], g: Any = (0.0, 0.0, 0.0), source: str = "<memory>"
) -> IgpProblem:
    """A problem from arrays and an assignment written as in the file's [assign] table."""
    arrays = {name: _float_array(value, name) for name, value in (("a", a), ("b", b), ("g", g), ("load", load))}
    if arrays["a"].ndim != 2 or arrays["a"].shape[1] != 3:
        raise ValueError(f"a must have shape (n, 3), got shape {arrays['a'].shape}")
    if not isinstance(assign, Mapping):
        raise ValueError("[assign] must be a table")
    n = arrays["a"].shape[0]
    problem = IgpProblem(assignment={"Spatial": {"rotation": None, "planes": []}}, source=source, **arrays)
    # the geometry checked as the engine will (placeholder lengths of the robot's size)
    unit = problem.length_unit if np.all(np.isfinite(arrays["a"])) else 1.0
    _core.validate_robot({**arrays, "lengths": np.full(n, unit)}, distinct_anchors=True)
    assignment, lengths = _assignment(assign, arrays["g"].tolist(), n)
    problem = IgpProblem(assignment=assignment, source=source, **arrays)
    _check_magnitudes(problem, lengths)
    return problem


def read_igp(path: PathLike) -> IgpProblem:
    """Read an IGP file (.json, else TOML; "-": standard input, either form); problems are
    ValueErrors "<file>[:<line>]: ..."."""
    from ..io.config import STDIN, _load_json, _load_toml, _Problem, _sniff, read_bytes

    name, raw = read_bytes(path)
    json_form = _sniff(raw) == ".json" if os.fspath(path) == STDIN else name.lower().endswith(".json")
    try:
        data = _load_json(raw) if json_form else _load_toml(raw)
    except _Problem as p:
        raise ValueError(f"{name}{'' if p.line is None else f':{p.line}'}: {p.message}") from None
    try:
        if not isinstance(data, Mapping):
            raise ValueError("expected a table with a, b, load and [assign]")
        for key in ("a", "b", "load", "assign"):
            if key not in data:
                raise ValueError(f"missing '{key}'")
        return igp_problem(
            data["a"], data["b"], data["load"], data["assign"], data.get("g", [0.0, 0.0, 0.0]), source=name
        )
    except FieldError as exc:
        line = field_line(raw.decode("utf-8-sig", errors="replace"), exc.where)
        raise ValueError(f"{name}{'' if line is None else f':{line}'}: {exc}") from None
    except ValueError as exc:
        raise ValueError(f"{name}: {exc}") from None


# A key as TOML or JSON write it: bare or quoted, then "=", ":", "]" (a table's header) or "."
# (a dotted key).
_KEY = r"""(?<![\w"'.-])["']?{}["']?\s*[=:\].]"""


def field_line(text: str, where: str) -> int | None:
    """The line of `text` (a TOML or JSON file) where the field `where` names is written:
    "a", "[assign] rodrigues", "[assign] planes[1].normal" (the second plane's normal). The
    parsers give no positions, so the keys are looked for in the text, each after the one
    before it, and a list index within that list's elements; None when not found."""
    path: list[str | int] = [
        int(k) if k else key
        for k, key in re.findall(r"\[(\d+)\]|([A-Za-z_]\w*)", where.replace("[assign]", "assign", 1))
    ]
    start, end, at = 0, len(text), None
    for part in path:
        if isinstance(part, int):
            if at is None:
                return None
            span = _element(text, at.end(), end, part)
            if span is None:
                return None
            start, end = span
            at = None
            continue
        at = _key(text, part, start, end)
        if at is None:
            return None
        start = at.end()
    position = at.start() if at is not None else _skip_blank(text, start, end)
    return text.count("\n", 0, position) + 1


def _skip_blank(text: str, pos: int, end: int) -> int:
    """The first position from `pos` that is neither white space nor in a comment."""
    while pos < end:
        if text[pos] == "#":
            newline = text.find("\n", pos, end)
            pos = end if newline < 0 else newline
        elif text[pos].isspace():
            pos += 1
        else:
            break
    return pos


def _key(text: str, key: str, start: int, end: int) -> re.Match[str] | None:
    """The first `key = ` (or `"key":`, `[key]`, `key.`) between start and end, outside comments."""
    pattern = re.compile(_KEY.format(re.escape(key)))
    for found in pattern.finditer(text, start, end):
        line_start = text.rfind("\n", 0, found.start()) + 1
        if "#" not in text[line_start : found.start()]:
            return found
    return None


def _element(text: str, start: int, end: int, index: int) -> tuple[int, int] | None:
    """(start, end) of element `index` of the array that follows a key at `start` (TOML or
    JSON: `[{...}, {...}]`), found by its brackets, strings and comments; None if there is none."""
    pos = start
    while pos < end and text[pos] in " \t=:":
        pos += 1
    if pos >= end or text[pos] != "[":
        return None
    depth, quote, element, element_start = 0, "", 0, pos + 1
    while pos < end:
        c = text[pos]
        if quote:
            if c == "\\":
                pos += 1
            elif c == quote:
                quote = ""
        elif c in "\"'":
            quote = c
        elif c == "#":
            newline = text.find("\n", pos, end)
            pos = end if newline < 0 else newline
            continue
        elif c in "[{":
            depth += 1
        elif c in "]}":
            depth -= 1
            if depth == 0:
                return (element_start, pos) if element == index else None
        elif c == "," and depth == 1:
            if element == index:
                return element_start, pos
            element, element_start = element + 1, pos + 1
        pos += 1
    return None
