"""The grid of a map and what is computed at each of its points.

A map varies two cable lengths of a robot over a grid (`--vary rho1=9.5:10.5:100`: cable 1
from 9.5 to 10.5 in 100 evenly spaced values, both ends included), the other lengths as in
the robot's file. At each grid point the robot with those lengths is solved over every
group of taut cables (dgpsolver.solve), and the point's row says:

    stable          the number of feasible equilibria (admissible, nonnegative tensions, stable:
                    flag 1), every group of taut cables counted; 2 or more: the robot is
                    ambiguous there, it may rest in any of them
    nonnegative     the number of admissible equilibria with nonnegative tensions (flag >= 0)
    lowest_group    the taut cables of the feasible equilibrium of lowest potential
                    U = -F . x_G (F the load, x_G the position of G), thesis-style "3-134";
                    null where no equilibrium is feasible
    lowest_potential  its U; lowest_x, lowest_y, lowest_z its G
    tension_margin  its smallest taut-cable tension divided by |F| (how far it is from a
                    cable going slack); null where no equilibrium is feasible
    incomplete      the number of groups whose complete solution set was not found (their
                    names in incomplete_groups): the counts of that point may be short
    proven          every group proven complete (certificates), so no equilibrium is missing

Each point's counts are those of dgpsolver.solve at its lengths, computed with fewer solves:
a group of taut cables holding neither varied cable has the same real solutions all over
the map, one holding one of them the same along the other axis (its equations hold only
its own cables' lengths), so those are solved once (or once per value) and classified
again at each point (admissibility asks the slack cables to be no longer than their
lengths, which vary); only the groups holding both varied cables, and the one-cable groups
(closed form), are solved at every point. The same seed gives the same rows whatever the
thread or worker that computes them: every group is one solve on one engine thread, from
the same start systems.

A map over the position of G (`--vary x=... --vary y=... --at z=...`, a 3-cable robot)
solves the inverse problem with G assigned at each point instead; position_row says what
its rows hold.
"""

from __future__ import annotations

import itertools
import math
import re
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from .. import _core
from ..dgp import Configuration, FamilyStarts, GroupResult, cable_groups, group_name, solve
from ..engine import call
from ..igp import igp_problem, solve_igp
from ..robot import Robot

CLASSIFY_TOLERANCE = 1e-9  # dgp-core equilibria::CLASSIFY_TOLERANCE

MAX_POINTS_PER_AXIS = 2000
MAX_POINTS = 1_000_000

# name=start:stop:count, e.g. rho1=9.5:10.5:100
_SPEC = re.compile(r"\s*([A-Za-z_][A-Za-z0-9_]*)\s*=\s*([^:]*):([^:]*):([^:]*)\s*")
_LENGTH = re.compile(r"rho([1-9][0-9]*)")
_NUMBER = re.compile(r"[+-]?([0-9]+\.?[0-9]*|\.[0-9]+)([eE][+-]?[0-9]+)?")
_COUNT = re.compile(r"[0-9]+")
EXAMPLE = "e.g. --vary rho1=9.5:10.5:100, or x=-1:1:50 for G"


POSITION_NAMES = ("x", "y", "z")


@dataclass(frozen=True)
class Axis:
    """One varied parameter: `name` (rho<k>, the length of cable k, 1-based; or x, y, z, a
    coordinate of G), `count` evenly spaced values from `start` to `stop`, both included."""

    name: str
    start: float
    stop: float
    count: int

    @property
    def is_length(self) -> bool:
        return _LENGTH.fullmatch(self.name) is not None

    @property
    def cable(self) -> int:
        """The 0-based cable whose length varies (-1 for a coordinate of G)."""
        match = _LENGTH.fullmatch(self.name)
        return int(match.group(1)) - 1 if match else -1

    @property
    def coordinate(self) -> int:
        """0, 1, 2 for x, y, z (-1 for a cable length)."""
        return POSITION_NAMES.index(self.name) if self.name in POSITION_NAMES else -1

    @property
    def values(self) -> np.ndarray:
        return np.linspace(self.start, self.stop, self.count)

    @property
    def centre(self) -> float:
        return (self.start + self.stop) / 2

    @property
    def label(self) -> str:
        return f"{self.name} (length of cable {self.cable + 1})" if self.is_length else f"{self.name} of G"

    def spec(self) -> str:
        """The --vary text of this axis, its numbers written exactly (shortest round trip)."""
        return f"{self.name}={_exact(self.start)}:{_exact(self.stop)}:{self.count}"


