"""Start robots of a search: a random robot of thesis section 5.2, or the best of several
robots near the degenerate parallel-cable robot.
"""

from __future__ import annotations

import math

import numpy as np

from ..robot import Robot
from .reduced import reduce_robot
from .solutions import complete_solution_set, real_mask

PARALLEL_PERTURBATION = (3e-3, 5e-2)  # range of the perturbation of a near-parallel robot (units of rho_1)
PARALLEL_HEIGHT = (0.1, 0.1)  # range of the platform anchors' spread out of their plane


def random_start(m: int, rng: np.random.Generator) -> np.ndarray:
    """A random robot drawn as in thesis section 5.2 (the first m anchors of the hexagons),
    in reduced parameters."""

    def vertex(radius: float, i: int, z: float) -> np.ndarray:
        angle = i * math.pi / 3
        return np.array([radius * math.cos(angle), radius * math.sin(angle), z])

    a = np.array([vertex(10.0, i, 0.0) + 4.0 * (rng.random(3) - 0.5) for i in range(m)])
    b = np.array([vertex(3.5, i, 1.5) + 1.0 * (rng.random(3) - 0.5) for i in range(m)])
    lengths = rng.uniform(10.0, 16.0, m)
    return reduce_robot(Robot(a=a, b=b, g=[0.0, 0.0, 0.0], load=[0.0, 0.0, 10.0], lengths=lengths))


def near_parallel_robot(m: int, rng: np.random.Generator, height: tuple[float, float] = PARALLEL_HEIGHT) -> np.ndarray:
    """A robot close to a degenerate one whose base anchors are its platform anchors (A_i = B_i
    with the platform frame on the base frame) and whose lengths are equal, in reduced
    parameters. At the degenerate robot every cable stays parallel to the others while the
    platform translates on a sphere, and near it many pairs of solutions are close to merging:
    the m = 4 records lie at 0.011 and 0.024 from one, and for m = 5 searches from such starts climb
    far faster than from the robots of section 5.2 (docs/realsearch.md). The platform anchors are a
    random polygon about G (radius ~0.5, out of plane by a spread log-uniform in `height`, 0.1
    by default); anchors and lengths are then moved by a random amount of size log-uniform in
    PARALLEL_PERTURBATION."""
    lo, hi = height
    if not 0.0 < lo <= hi:
        raise ValueError(f"near-parallel height range ({lo}, {hi}): need 0 < low <= high")
    # a fixed spread draws nothing, so the default draws stay those of the runs in the docs
    spread = lo if lo == hi else math.exp(rng.uniform(math.log(lo), math.log(hi)))
    if rng.random() < 0.5:
        angle = np.sort(rng.uniform(0.0, 2 * math.pi, m))
    else:
        angle = np.arange(m) * 2 * math.pi / m + 0.3 * rng.standard_normal(m)
    radius = 0.5 * (1.0 + 0.3 * rng.standard_normal(m))
    b = np.stack([radius * np.cos(angle), radius * np.sin(angle), spread * rng.standard_normal(m)], axis=1)
    b[:, :2] += 0.1 * rng.standard_normal(2)  # G away from the anchors' centroid
    size = math.exp(rng.uniform(*np.log(PARALLEL_PERTURBATION)))
    a = b + size * rng.standard_normal((m, 3))
    lengths = 1.0 + size * rng.standard_normal(m)
    return reduce_robot(Robot(a=a, b=b, g=[0.0, 0.0, 0.0], load=[0.0, 0.0, 1.0], lengths=lengths))


def near_parallel_start(
    m: int, rng: np.random.Generator, samples: int, height: tuple[float, float] = PARALLEL_HEIGHT
) -> tuple[np.ndarray, np.ndarray]:
    """Of `samples` robots drawn by near_parallel_robot, the one with the most real solutions
    (a complete solve), with its solutions: the draws' real counts vary widely, and the search
    climbs fastest from the best of them."""
    best: tuple[int, np.ndarray | None, np.ndarray | None] = (-1, None, None)
    for _ in range(samples):
        p = near_parallel_robot(m, rng, height)
        z = complete_solution_set(m, p, method="parameter", seed=int(rng.integers(1 << 31)))
        if z is not None and int(real_mask(z).sum()) > best[0]:
            best = (int(real_mask(z).sum()), p, z)
    if best[1] is None or best[2] is None:
        raise ValueError(f"none of the {samples} near-parallel robots had a complete solution set")
    return best[1], best[2]
