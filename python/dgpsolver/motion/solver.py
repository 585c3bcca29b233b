"""`track`: follow a robot's equilibrium along a cable-length trajectory (the engine's
dgp_core::motion; the quasi-static model is described there and in docs/theory/motion.md)."""

from __future__ import annotations

import dataclasses
import numbers
from collections.abc import Sequence
from typing import Any, Union

import numpy as np

from .. import _core
from ..engine import call, integer_option, seed_option, threads_option
from ..robot import Robot
from .result import TrackResult
from .trajectory import Trajectory, make_trajectory

# start: None (lowest potential energy), an index into the solve's configurations with
# nonnegative tensions at t0, or (position, quaternion, taut cables 0-based).
StartSpec = Union[None, int, tuple[Sequence[float], Sequence[float], Sequence[int]]]


def _start_document(start: StartSpec, cables: int) -> Any:
    if start is None:
        return "LowestEnergy"
    if isinstance(start, numbers.Integral) and not isinstance(start, bool):
        return {"Index": integer_option(start, "start", minimum=0)}
    if isinstance(start, tuple) and len(start) == 3:
        position, quaternion, taut = start
        p = np.asarray(position, dtype=np.float64)
        q = np.asarray(quaternion, dtype=np.float64)
        if p.shape != (3,) or q.shape != (4,) or not (np.all(np.isfinite(p)) and np.all(np.isfinite(q))):
            raise ValueError("invalid option: start pose needs a finite position (3,) and quaternion (4,)")
        cab = [integer_option(i, "start taut cable", minimum=0, maximum=cables - 1) for i in taut]
        return {"Pose": {"position": p.tolist(), "quaternion": q.tolist(), "taut": cab}}
    raise ValueError(
        f"invalid option: start must be None, a configuration index or (position, quaternion, taut), got {start!r}"
    )


def track(
    robot: Robot,
    path: Trajectory | tuple[Any, Any],
    start: StartSpec = None,
    stride: int = 0,
    seed: int = 1,
    threads: int | None = None,
    source: str | None = None,
) -> TrackResult:
    """The quasi-static motion of `robot` along `path` (a Trajectory, or (t, lengths)).

    start: None for the stable feasible equilibrium of lowest potential energy at t0; an
    index into `solve(robot at t0).configurations()` (it must be feasible); or a pose
    (position of G, quaternion, taut cables 0-based), corrected to the nearest equilibrium of
    its taut cables. stride: every `stride` samples, count the other stable feasible
    equilibria by a full solve (0: never). The robot's own lengths are not used.
    Raises ValueError for bad input; a trajectory no configuration can follow ends with a
    "lost" event (TrackResult.complete False).
    """
    if not isinstance(robot, Robot):
        raise TypeError(f"robot must be a dgpsolver.Robot, got {type(robot).__name__}")
    traj = path if isinstance(path, Trajectory) else make_trajectory(*path)
    if traj.cables != robot.cables:
        raise ValueError(f"{traj.source}: {traj.cables} cable lengths per sample, the robot has {robot.cables} cables")
    stride = integer_option(stride, "stride", minimum=0)
    seed = seed_option(seed)
    start_doc = _start_document(start, robot.cables)
    columns = call(
        _core.track,
        dataclasses.replace(robot, lengths=traj.lengths[0]),
        traj.t,
        traj.lengths,
        start=start_doc,
        stride=stride,
        seed=seed,
        threads=threads_option(threads),
    )
    options = {"start": start_doc, "stride": stride, "seed": seed, "trajectory": traj.source}
    return TrackResult._from_core(columns, robot, source=source, options=options)
