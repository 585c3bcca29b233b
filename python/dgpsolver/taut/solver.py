"""Every equilibrium with a given group of taut cables (the engine's all-taut subproblem):
solve_taut, and its result as parallel arrays (SolutionSet, TautResult)."""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any, Callable

import numpy as np

from .. import _core
from ..engine import call, paths_heartbeat, seed_option, shown, threads_option
from ..robot import Robot, finite_results

METHODS = ("parameter", "parameter-then-general", "general")

_FIELDS = (
    "position",
    "quaternion",
    "rotation",
    "tensions",
    "is_real",
    "residual",
    "condition",
    "zero_tension_cable",
    "certified",
    "real_certified",
    "box_radius",
    "not_certified",
    "position_radius",
    "orientation_radius",
    "tension_radius",
    "multiplicity",
)


@dataclass(frozen=True, eq=False)
class SolutionSet:
    """k solutions as parallel arrays, one row per solution.

    position (k, 3): G in the fixed frame; quaternion (k, 4): (q0, q1, q2, q3), sign chosen
    canonically; rotation (k, 3, 3): maps platform-frame vectors to the fixed frame;
    tensions (k, m): tau of the taut cables in group order; is_real (k,); residual (k,):
    relative residual of the equations; condition (k,): condition number of the Jacobian;
    zero_tension_cable (k,): position in the group of the slack cable, -1 when none.
    Arrays are complex128, except in the subset returned by real(), where they are float64.

    The engine's certificates (Krawczyk's test in ball arithmetic): certified (k,) bool, a
    unique nonsingular solution is proven to lie in a box around the point; real_certified
    (k,) bool, the solution is proven real (its box is centred on the real space); box_radius
    (k,) float, the box's largest half-width over the coordinates, in the engine's
    dimensionless frame (lengths in mean cable lengths), NaN when not certified; position_radius,
    orientation_radius, tension_radius (k,) float: its half-widths around each coordinate of
    the position (length unit), of the quaternion and of the tensions (force unit, the largest
    over the cables), NaN when not certified; not_certified (k,) object: why a solution is
    not certified (a str), None when it is. A certified solution is reported as its box's
    centre.

    multiplicity (k,) int: the paths of the start system ending at the solution, 1 for a
    simple one. Above one (a singular solution of a special robot) the certificate is a
    region around the point proven to hold exactly that many solutions counted with
    multiplicity, none of them on a set of positive dimension (a reduction to one equation
    and the argument principle in ball arithmetic); the box radii are those of the region.
    """

    position: np.ndarray
    quaternion: np.ndarray
    rotation: np.ndarray
    tensions: np.ndarray
    is_real: np.ndarray
    residual: np.ndarray
    condition: np.ndarray
    zero_tension_cable: np.ndarray
    certified: np.ndarray
    real_certified: np.ndarray
    box_radius: np.ndarray
    not_certified: np.ndarray
    position_radius: np.ndarray
    orientation_radius: np.ndarray
    tension_radius: np.ndarray
    multiplicity: np.ndarray

    @classmethod
    def _from_core(cls, d: Mapping[str, Any]) -> SolutionSet:
        """From the engine's arrays, in the robot's units (an engine without certificates:
        nothing certified)."""
        k = len(d["position"])
        fields = {key: d[key] for key in _FIELDS[:8]}
        fields["certified"] = np.asarray(d.get("certified", np.zeros(k, bool)), dtype=bool)
        fields["real_certified"] = np.asarray(d.get("real_certified", np.zeros(k, bool)), dtype=bool)
        fields["box_radius"] = np.asarray(d.get("box_radius", np.full(k, np.nan)), dtype=np.float64)
        reasons = d.get("not_certified", ["the engine gave no certificate"] * k)
        fields["not_certified"] = np.empty(k, dtype=object)
        fields["not_certified"][:] = list(reasons)
        fields["position"] = finite_results(d["position"], "position")
        fields["tensions"] = finite_results(d["tensions"], "tension")
        for key in ("position_radius", "orientation_radius", "tension_radius"):
            fields[key] = np.asarray(d.get(key, np.full(k, np.nan)), dtype=np.float64)
        fields["multiplicity"] = np.asarray(d.get("multiplicity", np.ones(k, np.int64)), dtype=np.int64)
        return cls(**fields)

    def __len__(self) -> int:
        return int(self.position.shape[0])

    def _rows(self, mask: np.ndarray) -> dict[str, np.ndarray]:
        return {k: getattr(self, k)[mask] for k in _FIELDS}

    def select(self, mask: np.ndarray | Sequence[bool]) -> SolutionSet:
        """The solutions where `mask` (a (k,) bool array, or indices) holds, every array kept."""
        return SolutionSet(**self._rows(np.asarray(mask)))

    def real(self) -> SolutionSet:
        """The real solutions, with float64 position, quaternion, rotation and tensions."""
        rows = self._rows(np.asarray(self.is_real, dtype=bool))
        for k in ("position", "quaternion", "rotation", "tensions"):
            rows[k] = np.ascontiguousarray(rows[k].real)
        return SolutionSet(**rows)

    @property
    def rodrigues(self) -> np.ndarray:
        """(k, 3) Rodrigues parameters (e1, e2, e3) = (q1, q2, q3) / q0; inf where q0 == 0."""
        q = self.quaternion
        q0 = q[:, :1]
        out = np.full(q[:, 1:].shape, np.inf, dtype=q.dtype)
        np.divide(q[:, 1:], q0, out=out, where=np.broadcast_to(q0 != 0, out.shape))
        return out


