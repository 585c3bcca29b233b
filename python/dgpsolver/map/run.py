"""Computing a map: the grid's points in chunks on local threads (default) or a dask cluster,
through the same pools as design studies (dgpsolver.study.run), from start systems adapted
to the grid's centre robot.
"""

from __future__ import annotations

import math
import sys
import time
from collections.abc import Sequence
from typing import Any, Callable, Optional, TextIO

from ..dgp import FamilyStarts
from ..dgp import family_starts as adapted_starts
from ..engine import available_cores, seed_option, shown
from ..pools import pool_for
from ..robot import Robot
from ..taut import METHODS
from .grid import (
    Axis,
    candidate,
    check_axes,
    needed_keys,
    position_of,
    robot_at,
    shared_keys,
    solve_points,
    solve_positions,
    solve_shared,
)
from .report import MapResult

# progress(done, total, seconds_left): points done, after each chunk; seconds_left None
# until a rate is known.
MapProgress = Callable[[int, int, Optional[float]], None]

CHUNK = 8  # grid points per task: few enough to keep both cores busy to the end
SHARED_PER_POINT = 4  # shared group solves (small groups) per task, per point of a point task


def _run_tasks(pool: Any, tasks: Sequence[tuple[Any, ...]], finished: Callable[[int], None]) -> list[Any]:
    """Every task's result, in the tasks' order whatever the order they end in; at most
    pool.window of them submitted at a time. finished(k) after task k."""
    results: dict[int, Any] = {}
    pending: dict[Any, int] = {}
    queue = iter(range(len(tasks)))

    def submit_more() -> None:
        for k in queue:
            fn, *args = tasks[k]
            pending[pool.submit(fn, *args)] = k
            if len(pending) >= pool.window:
                return

    submit_more()
    while pending:
        for future in pool.wait_first(list(pending)):
            k = pending.pop(future)
            results[k] = future.result()
            finished(k)
        submit_more()
    return [results[k] for k in range(len(tasks))]