def _exact(x: float) -> str:
    text = repr(float(x))
    return text[:-2] if text.endswith(".0") else text


def parse_vary(text: str, cables: int | None = None) -> Axis:
    """An Axis from `rho<k>=START:STOP:N` (or `x=...`, `y=...`, `z=...`); a bad one is a
    one-line ValueError that quotes it and says what is wrong. With `cables`, k must name
    one of the robot's cables."""
    quoted = repr(text if len(text) <= 60 else text[:30] + "..." + text[-20:])
    match = _SPEC.fullmatch(text)
    if not match:
        raise ValueError(f"--vary {quoted}: expected NAME=START:STOP:N ({EXAMPLE})")
    name, start_text, stop_text, count_text = match.groups()
    length = _LENGTH.fullmatch(name)
    if not length and name not in POSITION_NAMES:
        raise ValueError(
            f"--vary {quoted}: {name[:20]} is not a parameter; use rho1, rho2, ... (a cable's length)"
            " or x, y, z (the position of G)"
        )
    if length and cables is not None and not 1 <= int(length.group(1)) <= cables:
        raise ValueError(f"--vary {quoted}: the robot has {cables} cables, there is no cable {int(length.group(1))}")
    values = []
    for what, part in (("START", start_text), ("STOP", stop_text)):
        part = part.strip()
        if not _NUMBER.fullmatch(part) or not math.isfinite(float(part)):
            raise ValueError(f"--vary {quoted}: {what} {part[:20]!r} is not a number ({EXAMPLE})")
        value = float(part)
        if length and value <= 0:
            raise ValueError(f"--vary {quoted}: {what} {part[:20]} is not a positive cable length")
        values.append(value)
    count_text = count_text.strip()
    if not _COUNT.fullmatch(count_text):
        raise ValueError(f"--vary {quoted}: N {count_text[:20]!r} is not a whole number of points ({EXAMPLE})")
    count = int(count_text)
    if not 2 <= count <= MAX_POINTS_PER_AXIS:
        raise ValueError(f"--vary {quoted}: N is {count}, it must be between 2 and {MAX_POINTS_PER_AXIS}")
    if values[0] == values[1]:
        raise ValueError(f"--vary {quoted}: START and STOP are equal, the axis would be one point")
    return Axis(name=name, start=values[0], stop=values[1], count=count)


def check_axes(axes: Sequence[Axis], robot: Robot) -> tuple[Axis, Axis]:
    """Two axes, both cable lengths (two different cables of the robot) or both coordinates
    of G (two different ones, a 3-cable robot), at most MAX_POINTS points in all."""
    if len(axes) != 2:
        raise ValueError(
            f"--vary: a map has two axes, {len(axes)} given (e.g. --vary rho1=9.5:10.5:100 --vary rho3=11:12:100)"
        )
    first, second = axes
    if first.is_length != second.is_length:
        raise ValueError(f"--vary: {first.name} and {second.name}: vary two cable lengths or two coordinates of G")
    for axis in axes:
        if axis.is_length and not 0 <= axis.cable < robot.cables:
            raise ValueError(
                f"--vary {axis.name}: the robot has {robot.cables} cables, there is no cable {axis.cable + 1}"
            )
    if first.name == second.name:
        raise ValueError(
            f"--vary: both axes vary {first.name}; vary two different {'cables' if first.is_length else 'coordinates'}"
        )
    if not first.is_length and robot.cables != 3:
        raise ValueError(
            f"--vary {first.name}, {second.name}: a map over the position of G (the inverse problem with"
            f" G assigned) needs a 3-cable robot, this one has {robot.cables}"
        )
    if first.count * second.count > MAX_POINTS:
        raise ValueError(f"--vary: {first.count} x {second.count} points, more than {MAX_POINTS:,}")
    return first, second


def robot_at(robot: Robot, axes: Sequence[Axis], values: Sequence[float]) -> Robot:
    """The robot with the varied lengths set to `values`."""
    lengths = robot.lengths.copy()
    for axis, value in zip(axes, values):
        lengths[axis.cable] = value
    return Robot(a=robot.a, b=robot.b, g=robot.g, load=robot.load, lengths=lengths)


