"""The equilibria of every robot derived from one sample by keeping some of its cables.

A k-cable robot K derived from an n-cable robot (thesis section 5.2) has, for each group W of
taut cables inside K, exactly the real solutions of the n-cable robot's group W: the taut
equations only involve the cables of W. What changes is admissibility, which asks the
cables of K outside W (not all n) to be no longer than their lengths. So the n-cable robot's
groups are solved once, and each derived robot re-checks its slack cables. One taut cable
is solved in closed form on the derived robot itself (its admissibility is a range of free
rotations about the cable, cheap to recompute).

The tests are the engine's (dgp-core `equilibria.rs`): a slack cable fits when
|A_k - B_k| <= rho_k + 1e-9 * (mean cable length of the derived robot), a tension is
nonnegative when tau >= -1e-9 |load|, stability is the engine's reduced-Hessian test. All
of it runs on the sample's dimensionless form (Robot.dimensionless), so that the counts do
not depend on the units.
"""

from __future__ import annotations

import itertools
import json
from collections.abc import Sequence
from typing import Any

import numpy as np

from .. import _core
from ..dgp import GroupResult, group_name, solve
from ..robot import Robot

CLASSIFY_TOLERANCE = 1e-9  # dgp-core equilibria::CLASSIFY_TOLERANCE
MAX_CABLES = 6
DEFAULT_SIZES = (2, 3, 4, 5, 6)  # the derived robots of Tables 5.5 and 5.6

# Columns of the study table, one row per sample and derived robot (see docs/study.md).
# groups_proven / groups_unproven / groups_incomplete: the derived robot's groups of two or
# more taut cables proven complete, complete but not proven, incomplete (null in rows
# written before certificates: unknown, taken as not proven).
PROOF_COLUMNS = ["groups_proven", "groups_unproven", "groups_incomplete"]
COLUMNS = (
    ["sample", "cables", "n", "complete", *PROOF_COLUMNS, "real", "admissible", "nonnegative", "feasible"]
    + [f"feasible_{m}" for m in range(1, MAX_CABLES + 1)]
    + ["feasible_groups", "robot"]
)


def sub_robot(robot: Robot, cables: Sequence[int]) -> Robot:
    """The robot made of the given cables only (0-based, in this order)."""
    idx = list(cables)
    return Robot(a=robot.a[idx], b=robot.b[idx], g=robot.g, load=robot.load, lengths=robot.lengths[idx])


class _Group:
    """The real solutions of one group W of taut cables, ready for any derived robot."""

    def __init__(self, robot: Robot, result: GroupResult):
        self.group = result.group
        self.complete = result.complete
        self.status = result.status
        confs = result.configurations
        load = robot.force_unit
        w = list(self.group)
        self.nonnegative = np.array([bool(np.all(c.tensions[w] >= -CLASSIFY_TOLERANCE * load)) for c in confs], bool)
        self.stable = np.array([c.stable for c in confs], bool)
        # excess[c, k] = |A_k - B_k| - rho_k for every cable k at configuration c
        self.excess = np.zeros((len(confs), robot.cables))
        for row, c in enumerate(confs):
            assert c.rotation is not None  # two or more taut cables: the orientation is known
            b = c.position + (robot.b - robot.g) @ c.rotation.T
            self.excess[row] = np.linalg.norm(robot.a - b, axis=1) - robot.lengths

    def flags(self, cables: Sequence[int], tolerance: float) -> np.ndarray:
        """The flag S of each solution as an equilibrium of the robot made of `cables`."""
        slack = [k for k in cables if k not in self.group]
        admissible = np.all(self.excess[:, slack] <= tolerance, axis=1)
        return np.where(~admissible, -2, np.where(~self.nonnegative, -1, np.where(~self.stable, 0, 1)))


def derived_robots(n: int, sizes: Sequence[int]) -> list[tuple[int, ...]]:
    """The cable sets of the derived robots (0-based), by size then lexicographically."""
    return [k for m in sorted(set(sizes)) if m <= n for k in itertools.combinations(range(n), m)]


def solve_sample(
    robot: Robot,
    sample: int,
    sizes: Sequence[int],
    method: str = "parameter-then-general",
    seed: int = 1,
    threads: int | None = 1,
    starts: Any = None,
    certify: bool = True,
) -> dict[str, list[Any]]:
    """The study's rows of one sample: one per derived robot with a number of cables in `sizes`.

    Returns the columns (COLUMNS) as lists. Every group of at least two taut cables with at
    most max(sizes) cables is solved once on the sample robot, with the engine's `seed`, from
    the study's family start systems `starts` when given (dgpsolver.family_starts);
    `certify` as for dgpsolver.solve.
    """
    sets = derived_robots(robot.cables, sizes)
    if not sets:
        raise ValueError(f"the robot has {robot.cables} cables, no derived robot has {sorted(sizes)} cables")
    largest = max(len(k) for k in sets)
    multi = list(range(2, largest + 1))
    original, robot = robot, robot.dimensionless()
    solved = (
        solve(robot, sizes=multi, method=method, threads=threads, seed=seed, starts=starts, certify=certify)
        if multi
        else None
    )
    groups = {g.group: _Group(robot, g) for g in (solved.groups if solved else ())}

    columns: dict[str, list[Any]] = {c: [] for c in COLUMNS}
    for cables in sets:
        sub = sub_robot(robot, cables)
        tolerance = CLASSIFY_TOLERANCE * sub.length_unit
        feasible_groups: list[str] = []
        counts = {"real": 0, "admissible": 0, "nonnegative": 0}
        complete = True
        proof = {"proven complete": 0, "complete, not proven": 0, "incomplete": 0}
        for h in range(len(cables)):  # one taut cable: closed form on the derived robot
            d = _core.solve_group_equilibria(sub, [h])
            flags = np.array([e["flag"] for e in d["real"]], int)
            _count(counts, flags)
            feasible_groups += [group_name([cables[h]])] * int(np.sum(flags == 1))
        for m in range(2, len(cables) + 1):
            for w in itertools.combinations(cables, m):
                g = groups[w]
                complete &= g.complete
                proof[g.status] += 1
                flags = g.flags(cables, tolerance)
                _count(counts, flags)
                feasible_groups += [group_name(w)] * int(np.sum(flags == 1))
        by_size = [sum(1 for f in feasible_groups if int(f.split("-")[0]) == m) for m in range(1, MAX_CABLES + 1)]
        columns["sample"].append(int(sample))
        columns["cables"].append(group_name(cables))
        columns["n"].append(len(cables))
        columns["complete"].append(bool(complete))
        for key, value in zip(PROOF_COLUMNS, proof.values()):
            columns[key].append(value)
        for key, value in counts.items():
            columns[key].append(value)
        columns["feasible"].append(len(feasible_groups))
        for m in range(1, MAX_CABLES + 1):
            columns[f"feasible_{m}"].append(by_size[m - 1])
        columns["feasible_groups"].append(" ".join(feasible_groups))
        columns["robot"].append(json.dumps(sub_robot(original, cables).to_dict()))
    return columns


def _count(counts: dict[str, int], flags: np.ndarray) -> None:
    counts["real"] += int(flags.size)
    counts["admissible"] += int(np.sum(flags >= -1))
    counts["nonnegative"] += int(np.sum(flags >= 0))
