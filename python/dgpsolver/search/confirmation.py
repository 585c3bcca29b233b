"""Whether a search's robot has the real solutions it counts: `confirm` solves it from
scratch twice, by parameter homotopy and by the general solve; `fragility` counts the real
solutions of robots perturbed from it.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np
import numpy.typing as npt

from ..taut import solve_taut
from .reduced import thesis_frame
from .solutions import EXPECTED, conjugate_pairs, pose_distance, real_mask, solution_vectors


@dataclass
class Confirmation:
    """Independent full solves of a robot: real counts by parameter homotopy and by the
    general (from scratch) solve, both complete, each one's complex solutions in conjugate
    pairs (the robot is real: a complex solution left without its conjugate is a real one
    misclassified, or a spurious point), and with the same real solutions."""

    real: int
    real_parameter: int
    real_general: int
    complete: bool
    agree: bool
    paired: bool = True

    @property
    def confirmed(self) -> bool:
        return self.complete and self.agree and self.paired


def confirm(m: int, p: npt.ArrayLike, seed: int = 7, threads: int | None = None) -> Confirmation:
    """Solve the robot of p from scratch twice (parameter homotopy and the general solve, in
    the frame of section 3.1) and compare their real solutions."""
    robot = thesis_frame(m, p)
    par = solve_taut(robot, method="parameter", seed=seed, threads=threads)
    gen = solve_taut(robot, method="general", seed=seed + 1, threads=threads)
    rp, rg = par.solutions.real(), gen.solutions.real()

    def poses(r: Any) -> np.ndarray:
        return np.hstack([r.position, r.quaternion])

    def paired(s: Any) -> bool:
        return conjugate_pairs(poses(s), np.asarray(s.is_real, dtype=bool)) is not None

    agree = len(rp) == len(rg) and all(
        np.min(pose_distance(np.tile(x, (len(rg), 1)), poses(rg))) < 1e-6 for x in poses(rp)
    )
    return Confirmation(
        real=len(rp),
        real_parameter=len(rp),
        real_general=len(rg),
        complete=par.complete and gen.complete,
        agree=bool(agree),
        paired=paired(par.solutions) and paired(gen.solutions),
    )


@dataclass
class Fragility:
    """Real solution counts of robots perturbed from one robot by a tolerance: every
    parameter of the reduced vector (4.54) (coordinates and lengths, in units of rho_1)
    moved by a uniform random amount in [-tolerance, tolerance]."""

    real: int  # the robot's own count
    tolerance: float
    counts: list[int]  # per perturbed robot whose solve was complete, its complex solutions paired
    incomplete: int  # perturbed robots whose solve fell short or left one unpaired (not counted)

    @property
    def kept(self) -> float:
        """Fraction of the perturbed robots with at least the robot's own count."""
        return float(np.mean(np.array(self.counts) >= self.real)) if self.counts else math.nan


def fragility(
    m: int, p: npt.ArrayLike, tolerance: float, samples: int = 100, seed: int = 1, threads: int | None = None
) -> Fragility:
    """How many real solutions the robot of p keeps when built to within `tolerance` (units
    of rho_1): each of `samples` perturbed robots is solved in full (parameter homotopy).
    Robots with many real solutions lie where many pairs are about to merge, so a record's
    count is a property of a very small region: see docs/realsearch.md."""
    if tolerance < 0 or samples < 1:
        raise ValueError(f"tolerance {tolerance} and samples {samples}: need tolerance >= 0 and samples >= 1")
    p = np.asarray(p, dtype=float)
    own, complete = solution_vectors(m, p, method="parameter", seed=seed, threads=threads)
    if not complete:
        raise ValueError("the robot's own solution set is incomplete")
    rng = np.random.default_rng(seed)
    counts, incomplete = [], 0
    for _ in range(samples):
        moved = p + tolerance * rng.uniform(-1.0, 1.0, len(p))
        z, complete = solution_vectors(m, moved, method="parameter", seed=int(rng.integers(1 << 31)), threads=threads)
        # a complex solution without its conjugate is a real one misclassified (odd counts)
        if complete and len(z) == EXPECTED[m] and conjugate_pairs(z, real_mask(z)) is not None:
            counts.append(int(real_mask(z).sum()))
        else:
            incomplete += 1
    return Fragility(real=int(real_mask(own).sum()), tolerance=tolerance, counts=counts, incomplete=incomplete)