def map_robot(
    robot: Robot,
    axes: Sequence[Axis],
    seed: int = 1,
    method: str = "parameter-then-general",
    workers: int | None = None,
    scheduler: Any | None = None,
    family_starts: bool | FamilyStarts = True,
    progress: MapProgress | None = None,
    at: float | None = None,
) -> MapResult:
    """The map of `robot` over the grid of two varied cable lengths (`axes`, see
    dgpsolver.map.grid, e.g. [parse_vary("rho1=9.5:10.5:100"), parse_vary("rho3=...")]),
    or of two coordinates of G for a 3-cable robot, the third one `at` (grid.position_row
    says what that map shows; the robot's lengths are not used).

    Every point is one solve over all groups of taut cables, on one engine thread; points run
    on `workers` local threads (default all cores) or on a dask.distributed cluster
    (`scheduler`: an address or a distributed.Client). The rows are the same, in the same
    order, whatever runs them. family_starts: first adapt the start systems to the grid's
    centre robot (both lengths at the middle of their ranges), which costs about one solve
    and makes each point several times faster with the same solutions; a FamilyStarts
    object is used as it is; False starts every solve from the stored generic point.
    """
    if not isinstance(robot, Robot):
        raise TypeError(f"robot must be a dgpsolver.Robot, got {type(robot).__name__}")
    axes = check_axes(list(axes), robot)
    seed = seed_option(seed)
    if method not in METHODS:
        raise ValueError(f"invalid option: unknown method {method!r} (use {', '.join(METHODS)})")
    if workers is not None and (isinstance(workers, bool) or not isinstance(workers, int) or workers < 1):
        raise ValueError(f"invalid option: workers must be a positive integer, got {shown(workers)}")
    by_position = not axes[0].is_length
    if by_position:
        if at is None or isinstance(at, bool) or not isinstance(at, (int, float)) or not math.isfinite(at):
            missing = ({"x", "y", "z"} - {axis.name for axis in axes}).pop()
            raise ValueError(f"a map over the position of G needs the third coordinate: --at {missing}=VALUE")
        at = float(at)
    elif at is not None:
        raise ValueError("--at: only a map over the position of G has a fixed coordinate")
    start = time.monotonic()
    pool = pool_for(scheduler, min(workers or available_cores(), available_cores()))
    try:
        starts: FamilyStarts | None = family_starts if isinstance(family_starts, FamilyStarts) else None
        if family_starts is True and robot.cables >= 2:
            centre = _centre_robot(robot, axes, at, seed)
            if centre is not None:
                starts = adapted_starts(centre, seed=seed)
        starts_ref = pool.share(starts) if starts is not None else None
        if by_position:
            assert at is not None
            points = [(i, j) for i in range(axes[0].count) for j in range(axes[1].count)]
            chunks = [points[k : k + CHUNK] for k in range(0, len(points), CHUNK)]
            done_points = 0

            def finished(k: int) -> None:
                nonlocal done_points
                done_points += len(chunks[k])
                if progress:
                    rate = done_points / max(time.monotonic() - start, 1e-9)
                    progress(done_points, len(points), (len(points) - done_points) / rate)

            by_g: list[tuple[Any, ...]] = [
                (solve_positions, robot, axes, at, chunk, method, seed, starts_ref) for chunk in chunks
            ]
            rows = [row for chunk in _run_tasks(pool, by_g, finished) for row in chunk]
            return MapResult.from_rows(
                rows,
                robot=robot,
                axes=axes,
                seed=seed,
                method=method,
                family_starts=starts is not None,
                seconds=time.monotonic() - start,
                at=at,
            )
        keys = shared_keys(robot, axes)
        points = [(i, j) for i in range(axes[0].count) for j in range(axes[1].count)]
        total = len(keys) // SHARED_PER_POINT + len(points)  # progress in points' worth of work
        done = 0

        def advance(work: int) -> None:
            nonlocal done
            done += work
            if progress:
                rate = done / max(time.monotonic() - start, 1e-9)
                progress(min(done, total), total, (total - done) / rate)

        # first the groups shared by many points, then the points, each sent the shared
        # groups it needs
        key_chunks = [keys[k : k + CHUNK * SHARED_PER_POINT] for k in range(0, len(keys), CHUNK * SHARED_PER_POINT)]
        solved = _run_tasks(
            pool,
            [(solve_shared, robot, axes, chunk, method, seed, starts_ref) for chunk in key_chunks],
            lambda k: advance(len(key_chunks[k]) // SHARED_PER_POINT),
        )
        shared = {key: group for chunk, results in zip(key_chunks, solved) for key, group in zip(chunk, results)}
        point_chunks = [points[k : k + CHUNK] for k in range(0, len(points), CHUNK)]
        tasks = [
            (
                solve_points,
                robot,
                axes,
                chunk,
                method,
                seed,
                starts_ref,
                {key: shared[key] for key in needed_keys(robot, axes, chunk)},
            )
            for chunk in point_chunks
        ]
        rows = [row for chunk in _run_tasks(pool, tasks, lambda k: advance(len(point_chunks[k]))) for row in chunk]
    finally:
        pool.close()
    return MapResult.from_rows(
        rows,
        robot=robot,
        axes=axes,
        seed=seed,
        method=method,
        family_starts=starts is not None,
        seconds=time.monotonic() - start,
    )


def _centre_robot(robot: Robot, axes: Sequence[Axis], at: float | None, seed: int) -> Robot | None:
    """The robot the start systems are adapted to: both varied lengths at the middle of
    their ranges, or, over the position of G, the lengths of the centre's candidate (None
    when no candidate holds G at the centre)."""
    if axes[0].is_length:
        return robot_at(robot, axes, [axis.centre for axis in axes])
    assert at is not None
    _, best, _ = candidate(robot, position_of(axes, at, [axis.centre for axis in axes]), seed)
    if best is None:
        return None
    return Robot(a=robot.a, b=robot.b, g=robot.g, load=robot.load, lengths=best.lengths.real)


class ProgressLine:
    """Points done and time left on a stream: redrawn in place on a terminal, a line every
    `every` seconds otherwise (logs)."""

    def __init__(self, stream: TextIO = sys.stderr, every: float = 30.0):
        self.stream = stream
        self.tty = stream.isatty()
        self.every = every
        self.last = time.monotonic()

    def __call__(self, done: int, total: int, left: float | None) -> None:
        text = f"{done}/{total} points" + (f", about {left:.0f} s left" if left is not None else "")
        if self.tty:
            self.stream.write(f"\r{text}\033[K" + ("\r\033[K" if done == total else ""))
            self.stream.flush()
        elif time.monotonic() - self.last >= self.every and done < total:
            print(f"dgpsolver map: {text}", file=self.stream, flush=True)
            self.last = time.monotonic()
