"""Solving every group of taut cables of a robot: `solve`, with the groups (`cable_groups`)
and the start systems adapted to a family of robots (`family_starts`).
"""

from __future__ import annotations

import math
import numbers
import time
from collections.abc import Mapping, Sequence
from typing import Any, Callable, Optional

from .. import _core
from ..engine import (
    DeadlineReached,
    call,
    integer_option,
    paths_heartbeat,
    seed_option,
    shown,
    threads_option,
    tracker_option,
)
from ..robot import MAX_CABLES, Robot
from ..taut import METHODS
from .result import DgpResult, GroupResult, group_name, unsolved_group

# progress(done, total, current): called before each group with the name of the group about
# to be solved, again every second or so while a long group runs (current then also gives
# the paths its solve has tracked and planned so far: "2-12, 1200/2400 paths"), and once at
# the end with current=None.
Progress = Callable[[int, int, Optional[str]], None]


def cable_groups(n: int, sizes: Sequence[int] | None = None) -> list[list[int]]:
    """Every group of taut cables (0-based) of an n-cable robot with the given sizes (default all)."""
    n = integer_option(n, "n (the number of cables)", minimum=1, maximum=MAX_CABLES)
    if sizes is None:
        return _core.cable_groups(n, None)
    if isinstance(sizes, (str, bytes)) or not hasattr(sizes, "__iter__"):
        raise ValueError(f"invalid option: sizes must be a list of group sizes, got {sizes!r}")
    checked = [integer_option(s, "each group size", minimum=1) for s in sizes]
    for size in checked:
        if size > n:
            raise ValueError(f"invalid cable group: cable group size {shown(size)}: the robot has {n} cables")
    return _core.cable_groups(n, checked)


FamilyStarts = _core.FamilyStarts


def family_starts(
    centre: Robot,
    sizes: Sequence[int] | None = None,
    seed: int = 1,
    threads: int | None = None,
    progress: Callable[[int, int], None] | None = None,
) -> _core.FamilyStarts:
    """Start systems adapted to the family of robots around `centre`, for `solve(starts=...)`.

    For each group of taut cables (sizes 2..6 of `sizes`, default all), every solution at a
    complex parameter point 3% away from `centre`'s. Robots of the family (the samples of a
    design study around it) then solve several times faster, with the same solutions. It
    costs about one solve of `centre`; groups whose adapted set would be incomplete are left
    out and keep the generic start. The object pickles, so it can be sent to workers.
    progress(done, total): called every second or so with the paths tracked and planned so
    far; a signal (Ctrl-C) cancels the engine's computation.
    """
    if not isinstance(centre, Robot):
        raise TypeError(f"centre must be a dgpsolver.Robot, got {type(centre).__name__}")
    groups = [g for g in cable_groups(centre.cables, sizes) if len(g) >= 2]
    handle = _core.Progress()
    return call(
        _core.family_starts_for,
        centre,
        groups,
        threads=threads_option(threads),
        seed=seed_option(seed),
        handle=handle,
        heartbeat=paths_heartbeat(progress, handle),
    )


