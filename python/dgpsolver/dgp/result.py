"""The result of `dgpsolver.solve`: every group's real equilibria (Configuration), each group's
counts (GroupResult) and the whole (DgpResult), which reads and writes result.json and the
output folder through dgpsolver.io.output.

Each real equilibrium of a group W of m taut cables (an m-m robot) is classified by the
flag S of thesis section 5.1.1.2:

    -2 real but not admissible (a cable outside W would be longer than its length),
    -1 admissible, 0 admissible with nonnegative tensions, 1 feasible (also stable).
"""

from __future__ import annotations

import json
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
import numpy.typing as npt

from ..counts import GENERIC_COUNTS
from ..io.output import RESULT_FORMAT, dumps, result_document, write_results
from ..robot import Robot, finite_results

FLAG_NAMES = {-3: "complex", -2: "not admissible", -1: "admissible", 0: "nonnegative tensions", 1: "feasible"}


def _array(value: Any, shape: tuple[int, ...]) -> np.ndarray:
    array = np.array(value, dtype=np.float64).reshape(shape)
    array.flags.writeable = False
    return array


def _optional_array(value: Any, shape: tuple[int, ...]) -> np.ndarray | None:
    return None if value is None else _array(value, shape)


@dataclass(frozen=True, eq=False)
class Configuration:
    """One real equilibrium with the cables of `group` (0-based) taut.

    position: G in the fixed frame; rotation (3, 3): maps platform-frame vectors to the fixed
    frame, and quaternion (q0, q1, q2, q3): both None for one taut cable, whose platform is
    free to turn about the cable; tensions (n,): every cable, 0 for the slack ones;
    hessian_eigenvalues: of the reduced Hessian (dimensionless), positive for a stable
    equilibrium; residual: relative residual of the equations; admissible_fraction: one taut
    cable only, the fraction of the free rotation in which every other cable is slack.
    certified: the engine proved (Krawczyk's test in ball arithmetic) that a unique
    nonsingular solution lies in a small box around this one; real_certified: and that it is
    real. The configuration reported is the box's centre. box_radius: the box's largest
    half-width over the coordinates in the engine's dimensionless frame; position_radius
    (length unit), orientation_radius (quaternion) and tension_radius (force unit, the largest
    over the cables): its half-widths around each coordinate of the position, of the
    quaternion and of the tensions. None when the engine does not give them (one taut cable,
    solved in closed form, counts as certified). False / None for results read from files
    written before certificates.
    multiplicity: the paths of the start system ending there, above one for a singular
    solution of a special robot; it is then certified by a region proven to hold that many
    solutions counted with multiplicity, and the radii are those of the region.
    """

    group: tuple[int, ...]
    flag: int
    position: np.ndarray
    rotation: np.ndarray | None
    quaternion: np.ndarray | None
    tensions: np.ndarray
    stable: bool
    hessian_eigenvalues: np.ndarray
    residual: float
    admissible_fraction: float | None
    certified: bool = False
    real_certified: bool = False
    multiplicity: int = 1
    box_radius: float | None = None
    position_radius: float | None = None
    orientation_radius: float | None = None
    tension_radius: float | None = None

    @property
    def name(self) -> str:
        """The thesis name of the group, e.g. "3-245"."""
        return group_name(self.group)

    @property
    def rodrigues(self) -> np.ndarray | None:
        """(e1, e2, e3) = (q1, q2, q3) / q0, the Rodrigues parameters with e0 = 1 (inf if q0 == 0)."""
        if self.quaternion is None:
            return None
        q = self.quaternion
        return q[1:] / q[0] if q[0] != 0 else np.full(3, np.inf)

    def origin(self, g: npt.ArrayLike) -> np.ndarray:
        """Position of the platform-frame origin, given G's platform coordinates g."""
        if self.rotation is None:
            raise ValueError("one taut cable: the platform orientation, hence its origin, is free")
        return np.asarray(self.position - self.rotation @ np.asarray(g, dtype=np.float64))

    @classmethod
    def from_dict(cls, group: Sequence[int], d: Mapping[str, Any]) -> Configuration:
        """From the engine's dict (or a to_dict() of this class), in the robot's units."""
        return cls(
            group=tuple(int(i) for i in group),
            flag=int(d["flag"]),
            position=_array(finite_results(_array(d["position"], (3,)), "position"), (3,)),
            rotation=_optional_array(d["rotation"], (3, 3)),
            quaternion=_optional_array(d["quaternion"], (4,)),
            tensions=_array(finite_results(_array(d["tensions"], (-1,)), "tension"), (-1,)),
            stable=bool(d["stable"]),
            hessian_eigenvalues=_array(d["hessian_eigenvalues"], (-1,)),
            residual=float(d["residual"]),
            admissible_fraction=None if d.get("admissible_fraction") is None else float(d["admissible_fraction"]),
            certified=bool(d.get("certified", False)),
            real_certified=bool(d.get("real_certified", False)),
            multiplicity=int(d.get("multiplicity", 1)),
            box_radius=_optional_radius(d.get("box_radius")),
            position_radius=_optional_radius(d.get("position_radius")),
            orientation_radius=_optional_radius(d.get("orientation_radius")),
            tension_radius=_optional_radius(d.get("tension_radius")),
        )