def dependence(group: Sequence[int], axes: Sequence[Axis]) -> tuple[int, ...]:
    """The axes whose values the real solutions of `group` depend on: the taut equations of
    a group of two or more cables hold only its own lengths, so a group holding neither
    varied cable is solved once for the whole map, one holding a single one once per value
    of that axis. One taut cable (closed form, its admissibility a range of free rotations
    that every length bounds) is solved at every point."""
    if len(group) == 1:
        return tuple(range(len(axes)))
    return tuple(k for k, axis in enumerate(axes) if axis.cable in group)


def solve_group(robot: Robot, group: Sequence[int], method: str, seed: int, starts: FamilyStarts | None) -> GroupResult:
    """One group of taut cables of `robot`, on one engine thread, as dgpsolver.solve does it."""
    d = call(
        _core.solve_group_equilibria,
        robot,
        list(group),
        method=method,
        threads=1,
        seed=seed,
        starts=starts,
    )
    return GroupResult._from_core(d)


@dataclass(frozen=True, eq=False)
class Classifiable:
    """A group's real solutions, ready to be classified at any lengths outside the group:
    distances[c, k] = |A_k - B_k| at solution c (the poses do not change with those
    lengths), and whether its tensions are nonnegative and it is stable."""

    result: GroupResult
    distances: np.ndarray
    nonnegative: np.ndarray
    stable: np.ndarray

    @classmethod
    def of(cls, robot: Robot, group: GroupResult) -> Classifiable:
        taut = list(group.group)
        distances = np.zeros((len(group.configurations), robot.cables))
        for row, conf in enumerate(group.configurations):
            assert conf.rotation is not None  # two or more taut cables: the orientation is known
            b = conf.position + (robot.b - robot.g) @ conf.rotation.T
            distances[row] = np.linalg.norm(robot.a - b, axis=1)
        nonnegative = np.array(
            [bool(np.all(c.tensions[taut] >= -CLASSIFY_TOLERANCE * robot.force_unit)) for c in group.configurations],
            dtype=bool,
        )
        stable = np.array([c.stable for c in group.configurations], dtype=bool)
        return cls(result=group, distances=distances, nonnegative=nonnegative, stable=stable)

    def flags(self, robot: Robot) -> list[int]:
        """The flag S of each solution as an equilibrium of `robot`: the engine's tests
        (dgp-core equilibria::classify_pose) in the robot's units. A slack cable fits when
        |A_k - B_k| <= rho_k + 1e-9 x the mean cable length, a tension is nonnegative when
        tau >= -1e-9 |load|; stability depends on the taut cables only."""
        slack = [k for k in range(robot.cables) if k not in self.result.group]
        fits = CLASSIFY_TOLERANCE * robot.length_unit
        admissible = np.all(self.distances[:, slack] <= robot.lengths[slack] + fits, axis=1)
        flags = np.where(~admissible, -2, np.where(~self.nonnegative, -1, np.where(self.stable, 1, 0)))
        return [int(f) for f in flags]


def flags_at(robot: Robot, group: GroupResult) -> list[int]:
    """The flag S of each real solution of `group` (two or more taut cables) as an
    equilibrium of `robot`, whose lengths outside the group may differ from those it was
    solved at (Classifiable.flags)."""
    return Classifiable.of(robot, group).flags(robot)