def solve(
    robot: Robot,
    sizes: Sequence[int] | None = None,
    method: str = "parameter-then-general",
    threads: int | None = None,
    seed: int = 1,
    progress: Progress | None = None,
    nsolmiss: int = 1,
    tracker: Mapping[str, float] | None = None,
    starts: _core.FamilyStarts | None = None,
    time_limit: float | None = None,
    certify: bool = True,
) -> DgpResult:
    """Every equilibrium of `robot`: each group of taut cables with a size in `sizes` (default all).

    method: "parameter", "parameter-then-general" or "general" (DGP-Solver's Method Type);
    with "parameter-then-general" the general solve is run for a group only when the
    parameter homotopy misses at least `nsolmiss` solutions (DGP-Solver's NSolMiss). threads:
    worker threads of each group's solve (default all cores); seed: the engine's random
    choices (same seed, same result, whatever the threads); tracker: path-tracking settings
    (max_steps, max_corrector_iterations, corrector_tolerance, min_step, max_step); starts:
    start systems adapted to the robot's family (`family_starts`), for faster solves;
    time_limit: seconds for the whole solve. Groups of two or more cables not started when
    it has passed are not solved; one still running then is cancelled (the engine stops
    within about one path's time, and solve waits for it). Groups not solved are reported
    incomplete (GroupResult.solved is False,
    DgpResult.unsolved names them); one-cable groups (closed form) are always solved.
    certify: prove every solution with Krawczyk's test (the default); without it no group
    of two or more cables is proven complete, and the solve takes about a tenth less time
    (bench/bench_certify.py).
    Any units: the engine solves the robot in its own dimensionless frame and gives
    positions and tensions back in the robot's units; classification and stability do not
    depend on the units.
    Raises ValueError for an invalid robot or option.
    """
    if not isinstance(robot, Robot):
        raise TypeError(f"robot must be a dgpsolver.Robot, got {type(robot).__name__}")
    if method not in METHODS:
        raise ValueError(f"invalid option: unknown method {method!r} (use {', '.join(METHODS)})")
    seed = seed_option(seed)
    if isinstance(nsolmiss, bool) or not isinstance(nsolmiss, numbers.Integral) or int(nsolmiss) < 1:
        raise ValueError(f"invalid option: nsolmiss must be a positive integer, got {shown(nsolmiss)}")
    threads = threads_option(threads)
    tracker_dict = tracker_option(tracker)
    if not isinstance(certify, bool):
        raise ValueError(f"invalid option: certify must be True or False, got {shown(certify)}")
    deadline = None if time_limit is None else time.monotonic() + _seconds(time_limit)
    groups = cable_groups(robot.cables, sizes)

    def solve_group(
        group: list[int], group_method: str, handle: _core.Progress, heartbeat: Callable[[], None] | None
    ) -> GroupResult:
        d = call(
            _core.solve_group_equilibria,
            robot,
            group,
            method=group_method,
            threads=threads,
            seed=seed,
            tracker=tracker_dict,
            starts=starts,
            certify=certify,
            deadline=deadline if len(group) > 1 else None,
            heartbeat=heartbeat,
            handle=handle,
        )
        return GroupResult._from_core(d)

    results: list[GroupResult] = []
    unsolved: list[str] = []
    for done, group in enumerate(groups):
        name = group_name(group)
        handle = _core.Progress()  # one per group: its paths, and the cancel at the deadline
        heartbeat = None
        if progress:
            progress(done, len(groups), name)
            heartbeat = _heartbeat(progress, done, len(groups), name, handle)
        try:
            if method == "parameter-then-general" and nsolmiss > 1 and len(group) > 1:
                # The engine corrects whenever one solution is missing; NSolMiss asks for more first.
                result = solve_group(group, "parameter", handle, heartbeat)
                if _missing(result) >= nsolmiss:
                    result = solve_group(group, method, handle, heartbeat)
            else:
                result = solve_group(group, method, handle, heartbeat)
        except DeadlineReached:
            result = unsolved_group(group)
            unsolved.append(name)
        results.append(result)
    if progress:
        progress(len(groups), len(groups), None)
    return DgpResult(robot=robot, groups=tuple(results), method=method, seed=seed, unsolved=tuple(unsolved))


def _heartbeat(progress: Progress, done: int, total: int, name: str, handle: _core.Progress) -> Callable[[], None]:
    def beat() -> None:
        paths = f", {handle.done}/{handle.total} paths" if handle.total else ""
        progress(done, total, name + paths)

    return beat


def _seconds(value: Any) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value) or value <= 0:
        raise ValueError(f"invalid option: time_limit must be a positive number of seconds, got {value!r}")
    return float(value)


def _missing(g: GroupResult) -> int:
    return (g.expected or 0) - (g.found or 0) + (g.expected_zero_tension or 0) - (g.found_zero_tension or 0)