def _optional_radius(value: Any) -> float | None:
    """A half-width (None when absent or not finite)."""
    if value is None:
        return None
    radius = float(value)
    return radius if np.isfinite(radius) else None


def group_name(group: Sequence[int]) -> str:
    """Thesis naming of a group of (0-based) cables: size, then the 1-based cables: [1, 3, 4] -> "3-245"."""
    return f"{len(group)}-" + "".join(str(i + 1) for i in group)


@dataclass(frozen=True, eq=False)
class GroupResult:
    """The equilibria with exactly the cables of `group` (0-based) taut.

    expected / found: generic number of solutions in the complex field with every tension
    nonzero, and the number found; expected_zero_tension / found_zero_tension: the same for
    the isolated solutions with a zero tension (two cables); all four are None for one
    cable (closed form). complex: number of non-real solutions; configurations: every real one;
    solved: False for a group left unsolved by a time limit (then found is 0 and complete False).
    proven_complete: every solution of the group is certified and they reach the generic
    counts, so none is missing (one taut cable: closed form); verdict: "proven complete",
    "proven complete (closed form)", "complete, not proven (why)", "not proven (...)" or
    "INCOMPLETE (found/expected)". False / "" for results read from files written before
    certificates.
    paths: paths tracked from the start system; finite / isolated: isolated finite solutions
    counted with multiplicity / distinct; singular: distinct singular ones; at_infinity (of
    which at_infinity_confirmed by the end game), failed: paths; special: solved as a special
    robot, every path to its end (the counts then say what the end points are, and found may
    be below expected with the group complete); positive_dimensional: one dict per set of
    solutions of positive dimension (dimension, paths, moves, real_point or None);
    unreachable: why two of the cables cannot both be taut (a side of the quadrilateral
    A_i B_i B_j A_j longer than the other three together): the group has no real configuration, proven, and its
    complex solutions are not computed (found 0, paths 0); "" otherwise.
    """

    group: tuple[int, ...]
    expected: int | None
    found: int | None
    expected_zero_tension: int | None
    found_zero_tension: int | None
    complete: bool
    complex: int
    used_general: bool
    paths_tracked: int
    configurations: tuple[Configuration, ...]
    solved: bool = True
    proven_complete: bool = False
    verdict: str = ""
    paths: int = 0
    finite: int = 0
    isolated: int = 0
    singular: int = 0
    at_infinity: int = 0
    at_infinity_confirmed: int = 0
    failed: int = 0
    special: bool = False
    positive_dimensional: tuple[dict[str, Any], ...] = ()
    unreachable: str = ""

    @property
    def name(self) -> str:
        return group_name(self.group)

    @property
    def status(self) -> str:
        """ "proven complete", "complete, not proven" or "incomplete"."""
        return "proven complete" if self.proven_complete else "complete, not proven" if self.complete else "incomplete"

    def count(self, min_flag: int) -> int:
        return sum(c.flag >= min_flag for c in self.configurations)

    @property
    def real(self) -> int:
        return len(self.configurations)

    @property
    def admissible(self) -> int:
        return self.count(-1)

    @property
    def nonnegative(self) -> int:
        return self.count(0)

    @property
    def feasible(self) -> int:
        return self.count(1)

    @classmethod
    def _from_core(cls, d: Mapping[str, Any]) -> GroupResult:
        group = tuple(int(i) for i in d["group"])
        taut = d["taut"] or {}
        return cls(
            group=group,
            expected=taut.get("expected"),
            found=taut.get("found"),
            expected_zero_tension=taut.get("expected_zero_tension"),
            found_zero_tension=taut.get("found_zero_tension"),
            complete=bool(d["complete"]),
            complex=int(d["complex"]),
            used_general=bool(taut.get("used_general", False)),
            paths_tracked=int(taut.get("paths_tracked", 0)),
            configurations=tuple(Configuration.from_dict(group, e) for e in d["real"]),
            proven_complete=bool(d.get("proven_complete", False)),
            verdict=str(
                d.get("verdict")
                or (
                    "complete, not proven (no certificates)"
                    if d["complete"]
                    else f"INCOMPLETE ({taut.get('found')}/{taut.get('expected')})"
                )
            ),
            **_path_counts(taut),
        )


