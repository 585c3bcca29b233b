"""Solving every group of taut cables of a robot: `solve`, with the groups (`cable_groups`)
and the start systems adapted to a family of robots (`family_starts`).
"""

from __future__ import annotations

from typing import Callable, Mapping, Optional, Sequence

import numpy as np

from .. import _core
from ..robot import Robot
from ..taut import METHODS
from .result import DgpResult, GroupResult, group_name

# progress(done, total, current): called before each group with the name of the group about
# to be solved, and once at the end with current=None.
Progress = Callable[[int, int, Optional[str]], None]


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
