"""The whole direct geometrico-static problem (thesis section 5.1): every group of taut cables.

For an n-cable robot each group W of m taut cables is an m-m robot whose real equilibria are
classified by the flag S of section 5.1.1.2:

    -2 real but not admissible (a cable outside W would be longer than its length),
    -1 admissible, 0 admissible with nonnegative tensions, 1 feasible (also stable).

    >>> from dgpsolver import Robot, solve
    >>> result = solve(Robot.from_json("examples/table_5_3.json"))
    >>> for conf in result.configurations(min_flag=0): ...
"""

from __future__ import annotations

import json
from dataclasses import dataclass
from typing import Any, Callable, Mapping, Optional, Sequence

import numpy as np
import numpy.typing as npt

from . import _core
from .robot import Robot
from .taut import METHODS

FLAG_NAMES = {-3: "complex", -2: "not admissible", -1: "admissible", 0: "nonnegative tensions", 1: "feasible"}

# progress(done, total, current): called before each group with the name of the group about
# to be solved, and once at the end with current=None.
Progress = Callable[[int, int, Optional[str]], None]


def _array(value: Any, shape: tuple[int, ...]) -> np.ndarray:
    array = np.array(value, dtype=np.float64).reshape(shape)
    array.flags.writeable = False
    return array


def _optional_array(value: Any, shape: tuple[int, ...]) -> Optional[np.ndarray]:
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
    """

    group: tuple[int, ...]
    flag: int
    position: np.ndarray
    rotation: Optional[np.ndarray]
    quaternion: Optional[np.ndarray]
    tensions: np.ndarray
    stable: bool
    hessian_eigenvalues: np.ndarray
    residual: float
    admissible_fraction: Optional[float]

    @property
    def name(self) -> str:
        """The thesis name of the group, e.g. "3-245"."""
        return group_name(self.group)

    @property
    def rodrigues(self) -> Optional[np.ndarray]:
        """(e1, e2, e3) = (q1, q2, q3) / q0, the Rodrigues parameters with e0 = 1 (inf if q0 == 0)."""
        if self.quaternion is None:
            return None
        q = self.quaternion
        return q[1:] / q[0] if q[0] != 0 else np.full(3, np.inf)

    def origin(self, g: "npt.ArrayLike") -> np.ndarray:
        """Position of the platform-frame origin, given G's platform coordinates g."""
        if self.rotation is None:
            raise ValueError("one taut cable: the platform orientation, hence its origin, is free")
        return self.position - self.rotation @ np.asarray(g, dtype=np.float64)

    @classmethod
    def from_dict(cls, group: Sequence[int], d: Mapping[str, Any]) -> "Configuration":
        """From the engine's dict (or a to_dict() of this class)."""
        return cls(
            group=tuple(int(i) for i in group),
            flag=int(d["flag"]),
            position=_array(d["position"], (3,)),
            rotation=_optional_array(d["rotation"], (3, 3)),
            quaternion=_optional_array(d["quaternion"], (4,)),
            tensions=_array(d["tensions"], (-1,)),
            stable=bool(d["stable"]),
            hessian_eigenvalues=_array(d["hessian_eigenvalues"], (-1,)),
            residual=float(d["residual"]),
            admissible_fraction=None if d.get("admissible_fraction") is None else float(d["admissible_fraction"]),
        )


def group_name(group: Sequence[int]) -> str:
    """Thesis naming of a group of (0-based) cables: size, then the 1-based cables: [1, 3, 4] -> "3-245"."""
    return f"{len(group)}-" + "".join(str(i + 1) for i in group)


@dataclass(frozen=True, eq=False)
class GroupResult:
    """The equilibria with exactly the cables of `group` (0-based) taut.

    expected / found: generic number of solutions in the complex field with every tension
    nonzero, and the number found; expected_zero_tension / found_zero_tension: the same for
    the isolated solutions with a zero tension (two cables); all four are None for one
    cable (closed form). complex: number of non-real solutions; configurations: every real one.
    """

    group: tuple[int, ...]
    expected: Optional[int]
    found: Optional[int]
    expected_zero_tension: Optional[int]
    found_zero_tension: Optional[int]
    complete: bool
    complex: int
    used_general: bool
    paths_tracked: int
    configurations: tuple[Configuration, ...]

    @property
    def name(self) -> str:
        return group_name(self.group)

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
    def _from_core(cls, d: Mapping[str, Any]) -> "GroupResult":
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
        )