def point_row(robot: Robot, groups: Sequence[GroupResult | Classifiable]) -> dict[str, Any]:
    """What a map shows at one robot (see the module's docstring), from every group's real
    solutions: a GroupResult solved at this robot keeps the engine's flags, a Classifiable
    (solved at other lengths outside its group) is classified again at this robot's."""
    load = robot.load
    feasible: list[Configuration] = []
    nonnegative = 0
    results = []
    for group in groups:
        if isinstance(group, Classifiable):
            flags, result = group.flags(robot), group.result
        else:
            flags, result = [c.flag for c in group.configurations], group
        results.append(result)
        feasible += [c for c, flag in zip(result.configurations, flags) if flag == 1]
        nonnegative += sum(1 for flag in flags if flag >= 0)
    incomplete = [g.name for g in results if not g.complete]
    row: dict[str, Any] = {
        "stable": len(feasible),
        "nonnegative": nonnegative,
        "lowest_group": None,
        "lowest_potential": None,
        "lowest_x": None,
        "lowest_y": None,
        "lowest_z": None,
        "tension_margin": None,
        "incomplete": len(incomplete),
        "incomplete_groups": ",".join(incomplete),
        "proven": all(g.proven_complete for g in results),
    }
    if feasible:
        # lowest U = -F . x_G; ties (not met in practice) go to the first in the groups' order
        potentials = [-float(np.dot(load, c.position)) for c in feasible]
        best = int(np.argmin(potentials))
        conf = feasible[best]
        taut = np.asarray(conf.tensions)[list(conf.group)]
        row.update(
            lowest_group=conf.name,
            lowest_potential=potentials[best],
            lowest_x=float(conf.position[0]),
            lowest_y=float(conf.position[1]),
            lowest_z=float(conf.position[2]),
            tension_margin=float(taut.min()) / robot.force_unit,
        )
    return row


# A shared group's key: (the group, the grid index along each axis it depends on, -1 elsewhere).
SharedKey = tuple[tuple[int, ...], tuple[int, ...]]


def shared_keys(robot: Robot, axes: Sequence[Axis]) -> list[SharedKey]:
    """The solves of the groups that do not depend on both axes, each once: by group, then
    by grid index."""
    keys: list[SharedKey] = []
    for group in cable_groups(robot.cables):
        dep = dependence(group, axes)
        if len(dep) == len(axes):
            continue
        ranges = [range(axis.count) if k in dep else range(-1, 0) for k, axis in enumerate(axes)]
        keys += [(tuple(group), index) for index in itertools.product(*ranges)]
    return keys


def key_robot(robot: Robot, axes: Sequence[Axis], index: Sequence[int]) -> Robot:
    """The robot a shared group is solved at: its axes' values at `index`, the other varied
    lengths at the middle of their range (the group's solutions do not depend on them)."""
    return robot_at(robot, axes, [axis.values[k] if k >= 0 else axis.centre for axis, k in zip(axes, index)])


def solve_shared(
    robot: Robot,
    axes: Sequence[Axis],
    keys: Sequence[SharedKey],
    method: str,
    seed: int,
    starts: FamilyStarts | None,
) -> list[Classifiable]:
    """One task of a map's first phase: some shared groups."""
    return [
        Classifiable.of(robot, solve_group(key_robot(robot, axes, index), group, method, seed, starts))
        for group, index in keys
    ]


def solve_points(
    robot: Robot,
    axes: Sequence[Axis],
    points: Sequence[tuple[int, int]],
    method: str,
    seed: int,
    starts: FamilyStarts | None,
    shared: Mapping[SharedKey, Classifiable],
) -> list[dict[str, Any]]:
    """One task of a map's second phase: the rows of some grid points (i along the first
    axis, j along the second), each point's own groups solved there, the shared ones
    taken from `shared` (which holds at least those these points need)."""
    values = [axis.values for axis in axes]
    groups = [tuple(g) for g in cable_groups(robot.cables)]
    deps = [dependence(g, axes) for g in groups]
    rows = []
    for i, j in points:
        here = robot_at(robot, axes, (values[0][i], values[1][j]))
        results: list[GroupResult | Classifiable] = []
        for group, dep in zip(groups, deps):
            if len(dep) == len(axes):
                results.append(solve_group(here, group, method, seed, starts))
            else:
                results.append(shared[(group, tuple((i, j)[k] if k in dep else -1 for k in range(len(axes))))])
        row = {"i": i, "j": j, axes[0].name: float(values[0][i]), axes[1].name: float(values[1][j])}
        row.update(point_row(here, results))
        rows.append(row)
    return rows


def needed_keys(robot: Robot, axes: Sequence[Axis], points: Sequence[tuple[int, int]]) -> list[SharedKey]:
    """The shared groups the given points use (what a task of the second phase is sent)."""
    keys: dict[SharedKey, None] = {}
    for group in cable_groups(robot.cables):
        dep = dependence(group, axes)
        if len(dep) == len(axes):
            continue
        for point in points:
            keys[(tuple(group), tuple(point[k] if k in dep else -1 for k in range(len(axes))))] = None
    return list(keys)