@dataclass(frozen=True, eq=False)
class TautResult:
    """The report of one group of taut cables (group holds 0-based cable indices).

    expected / found: generic number of solutions with every tension nonzero and the number
    found; expected_zero_tension / found_zero_tension: the same for the isolated solutions
    with one zero tension (two taut cables only); complete: every expected solution found.

    certified: the solutions (zero-tension ones included) the engine certified (see
    SolutionSet); proven_complete: the certified, pairwise distinct solutions reach the
    generic counts, so no solution is missing (by the parameter continuation theorem: a
    member of a parametrised family has no more nonsingular isolated solutions than the
    generic member); verdict: "proven complete", "complete, not proven (why)", "not proven
    (...)" or "INCOMPLETE (found/expected)".

    special: solved as a special robot, every path to its end (found may then be below
    expected with the group complete: the other paths end at infinity or on sets of
    solutions, see verdict); unreachable: why two of the cables cannot both be taut, the
    group then has no real configuration, proven, and is not solved in the complex field
    ("" otherwise).
    """

    group: tuple[int, ...]
    expected: int
    found: int
    expected_zero_tension: int
    found_zero_tension: int
    complete: bool
    paths_tracked: int
    rounds: int
    used_general: bool
    solutions: SolutionSet
    zero_tension: SolutionSet
    certified: int = 0
    proven_complete: bool = False
    verdict: str = ""
    special: bool = False
    unreachable: str = ""

    @classmethod
    def _from_core(cls, d: Mapping[str, Any]) -> TautResult:
        verdict = d.get("verdict") or (
            "complete, not proven (no certificates)" if d["complete"] else f"INCOMPLETE ({d['found']}/{d['expected']})"
        )
        return cls(
            group=tuple(int(i) for i in d["group"]),
            expected=int(d["expected"]),
            found=int(d["found"]),
            expected_zero_tension=int(d["expected_zero_tension"]),
            found_zero_tension=int(d["found_zero_tension"]),
            complete=bool(d["complete"]),
            paths_tracked=int(d["paths_tracked"]),
            rounds=int(d["rounds"]),
            used_general=bool(d["used_general"]),
            solutions=SolutionSet._from_core(d["solutions"]),
            zero_tension=SolutionSet._from_core(d["zero_tension"]),
            certified=int(d.get("certified", 0)),
            proven_complete=bool(d.get("proven_complete", False)),
            verdict=str(verdict),
            special=bool(d.get("special", False)),
            unreachable=str(d.get("unreachable") or ""),
        )

    def summary(self) -> str:
        """A few lines: the group, the counts found against expected, and a warning when short."""
        cables = ", ".join(str(i + 1) for i in self.group)
        if self.unreachable or self.special:
            # no count against the generic one: the verdict says what the paths ended at
            singular = int(np.sum(self.solutions.multiplicity > 1))
            with_multiplicity = (
                f", {int(np.sum(self.solutions.multiplicity))} with multiplicity ({singular} singular)"
                if singular
                else ""
            )
            bound = f"({self.expected}, the generic count, is an upper bound here)"
            found = (
                f"not solved: {self.unreachable}"
                if self.unreachable
                else f"{self.found} found{with_multiplicity} {bound}"
            )
            return "\n".join(
                [f"taut cables: {cables}", f"solutions with every tension nonzero: {found}", f"verdict: {self.verdict}"]
            )
        counts = f"{self.found} found, {self.expected} expected ({len(self.solutions.real())} real)"
        lines = [f"taut cables: {cables}", f"solutions with every tension nonzero: {counts}"]
        if self.expected_zero_tension or self.found_zero_tension:
            lines.append(
                f"solutions with one zero tension: {self.found_zero_tension} found,"
                f" {self.expected_zero_tension} expected ({len(self.zero_tension.real())} real)"
            )
        general = ", general solve used" if self.used_general else ""
        lines.append(f"paths tracked: {self.paths_tracked} in {self.rounds} rounds{general}")
        if self.found != self.expected:
            lines.append(f"INCOMPLETE: found {self.found} of {self.expected} solutions")
        if self.found_zero_tension != self.expected_zero_tension:
            lines.append(
                f"INCOMPLETE: found {self.found_zero_tension} of {self.expected_zero_tension} zero-tension solutions"
            )
        counts_match = self.found == self.expected and self.found_zero_tension == self.expected_zero_tension
        if not self.complete and counts_match:
            lines.append("INCOMPLETE: the engine reports missing solutions")
        lines.append(f"certified: {self.certified} of {self.found + self.found_zero_tension} solutions")
        lines.append(f"verdict: {self.verdict}")
        return "\n".join(lines)