@dataclass(frozen=True, eq=False)
class DgpResult:
    """Every group's equilibria, in the order of cable_groups (by size, then lexicographic)."""

    robot: Robot
    groups: tuple[GroupResult, ...]
    method: str
    seed: int

    @property
    def complete(self) -> bool:
        return all(g.complete for g in self.groups)

    @property
    def incomplete(self) -> list[GroupResult]:
        return [g for g in self.groups if not g.complete]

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
        """The JSON document of result.json (see schema.md)."""
        from .output import result_document

        return result_document(self)

    def to_json(self) -> str:
        from .output import dumps

        return dumps(self.to_dict())

    @classmethod
    def from_json(cls, text: str) -> "DgpResult":
        """The inverse of to_json (and the reader of result.json)."""
        from .output import result_from_document

        return result_from_document(json.loads(text))

    def write(self, folder: str, *, source: Optional[str] = None, plots: bool = False) -> None:
        """Write the output folder (see output.write_results)."""
        from .output import write_results

        write_results(self, folder, source=source, plots=plots)


def cable_groups(n: int, sizes: Optional[Sequence[int]] = None) -> list[list[int]]:
    """Every group of taut cables (0-based) of an n-cable robot with the given sizes (default all)."""
    return _core.cable_groups(n, None if sizes is None else [int(s) for s in sizes])


FamilyStarts = _core.FamilyStarts


def family_starts(centre: Robot, sizes: Optional[Sequence[int]] = None, seed: int = 1,
                  threads: Optional[int] = None) -> "_core.FamilyStarts":
    """Start systems adapted to the family of robots around `centre`, for `solve(starts=...)`.

    For each group of taut cables (sizes 2..6 of `sizes`, default all), every solution at a
    complex parameter point 3% away from `centre`'s. Robots of the family (the samples of a
    design study around it) then solve several times faster, with the same solutions. It
    costs about one solve of `centre`; groups whose adapted set would be incomplete are left
    out and keep the generic start. The object pickles, so it can be sent to workers.
    """
    if not isinstance(centre, Robot):
        raise TypeError(f"centre must be a dgpsolver.Robot, got {type(centre).__name__}")
    groups = [g for g in cable_groups(centre.cables, sizes) if len(g) >= 2]
    return _core.family_starts_for(centre.a, centre.b, centre.g, centre.load, centre.lengths, groups,
                                   threads=threads, seed=int(seed))


def solve(
    robot: Robot,
    sizes: Optional[Sequence[int]] = None,
    method: str = "parameter-then-general",
    threads: Optional[int] = None,
    seed: int = 1,
    progress: Optional[Progress] = None,
    nsolmiss: int = 1,
    tracker: Optional[Mapping[str, float]] = None,
    starts: Optional["_core.FamilyStarts"] = None,
) -> DgpResult:
    """Every equilibrium of `robot`: each group of taut cables with a size in `sizes` (default all).

    method: "parameter", "parameter-then-general" or "general" (DGP-Solver's Method Type);
    with "parameter-then-general" the general solve is run for a group only when the
    parameter homotopy misses at least `nsolmiss` solutions (DGP-Solver's NSolMiss). threads:
    worker threads of each group's solve (default all cores); seed: the engine's random
    choices (same seed, same result, whatever the threads); tracker: path-tracking settings
    (max_steps, max_corrector_iterations, corrector_tolerance, min_step, max_step); starts:
    start systems adapted to the robot's family (`family_starts`), for faster solves.
    Raises ValueError for an invalid robot or option.
    """
    if not isinstance(robot, Robot):
        raise TypeError(f"robot must be a dgpsolver.Robot, got {type(robot).__name__}")
    if method not in METHODS:
        raise ValueError(f"invalid option: unknown method {method!r} (use {', '.join(METHODS)})")
    if isinstance(seed, bool) or not isinstance(seed, (int, np.integer)) or not 0 <= seed < 2**64:
        raise ValueError(f"invalid option: seed must be an integer between 0 and 2**64 - 1, got {seed!r}")
    if isinstance(nsolmiss, bool) or not isinstance(nsolmiss, (int, np.integer)) or nsolmiss < 1:
        raise ValueError(f"invalid option: nsolmiss must be a positive integer, got {nsolmiss!r}")
    groups = cable_groups(robot.cables, sizes)
    tracker_dict = None if tracker is None else dict(tracker)

    def solve_group(group: list[int], group_method: str) -> GroupResult:
        d = _core.solve_group_equilibria(
            robot.a, robot.b, robot.g, robot.load, robot.lengths, group,
            method=group_method, threads=threads, seed=int(seed), tracker=tracker_dict, starts=starts,
        )
        return GroupResult._from_core(d)

    results = []
    for done, group in enumerate(groups):
        if progress:
            progress(done, len(groups), group_name(group))
        if method == "parameter-then-general" and nsolmiss > 1 and len(group) > 1:
            # The engine corrects whenever one solution is missing; NSolMiss asks for more first.
            result = solve_group(group, "parameter")
            if _missing(result) >= nsolmiss:
                result = solve_group(group, method)
        else:
            result = solve_group(group, method)
        results.append(result)
    if progress:
        progress(len(groups), len(groups), None)
    return DgpResult(robot=robot, groups=tuple(results), method=method, seed=int(seed))


def _missing(g: GroupResult) -> int:
    return (g.expected or 0) - (g.found or 0) + (g.expected_zero_tension or 0) - (g.found_zero_tension or 0)