# ---- a map over the position of G (3 cables, the inverse problem with G assigned) ---------

SAME_POSE = 1e-6  # dgp-core igp::SAME_POSE: positions this close, relative to the mean length, are one


def position_of(axes: Sequence[Axis], at: float, values: Sequence[float]) -> list[float]:
    """G from the two axes' values and the third coordinate `at`."""
    position = [at, at, at]
    for axis, value in zip(axes, values):
        position[axis.coordinate] = float(value)
    return position


def candidate(robot: Robot, position: Sequence[float], seed: int) -> tuple[int, Any | None, bool]:
    """The inverse problem with G at `position`: the number of its feasible solutions
    (nonnegative tensions, stable: length sets that hold G there), the one with the largest
    tension margin (None if none), and whether the inverse problem was solved completely."""
    problem = igp_problem(robot.a, robot.b, robot.load, {"position": list(position)}, g=robot.g)
    igp = solve_igp(problem, seed=seed, threads=1)
    feasible = [s for s in igp.real if s.flag == 1]
    best = max(feasible, key=lambda s: float(np.min(s.tensions.real)), default=None)
    return len(feasible), best, igp.complete


def position_row(
    robot: Robot, position: Sequence[float], method: str, seed: int, starts: FamilyStarts | None
) -> dict[str, Any]:
    """What a map over the position of G shows at one G (see docs/map.md, "Over the position of G"):

        candidates        feasible solutions of the inverse problem with G there (length sets
                          at which G there is a stable equilibrium with every cable taut)
        rho1..rho3        the lengths of the candidate with the largest tension margin
        candidate_margin  its smallest tension / |load|
        stable ...        the direct problem at those lengths, as in a map over lengths
                          (stable, nonnegative, lowest_*, tension_margin, proven)
        assigned_lowest   the lowest-potential feasible equilibrium there is the candidate
                          itself: set the lengths and the robot rests with G where wanted
        incomplete        groups of that direct problem not solved completely, "igp" when
                          the inverse problem itself was not

    Where no candidate holds G, the direct problem is not solved and its columns are null."""
    count, best, igp_complete = candidate(robot, position, seed)
    row: dict[str, Any] = {
        "candidates": count,
        **{f"rho{k + 1}": None for k in range(robot.cables)},
        "candidate_margin": None,
        "stable": None,
        "nonnegative": None,
        "lowest_group": None,
        "lowest_potential": None,
        "lowest_x": None,
        "lowest_y": None,
        "lowest_z": None,
        "tension_margin": None,
        "assigned_lowest": None,
        "incomplete": 0,
        "incomplete_groups": "",
        "proven": None,
    }
    if best is not None:
        lengths = best.lengths.real
        here = Robot(a=robot.a, b=robot.b, g=robot.g, load=robot.load, lengths=lengths)
        result = solve(here, method=method, threads=1, seed=seed, starts=starts)
        row.update({f"rho{k + 1}": float(v) for k, v in enumerate(lengths)})
        row["candidate_margin"] = float(np.min(best.tensions.real)) / robot.force_unit
        row.update(point_row(here, result.groups))
        if row["lowest_group"] is not None:
            lowest = np.array([row["lowest_x"], row["lowest_y"], row["lowest_z"]])
            row["assigned_lowest"] = bool(
                row["lowest_group"] == group_name(range(robot.cables))
                and np.linalg.norm(lowest - np.asarray(position)) <= SAME_POSE * here.length_unit
            )
    if not igp_complete:
        row["incomplete"] += 1
        row["incomplete_groups"] = ",".join(filter(None, ["igp", row["incomplete_groups"]]))
    return row


def solve_positions(
    robot: Robot,
    axes: Sequence[Axis],
    at: float,
    points: Sequence[tuple[int, int]],
    method: str,
    seed: int,
    starts: FamilyStarts | None,
) -> list[dict[str, Any]]:
    """One task of a map over the position of G: the rows of some grid points."""
    values = [axis.values for axis in axes]
    rows = []
    for i, j in points:
        row: dict[str, Any] = {"i": i, "j": j, axes[0].name: float(values[0][i]), axes[1].name: float(values[1][j])}
        row.update(position_row(robot, position_of(axes, at, (values[0][i], values[1][j])), method, seed, starts))
        rows.append(row)
    return rows