def solve_taut(
    robot: Robot,
    group: Sequence[int] | None = None,
    method: str = "parameter-then-general",
    threads: int | None = None,
    seed: int = 1,
    starts: Any = None,
    progress: Callable[[int, int], None] | None = None,
) -> TautResult:
    """Every equilibrium of `robot` with exactly the cables of `group` (0-based, default all) taut.

    method: "parameter", "parameter-then-general" or "general"; threads: size of a dedicated
    thread pool (default: the shared pool; counts above the machine's cores are cut to
    them); seed: seed of the engine's random choices, so a given seed gives the same result
    whatever the number of threads; starts: start systems adapted to the robot's family
    (dgpsolver.family_starts), for faster solves; progress(done, total): called every second
    or so while the engine runs, with the paths tracked and planned so far. A signal (Ctrl-C)
    cancels the engine's solve, which returns within about one path's time. Positions and
    tensions are in the robot's units.
    Raises ValueError for an invalid robot, group or option.
    """
    if not isinstance(robot, Robot):
        raise TypeError(f"robot must be a dgpsolver.Robot, got {type(robot).__name__}")
    group_list = None if group is None else [_index(i) for i in group]
    seed = seed_option(seed)
    threads = threads_option(threads)
    handle = _core.Progress()
    heartbeat = paths_heartbeat(progress, handle)
    d = call(
        _core.solve_taut,
        robot,
        group=group_list,
        method=method,
        threads=threads,
        seed=seed,
        starts=starts,
        handle=handle,
        heartbeat=heartbeat,
    )
    return TautResult._from_core(d)


def _index(i: Any) -> int:
    if isinstance(i, (bool, np.bool_)) or not isinstance(i, (int, np.integer)):
        raise ValueError(f"group must hold integer cable indices (0-based), got {i!r}")
    if i < 0:
        raise ValueError(f"invalid cable group: cable index {shown(int(i))} is negative")
    if i >= 2**32:  # the engine names the robot's cables; this only keeps the number convertible
        raise ValueError(f"invalid cable group: cable index {shown(int(i))} does not exist")
    return int(i)