def _path_counts(d: Mapping[str, Any]) -> dict[str, Any]:
    """What the paths of a group's solve ended at, from the engine's report or result.json
    (real points of sets of solutions in the robot's units)."""
    counts = {
        k: int(d.get(k) or 0)
        for k in ("paths", "finite", "isolated", "singular", "at_infinity", "at_infinity_confirmed", "failed")
    }

    def as_floats(c: Mapping[str, Any]) -> dict[str, Any]:
        point = c.get("real_point")
        if point is not None:
            point = {key: [float(v) for v in point[key]] for key in ("position", "quaternion", "tensions")}
        return {**c, "real_point": point}

    return {
        **counts,
        "special": bool(d.get("special", False)),
        "unreachable": str(d.get("unreachable") or ""),
        "positive_dimensional": tuple(as_floats(c) for c in d.get("positive_dimensional") or ()),
    }


def unsolved_group(group: Sequence[int]) -> GroupResult:
    """The report of a group of two or more cables that was not solved (a time limit)."""
    expected, zero_tension = GENERIC_COUNTS[len(group)]
    return GroupResult(
        group=tuple(int(i) for i in group),
        expected=expected,
        found=0,
        expected_zero_tension=zero_tension,
        found_zero_tension=0,
        complete=False,
        complex=0,
        used_general=False,
        paths_tracked=0,
        configurations=(),
        solved=False,
        proven_complete=False,
        verdict=f"INCOMPLETE (0/{expected}, not solved: time limit)",
    )


@dataclass(frozen=True, eq=False)
class DgpResult:
    """Every group's equilibria, in the order of cable_groups (by size, then lexicographic);
    unsolved: the names of the groups a time limit left unsolved."""

    robot: Robot
    groups: tuple[GroupResult, ...]
    method: str
    seed: int
    unsolved: tuple[str, ...] = ()

    @property
    def complete(self) -> bool:
        return all(g.complete for g in self.groups)

    @property
    def incomplete(self) -> list[GroupResult]:
        return [g for g in self.groups if not g.complete]

    @property
    def proven_complete(self) -> bool:
        """Every group proven complete: no equilibrium of the robot is missing."""
        return all(g.proven_complete for g in self.groups)

    @property
    def not_proven(self) -> list[GroupResult]:
        """The groups not proven complete (the incomplete ones among them)."""
        return [g for g in self.groups if not g.proven_complete]

    def configurations(self, min_flag: int = 0) -> list[Configuration]:
        """Every configuration with flag >= min_flag (default: admissible, nonnegative tensions)."""
        return [c for g in self.groups for c in g.configurations if c.flag >= min_flag]

    def group(self, name: str) -> GroupResult:
        """The group named as in the thesis, e.g. result.group("3-245")."""
        for g in self.groups:
            if g.name == name:
                return g
        raise KeyError(name)

    def to_dict(self) -> dict[str, Any]:
        """The JSON document of result.json (see io/schema.md)."""
        return result_document(self)

    def to_json(self) -> str:
        return dumps(self.to_dict())

    @classmethod
    def from_json(cls, text: str) -> DgpResult:
        """The inverse of to_json (and the reader of result.json)."""
        return result_from_document(json.loads(text))

    def write(
        self,
        folder: str,
        *,
        source: str | None = None,
        plots: bool = False,
        overwrite: bool = False,
        html: bool = False,
    ) -> None:
        """Write the output folder (see io.output.write_results); overwrite=True replaces a
        folder that holds an earlier output folder (with its result.json), nothing else;
        html=True adds view.html, the interactive 3-D view."""
        write_results(self, folder, source=source, plots=plots, overwrite=overwrite, html=html)


def result_from_document(doc: dict[str, Any]) -> DgpResult:
    """A DgpResult from a result.json document (infinite Rodrigues parameters come back as
    computed from the quaternion)."""
    if doc.get("format") != RESULT_FORMAT:
        raise ValueError(f"not a {RESULT_FORMAT} document")
    groups = []
    for gd in doc["groups"]:
        group = tuple(i - 1 for i in gd["group"])
        groups.append(
            GroupResult(
                group=group,
                expected=gd["expected"],
                found=gd["found"],
                expected_zero_tension=gd["expected_zero_tension"],
                found_zero_tension=gd["found_zero_tension"],
                complete=gd["complete"],
                complex=gd["complex"],
                used_general=gd["used_general"],
                paths_tracked=gd["paths_tracked"],
                configurations=tuple(Configuration.from_dict(group, c) for c in gd["configurations"]),
                solved=gd.get("solved", True),
                proven_complete=bool(gd.get("proven_complete", False)),
                verdict=str(gd.get("verdict", "")),
                **_path_counts(gd.get("ends") or {}),
            )
        )
    return DgpResult(
        robot=Robot.from_dict(doc["robot"]),
        groups=tuple(groups),
        method=doc["method"],
        seed=doc["seed"],
        unsolved=tuple(doc.get("unsolved", ())),
    )
