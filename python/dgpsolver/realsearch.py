"""Robots with many real equilibria: Dietmaier's algorithm (thesis sections 2.3 and 4.3).

The parameters of an all-taut m-cable robot, in the reduced frame of thesis section 4.3.1
(see `dgp_core::realsearch`), are moved step by step so that a pair of complex-conjugate
DGP solutions comes together, merges into a double real root and splits into two real
solutions, while the real solutions already found are kept apart. Each step solves the
linear programme (2.38) (or (2.39), to push a new real pair apart) with HiGHS, updates the
parameters and re-solves every solution by Newton's method from the predicted points; when
Newton fails it falls back to a full parameter-homotopy solve.

    >>> from dgpsolver.realsearch import search, confirm
    >>> run = search(3, budget=200, seed=1)
    >>> run.best_real, confirm(3, run.best_p).real

Distances (2.25)/(2.26) use the pose part (x, q) of the solutions: the position of G and
the unit quaternion, both dimensionless in the reduced frame (rho_1 = 1).
"""

from __future__ import annotations

import argparse
import json
import math
import os
import sys
import time
from concurrent.futures import ProcessPoolExecutor
from dataclasses import asdict, dataclass, field
from typing import Any, Callable, Optional, Sequence

import numpy as np

from . import _core
from .robot import Robot
from .taut import solve_taut

POSE = 7                    # x (3) and q (4) at the front of a solution vector
EXPECTED = {2: 24, 3: 156, 4: 216, 5: 140, 6: 40}
SAME = 1e-6                 # relative pose distance below which two solutions coincide
COORDINATE_BOUND = 5.0      # keeps the robot of a reasonable size (units of rho_1)
LENGTH_BOUNDS = (0.2, 5.0)


# ---- the reduced parameterisation ---------------------------------------------------------

def parameter_count(m: int) -> int:
    """Length of the reduced parameter vector (4.54) of an m-cable robot."""
    return int(_core.realsearch_parameter_count(m))


def reduced_robot(m: int, p: Sequence[float]) -> Robot:
    """The robot of reduced parameters p (reduced frame: rho_1 = 1, unit load along z)."""
    return Robot.from_dict(_core.realsearch_robot(m, np.asarray(p, dtype=float)))


def reduce_robot(robot: Robot) -> np.ndarray:
    """The reduced parameters of a robot (all its cables taut): the same robot moved to the
    frames of section 4.3.1 and scaled so that rho_1 = 1."""
    m = robot.cables
    if not 2 <= m <= 6:
        raise ValueError(f"{m} cables: the search handles 2 to 6")
    scale = float(robot.lengths[0])
    a = (robot.a - robot.a[0]) / scale
    # base frame: z along the load, then a rotation about z putting A_2 in the xz-plane
    ez = robot.load / np.linalg.norm(robot.load)
    helper = np.array([1.0, 0.0, 0.0]) if abs(ez[0]) < 0.9 else np.array([0.0, 1.0, 0.0])
    ex = helper - ez * (helper @ ez)
    ex /= np.linalg.norm(ex)
    base = np.array([ex, np.cross(ez, ex), ez])
    a = a @ base.T
    angle = math.atan2(a[1, 1], a[1, 0])
    c, s = math.cos(angle), math.sin(angle)
    a = a @ np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])
    # platform frame at B_1, B_2 on its x-axis, B_3 in its xy-plane
    b = (robot.b - robot.b[0]) / scale
    g = (robot.g - robot.b[0]) / scale
    u = b[1] / np.linalg.norm(b[1])
    w = b[2] - u * (b[2] @ u) if m >= 3 else np.cross(u, [0.0, 0.0, 1.0] if abs(u[2]) < 0.9 else [1.0, 0.0, 0.0])
    v = w / np.linalg.norm(w)
    frame = np.array([u, v, np.cross(u, v)])
    b, g = b @ frame.T, g @ frame.T
    p = list(robot.lengths[1:] / scale) + [a[1, 0], a[1, 2]] + list(a[2:].ravel())
    p += [b[1, 0]] + ([b[2, 0], b[2, 1]] if m >= 3 else []) + list(b[3:].ravel()) + list(g)
    return np.array(p, dtype=float)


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


PARALLEL_PERTURBATION = (3e-3, 5e-2)       # range of the perturbation of a near-parallel robot (units of rho_1)
PARALLEL_HEIGHT = (0.1, 0.1)               # range of the platform anchors' spread out of their plane


def near_parallel_robot(m: int, rng: np.random.Generator,
                        height: tuple[float, float] = PARALLEL_HEIGHT) -> np.ndarray:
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
    b[:, :2] += 0.1 * rng.standard_normal(2)          # G away from the anchors' centroid
    size = math.exp(rng.uniform(*np.log(PARALLEL_PERTURBATION)))
    a = b + size * rng.standard_normal((m, 3))
    lengths = 1.0 + size * rng.standard_normal(m)
    return reduce_robot(Robot(a=a, b=b, g=[0.0, 0.0, 0.0], load=[0.0, 0.0, 1.0], lengths=lengths))


def near_parallel_start(m: int, rng: np.random.Generator, samples: int,
                        height: tuple[float, float] = PARALLEL_HEIGHT) -> tuple[np.ndarray, np.ndarray]:
    """Of `samples` robots drawn by near_parallel_robot, the one with the most real solutions
    (a complete solve), with its solutions: the draws' real counts vary widely, and the search
    climbs fastest from the best of them."""
    best: tuple[int, Optional[np.ndarray], Optional[np.ndarray]] = (-1, None, None)
    for _ in range(samples):
        p = near_parallel_robot(m, rng, height)
        z = complete_solution_set(m, p, method="parameter", seed=int(rng.integers(1 << 31)))
        if z is not None and int(real_mask(z).sum()) > best[0]:
            best = (int(real_mask(z).sum()), p, z)
    if best[1] is None:
        raise ValueError(f"none of the {samples} near-parallel robots had a complete solution set")
    return best[1], best[2]


def thesis_frame(m: int, p: Sequence[float]) -> Robot:
    """The robot of p in the frame of thesis section 3.1: platform frame at G (G = 0),
    base frame with z along the load; lengths in units of rho_1, load magnitude 1."""
    r = reduced_robot(m, p)
    return Robot(a=r.a, b=r.b - r.g, g=[0.0, 0.0, 0.0], load=r.load, lengths=r.lengths)


# ---- solutions --------------------------------------------------------------------------

def solution_vectors(m: int, p: Sequence[float], method: str = "parameter-then-general", seed: int = 1,
                     threads: Optional[int] = None) -> tuple[np.ndarray, bool]:
    """Every solution with nonzero tensions at p by a full solve, as rows z = (x, q, lambda)
    in the reduced frame, and whether the set is complete."""
    robot = reduced_robot(m, p)
    result = solve_taut(robot, method=method, seed=seed, threads=threads)
    s = result.solutions
    z = np.hstack([s.position, s.quaternion, s.tensions / robot.lengths])
    return z, bool(result.complete)


def complete_solution_set(m: int, p: Sequence[float], method: str, seed: int,
                          threads: Optional[int] = None) -> Optional[np.ndarray]:
    """The solutions at p (rows as solution_vectors gives them) when the full solve is complete
    with the known number of distinct poses; None otherwise."""
    z, complete = solution_vectors(m, p, method=method, seed=seed, threads=threads)
    if not complete or len(z) != EXPECTED[m] or not all_distinct(z):
        return None
    return z


def pose_distance(u: np.ndarray, v: np.ndarray) -> np.ndarray:
    """Relative pose distance between the rows of u and v (q ~ -q), as the engine measures it."""
    flip = v.copy()
    flip[..., 3:7] *= -1
    d = np.minimum(np.linalg.norm(u - v, axis=-1), np.linalg.norm(u - flip, axis=-1))
    return d / (1.0 + np.maximum(np.linalg.norm(u, axis=-1), np.linalg.norm(v, axis=-1)))


def pose_distance_matrix(u: np.ndarray, v: np.ndarray, relative: bool = True) -> np.ndarray:
    """pose_distance between every row of u and every row of v, (len(u), len(v)), from Gram
    matrices: one product instead of a difference per pair. The squared distances carry an
    error of ~1e-16 |u|^2, far below the thresholds they are compared with (1e-6, 1e-4).
    With `relative` False, the distances themselves (q ~ -q still)."""
    nu, nv = np.sum(np.abs(u) ** 2, axis=1), np.sum(np.abs(v) ** 2, axis=1)
    # einsum rather than BLAS: OpenBLAS threads on matrices this small cost more than the
    # products, up to ten times more on a busy machine
    def gram(a: np.ndarray, b: np.ndarray) -> np.ndarray:       # Re(a b^H), in real arithmetic
        return np.einsum("ik,jk->ij", np.hstack([a.real, a.imag]), np.hstack([b.real, b.imag]))

    position, quaternion = gram(u[:, :3], v[:, :3]), gram(u[:, 3:7], v[:, 3:7])
    rest = gram(u[:, 7:], v[:, 7:]) if u.shape[1] > 7 else 0.0
    total = nu[:, None] + nv[None, :]
    near = np.minimum(total - 2 * (position + quaternion + rest), total - 2 * (position - quaternion + rest))
    distance = np.sqrt(np.maximum(near, 0.0))
    if not relative:
        return distance
    return distance / (1.0 + np.maximum(np.sqrt(nu)[:, None], np.sqrt(nv)[None, :]))


def all_distinct(z: np.ndarray) -> bool:
    # poses only: near a singular wrench matrix the tensions are huge and would make two
    # distinct poses look relatively close
    d = pose_distance_matrix(z[:, :POSE], z[:, :POSE])
    np.fill_diagonal(d, np.inf)
    return bool(np.all(d > SAME))


def real_mask(z: np.ndarray) -> np.ndarray:
    size = 1.0 + np.abs(z).max(axis=1)
    return np.all(np.abs(z.imag) <= 1e-8 * size[:, None], axis=1)


def conjugate_pairs(z: np.ndarray, real: np.ndarray) -> Optional[list[tuple[int, int]]]:
    """Pairs (h, k) of complex-conjugate solutions, None when the complex ones do not pair up."""
    complex_ = np.flatnonzero(~real)
    d = pose_distance_matrix(np.conj(z[complex_, :POSE]), z[complex_, :POSE])
    np.fill_diagonal(d, np.inf)
    pairs, used = [], np.zeros(len(complex_), dtype=bool)
    for a in range(len(complex_)):
        if used[a]:
            continue
        row = np.where(used, np.inf, d[a])
        b = int(np.argmin(row))
        if not np.isfinite(row[b]) or row[b] > 1e-4:   # loose: huge solutions (|z| ~ 1e4) pair up only to ~1e-6
            return None
        pairs.append((int(complex_[a]), int(complex_[b])))
        used[[a, b]] = True
    return pairs


def imaginary_distance(z: np.ndarray) -> float:
    """S_h of (2.25) on the pose part."""
    return float(np.abs(z[:POSE].imag).sum())


def real_distance(u: np.ndarray, v: np.ndarray) -> float:
    """D_rs of (2.26) on the pose part (q of v's sign nearest to u's)."""
    d = u[:POSE].real - _aligned(u, v, v[:POSE].real)
    return float(d @ d)


def _aligned(u: np.ndarray, v: np.ndarray, rows: np.ndarray) -> np.ndarray:
    """`rows` (v's pose rows or sensitivities) with the quaternion sign flipped when -q_v is
    nearer to q_u than q_v."""
    if np.linalg.norm(u[3:7] + v[3:7]) < np.linalg.norm(u[3:7] - v[3:7]):
        rows = rows.copy()
        rows[3:7] *= -1
    return rows


def distance_gradient(zr: np.ndarray, zs: np.ndarray, jr: np.ndarray, js: np.ndarray) -> np.ndarray:
    """Gradient of D_rs / 2 with respect to P: (X_r - X_s)^T (J_r - J_s) of (2.36)."""
    d = zr[:POSE].real - _aligned(zr, zs, zs[:POSE].real)
    return d @ (jr[:POSE].real - _aligned(zr, zs, js[:POSE].real))


def imaginary_gradient(z: np.ndarray, j: np.ndarray, smooth: bool = False) -> np.ndarray:
    """Gradient of S_h: sgn(Im X_h)^T Im(J_h) of (2.34). With `smooth`, of the squared
    norm |Im X_h|^2 / 2 instead, which has no kink where a component of Im X_h vanishes."""
    weights = z[:POSE].imag if smooth else np.sign(z[:POSE].imag)
    return weights @ j[:POSE].imag


def smooth_distance(z: np.ndarray) -> float:
    return float(np.sum(z[:POSE].imag ** 2) / 2)


def sensitivities(m: int, p: np.ndarray, z: np.ndarray) -> np.ndarray:
    """dz/dP at every solution: (k, 7 + m, len(p))."""
    return np.asarray(_core.realsearch_sensitivities(m, p, z))


def newton(m: int, p: np.ndarray, z: np.ndarray) -> dict[str, np.ndarray]:
    return dict(_core.realsearch_newton(m, p, z))


def split_pair(m: int, p: np.ndarray, z: np.ndarray) -> np.ndarray:
    """Up to two distinct real solutions near an (almost) merged complex pair (j, 7 + m)."""
    return np.asarray(_core.realsearch_split(m, p, z))


# ---- the linear programmes ---------------------------------------------------------------

def parameter_bounds(m: int, p: np.ndarray, dp_max: float) -> list[tuple[float, float]]:
    """|dP_k| <= dp_max (2.35), intersected with bounds that keep the robot reasonable."""
    lo = np.full(len(p), -COORDINATE_BOUND)
    hi = np.full(len(p), COORDINATE_BOUND)
    lo[: m - 1], hi[: m - 1] = LENGTH_BOUNDS
    return [(max(-dp_max, lo[k] - p[k]), min(dp_max, hi[k] - p[k])) for k in range(len(p))]


def lp_step(objective: np.ndarray, keep_apart: np.ndarray, bounds: list[tuple[float, float]]) -> Optional[np.ndarray]:
    """argmin objective . dP subject to keep_apart @ dP >= 0 and the bounds (HiGHS); None
    when infeasible or when no decrease is possible."""
    from scipy.optimize import linprog

    a_ub = -keep_apart if len(keep_apart) else None
    b_ub = np.zeros(len(keep_apart)) if len(keep_apart) else None
    res = linprog(objective, A_ub=a_ub, b_ub=b_ub, bounds=bounds, method="highs")
    if res.status != 0 or not np.all(np.isfinite(res.x)):
        return None
    if objective @ res.x >= -1e-14 * (1.0 + np.abs(objective).sum()):
        return None
    return np.asarray(res.x)


# ---- the search --------------------------------------------------------------------------

@dataclass
class SearchOptions:
    """Auxiliary parameters of section 4.3.2.1. dp_max: initial bound on each parameter
    change, adapted between dp_min and dp_grow_to; eps: S_h below which a pair counts as
    merging; d_min_fraction: D_min as a fraction of the mean distance between real solutions;
    separate_steps: most steps of (2.39) pushing a new real pair apart; a pair whose S_h
    falls by less than 20% in stall_iterations has D_min relaxed, twice, then is given up; a
    real pair with D_rs below max(crowded, D_min / 10) is pushed apart before anything else;
    when every pair has been given up they are all retried, skip_resets times; trust: largest
    predicted move of a solution in one step, relative to its size; patience: a start stops
    when its best count has not grown for this many iterations (0: never). The longest wait
    before a new best in our runs was 1,100 iterations; one m = 4 start spent its last 29,000
    cycling between two pairs. pair_pool: a new pair is drawn (with the run's seed) among this
    many pairs of shortest S_h, and kept until it is given up or made real; 1 is the thesis'
    rule, the shortest pair at every iteration, under which runs from the same start robot
    differ only by the seeds of their full solves and end alike. sacrifices: when every
    complex pair has been given up (a plateau: none can be made real without losing real
    ones), or when the real count has not changed for `plateau` iterations (two pairs of
    huge solutions may take turns for ever, each resetting the other's stall count), the
    closest real pair is brought together until it merges into a complex pair, and the
    search goes on from there, at most this many times per start (0: the thesis' algorithm,
    which stops there). parallel_samples: a start without a given robot is the best of this
    many robots near the degenerate parallel-cable robot (near_parallel_start) instead of a
    robot of section 5.2 (0); parallel_height: the range of their platform anchors' spread
    out of plane (near_parallel_robot)."""

    dp_max: float = 0.01
    dp_min: float = 1e-6
    dp_grow_to: float = 0.05
    eps: float = math.exp(-4)
    d_min_fraction: float = 1.0 / 6.0
    trust: float = 0.3
    separate_steps: int = 5
    skip_after: int = 12
    stall_iterations: int = 30
    crowded: float = 1e-4
    skip_resets: int = 5
    fallback_method: str = "parameter"
    patience: int = 3000
    pair_pool: int = 1
    sacrifices: int = 0
    plateau: int = 300
    parallel_samples: int = 0
    parallel_height: tuple[float, float] = PARALLEL_HEIGHT


@dataclass
class SearchState:
    """Everything a run needs to continue: written to the checkpoint file."""

    m: int
    seed: int
    p: list[float]
    z_re: list[list[float]]
    z_im: list[list[float]]
    iteration: int = 0
    history: list[int] = field(default_factory=list)
    best_real: int = 0
    best_p: list[float] = field(default_factory=list)
    best_iteration: int = 0         # when best_real was reached
    best_separation: float = 0.0    # D of the closest real pair at best_p
    dp_max: float = 0.01
    trust: float = 0.05
    d_min: float = 0.0
    pair_failures: int = 0
    skipped: list[list[float]] = field(default_factory=list)   # centres Re(X_h) of given-up pairs
    separating: Optional[list[int]] = None
    separate_left: int = 0
    separate_target: float = 0.0
    unseparable: list[list[int]] = field(default_factory=list)
    skip_resets: int = 0
    fallbacks: int = 0
    newton_steps: int = 0
    rejected: int = 0
    reasons: dict[str, int] = field(default_factory=dict)   # rejected steps by cause
    smooth: bool = False
    pair_centre: Optional[list[float]] = None      # Re X_h of the pair, to know it after a full solve
    relaxed: int = 0                # D_min relaxations on the current pair
    pair_since: int = 0             # iteration and S_h when progress on the pair was last checked
    pair_s_since: float = 0.0
    pair_key: Optional[list[int]] = None          # the pair being worked on (indices), and its S_h
    pair_s: Optional[float] = None
    sacrificing: Optional[list[int]] = None       # the real pair being merged, and the tally
    sacrifices: int = 0
    sacrifice_failures: int = 0
    unmergeable: list[list[int]] = field(default_factory=list)
    level_since: int = 0            # iteration when the real count last changed
    done: bool = False
    note: str = ""

    @property
    def z(self) -> np.ndarray:
        return np.array(self.z_re) + 1j * np.array(self.z_im)

    def set_z(self, z: np.ndarray) -> None:
        self.z_re, self.z_im = z.real.tolist(), z.imag.tolist()


def new_state(m: int, seed: int, p: Optional[Sequence[float]] = None, options: Optional[SearchOptions] = None) -> SearchState:
    """A search from reduced parameters p (default: a random robot drawn with `seed`)."""
    opts = options or SearchOptions()
    if m not in EXPECTED:
        raise ValueError(f"{m} cables: the search handles 2 to 6")
    rng = np.random.default_rng(seed)
    if p is None and opts.parallel_samples:
        start, z = near_parallel_start(m, rng, opts.parallel_samples, tuple(opts.parallel_height))
        return _state_at(m, seed, start, z, opts)
    for attempt in range(20):
        # a random start is drawn again; a given one (often nearly singular: the best robot of
        # an earlier run) is solved again with other engine seeds
        start = np.asarray(p, dtype=float) if p is not None else random_start(m, rng)
        z, complete = solution_vectors(m, start, seed=seed + (attempt if p is not None else 0))
        if complete or (p is not None and attempt >= 4):
            break
    if not complete:
        raise ValueError("the start robot's solution set is incomplete: choose another start")
    return _state_at(m, seed, start, z, opts)


def _state_at(m: int, seed: int, start: np.ndarray, z: np.ndarray, opts: SearchOptions) -> SearchState:
    mask = real_mask(z)
    real = int(mask.sum())
    state = SearchState(m=m, seed=seed, p=start.tolist(), z_re=[], z_im=[], history=[real], best_real=real,
                        best_p=start.tolist(), dp_max=opts.dp_max)
    state.set_z(z)
    state.best_separation = real_separation(z, mask)
    return state


def real_separation(z: np.ndarray, real: np.ndarray) -> float:
    """D (2.26) of the closest pair of real solutions (infinite with fewer than two)."""
    dist = Search._real_pairs(z, real)[3]
    return float(np.min(dist)) if len(dist) else math.inf


def save_state(state: SearchState, path: str) -> None:
    """Write the checkpoint atomically, so a run stopped at any moment resumes."""
    tmp = f"{path}.tmp"
    with open(tmp, "w", encoding="utf-8") as f:
        json.dump(asdict(state), f)
    os.replace(tmp, path)


def load_state(path: str) -> SearchState:
    try:
        with open(path, encoding="utf-8") as f:
            data = json.load(f)
        if "best_iteration" not in data and data.get("history"):
            # a checkpoint from before the stop rule: when its best was first reached
            data["best_iteration"] = data["history"].index(max(data["history"]))
        return SearchState(**data)
    except (OSError, json.JSONDecodeError, TypeError) as exc:
        raise ValueError(f"{path}: not a search checkpoint ({exc})") from None


class Search:
    """One run of Dietmaier's algorithm; `step()` does one iteration of Algorithm 1."""

    def __init__(self, state: SearchState, options: Optional[SearchOptions] = None):
        self.state = state
        self.opts = options or SearchOptions()
        self.m = state.m

    # -- bookkeeping
    @property
    def real(self) -> int:
        return int(real_mask(self.state.z).sum())

    def _record(self, p: np.ndarray, z: np.ndarray) -> None:
        s = self.state
        s.p = p.tolist()
        s.set_z(z)
        mask = real_mask(z)
        real = int(mask.sum())
        if real >= s.best_real:
            # Of the robots with the most real solutions, the one whose closest real pair is
            # farthest apart: where a pair has just become real it is nearly double, and an
            # independent solve may see it as one double root.
            separation = real_separation(z, mask)
            if real > s.best_real:
                s.best_iteration = s.iteration
            if real > s.best_real or separation > s.best_separation:
                s.best_real, s.best_p, s.best_separation = real, p.tolist(), separation
        if real != s.history[-1]:
            s.level_since, s.unmergeable = s.iteration, []
        if real > s.history[-1]:
            s.skipped = []          # a new real pair changes the landscape: retry every pair
            s.unseparable = []

    def _valid(self, p: np.ndarray) -> bool:
        try:
            reduced_robot(self.m, p)
            return True
        except ValueError:
            return False

    def _resolve(self, p_new: np.ndarray, predicted: np.ndarray, old_real: np.ndarray) -> Optional[np.ndarray]:
        """Every solution at p_new by Newton from the predicted points; None unless they all
        converge, stay distinct, pair up and every real one stays real."""
        out = newton(self.m, p_new, predicted)
        z = out["z"]
        failed = np.flatnonzero(~out["converged"])
        if 0 < len(failed) <= 4:
            # another start guess for the few that failed: the old solution itself
            again = newton(self.m, p_new, self.state.z[failed])
            z[failed] = again["z"]
            out["converged"][failed] = again["converged"]
        if not (out["converged"].all() and all_distinct(z)):
            return None
        real = real_mask(z)
        if np.any(old_real & ~real) or conjugate_pairs(z, real) is None:
            return None
        return z

    def _full_solve(self, p_new: np.ndarray) -> Optional[np.ndarray]:
        s = self.state
        s.fallbacks += 1
        s.unseparable = []          # a full solve renumbers the solutions
        s.pair_key = None
        seed = (s.seed * 1_000_003 + s.iteration) % 2**63
        return complete_solution_set(self.m, p_new, method=self.opts.fallback_method, seed=seed, threads=1)

    @staticmethod
    def _real_pairs(z: np.ndarray, real: np.ndarray, exclude: tuple[int, ...] = ()):
        """For every pair of real solutions (r, s): X_r - X_s (q of s's sign nearest to r's),
        D_rs, and the sign pattern applied to s, vectorised over the pairs."""
        idx = np.array([h for h in np.flatnonzero(real) if h not in exclude], dtype=int)
        i, k = np.triu_indices(len(idx), 1)
        x = z[idx, :POSE].real
        flip = np.linalg.norm(x[i, 3:] + x[k, 3:], axis=1) < np.linalg.norm(x[i, 3:] - x[k, 3:], axis=1)
        sign = np.ones((len(i), POSE))
        sign[flip, 3:] = -1.0
        d = x[i] - sign * x[k]
        return idx[i], idx[k], d, np.sum(d * d, axis=1), sign

    def _keep_apart(self, z: np.ndarray, j: np.ndarray, real: np.ndarray, skip: tuple[int, ...] = (),
                    d_min: Optional[float] = None) -> np.ndarray:
        """Rows of (2.37) for the real pairs closer than D_min (or `d_min`), except the pair `skip`."""
        r, t, d, dist, sign = self._real_pairs(z, real)
        close = dist < (self.state.d_min if d_min is None else d_min)
        if skip:
            close &= ~(((r == skip[0]) & (t == skip[1])) | ((r == skip[1]) & (t == skip[0])))
        jr = j[r[close], :POSE].real
        jt = j[t[close], :POSE].real * sign[close][:, :, None]
        return np.einsum("pa,pan->pn", d[close], jr - jt).reshape(-1, len(self.state.p))

    def _set_d_min(self, z: np.ndarray, real: np.ndarray) -> None:
        dist = self._real_pairs(z, real)[3]
        self.state.d_min = self.opts.d_min_fraction * float(np.mean(dist)) if len(dist) else 0.0

    def _choose_pair(self, z: np.ndarray, pairs: list[tuple[int, int]]) -> Optional[tuple[int, int]]:
        """The pair of shortest S_h that has not been given up; with a pool of several, the
        current pair while it lasts, else one drawn among the pool's shortest."""
        skipped = np.array(self.state.skipped).reshape(-1, POSE)
        candidates = []
        for h, k in pairs:
            centre = z[h, :POSE].real
            if len(skipped) and np.min(np.linalg.norm(skipped - centre, axis=1)) < 0.05 * (1 + np.linalg.norm(centre)):
                continue
            candidates.append((imaginary_distance(z[h]), (h, k)))
        if not candidates:
            return None
        pool = self.opts.pair_pool
        if pool <= 1:
            return min(candidates, key=lambda c: c[0])[1]
        for _, pair in candidates:
            if sorted(pair) == self.state.pair_key:
                return pair
        candidates.sort(key=lambda c: c[0])
        rng = np.random.default_rng([self.state.seed, self.state.iteration])
        return candidates[int(rng.integers(min(pool, len(candidates))))][1]

    # -- one iteration
    def step(self) -> None:
        s, opts = self.state, self.opts
        if s.done:
            return
        if opts.patience and s.iteration - s.best_iteration >= opts.patience:
            s.done, s.note = True, f"no new best in {opts.patience} iterations"
            return
        s.iteration += 1
        p, z = np.array(s.p), s.z
        real = real_mask(z)
        pairs = conjugate_pairs(z, real)
        if pairs is None:           # cannot happen after an accepted step; recover by a full solve
            fresh = self._full_solve(p)
            if fresh is not None:
                self._record(p, fresh)
            s.history.append(self.real)
            return
        if not pairs:
            s.done, s.note = True, "every solution is real"
            s.history.append(self.real)
            return
        j = sensitivities(self.m, p, z)
        if s.sacrificing is not None:
            self._sacrifice(p, z, j, real)
            s.history.append(self.real)
            return
        if s.separating is None or s.separate_left <= 0:
            # a near-double real pair stalls every step (huge sensitivities): push it apart first
            crowded = self._closest_real_pair(z, real)
            threshold = max(opts.crowded, 0.1 * s.d_min)
            if (crowded is not None and list(crowded) not in s.unseparable
                    and real_distance(z[crowded[0]], z[crowded[1]]) < threshold):
                s.separating, s.separate_left = list(crowded), opts.separate_steps
                s.separate_target = 2 * threshold
        if s.separating is not None and s.separate_left > 0:
            self._separate(p, z, j, real)
        else:
            s.separating = None
            self._approach(p, z, j, real, pairs)
        s.history.append(self.real)

    def _approach(self, p: np.ndarray, z: np.ndarray, j: np.ndarray, real: np.ndarray,
                  pairs: list[tuple[int, int]]) -> None:
        """(2.38): bring the chosen complex pair closer, or make it real."""
        s, opts = self.state, self.opts
        pair = self._choose_pair(z, pairs)
        stuck = pair is None or s.iteration - s.level_since >= opts.plateau
        if stuck and s.sacrifices < opts.sacrifices and self._start_sacrifice(z, real):
            return
        if pair is None and s.skip_resets < opts.skip_resets:
            # every pair given up: the parameters have moved since, so try them all again
            s.skipped, s.skip_resets = [], s.skip_resets + 1
            pair = self._choose_pair(z, pairs)
        if pair is None:
            s.done, s.note = True, "every remaining complex pair was given up"
            return
        h = pair[0]
        # Newton keeps the order of the solutions, so the pair is known by its indices
        key = sorted(pair)
        s_h = imaginary_distance(z[h])
        centre = z[h, :POSE].real
        same = s.pair_key == key or (s.pair_centre is not None and np.linalg.norm(centre - s.pair_centre)
                                      < 0.05 * (1.0 + np.linalg.norm(centre)))
        s.pair_centre = centre.tolist()
        if not same:
            # a new pair: reset the auxiliary parameters (section 4.3.2.1)
            s.dp_max, s.pair_failures, s.relaxed = opts.dp_max, 0, 0
            s.pair_since, s.pair_s_since = s.iteration, s_h
            self._set_d_min(z, real)
        elif s.iteration - s.pair_since >= opts.stall_iterations:
            # stalled (the kept-apart real pairs hold it back): relax D_min, then give up the pair
            if s_h > 0.8 * s.pair_s_since:
                if s.relaxed < 2:
                    s.d_min *= 0.5
                    s.relaxed += 1
                else:
                    s.skipped.append(z[h, :POSE].real.tolist())
                    s.pair_key = None
                    s.reasons["stalled"] = s.reasons.get("stalled", 0) + 1
                    return
            s.pair_since, s.pair_s_since = s.iteration, s_h
        s.pair_key, s.pair_s = key, s_h
        # (2.25) has kinks where a component of Im X_h crosses zero; after a step that failed to
        # decrease it, the smooth squared norm is used until the next accepted step
        objective = imaginary_gradient(z[h], j[h], smooth=s.smooth)
        keep = self._keep_apart(z, j, real)
        dp = lp_step(objective, keep, parameter_bounds(self.m, p, s.dp_max))
        if dp is None and len(keep):
            s.d_min *= 0.5              # relax the constraints
            dp = lp_step(objective, self._keep_apart(z, j, real), parameter_bounds(self.m, p, s.dp_max))
        if dp is None:
            self._failed(z, h, "no LP step")
            return
        # a merging pair moves fast by nature (S_h ~ sqrt of the distance to the fold): only
        # the other solutions limit the step, or the pair would approach the fold forever
        dp = self._trusted(z, j, dp, exclude=pair if s_h < opts.eps else ())
        if s_h >= opts.eps and -(objective @ dp) > 0.5 * s_h and not s.smooth:
            dp *= 0.5 * s_h / -(objective @ dp)     # far from the fold, halve S_h at most per step
        p_new = p + dp
        if not self._valid(p_new):
            self._failed(z, h, "invalid robot")
            return
        predicted = z + j @ dp
        z_new = self._resolve(p_new, predicted, real)
        if z_new is None:
            z_new = self._merge(p_new, predicted, z, real, pair)
        if z_new is None:
            self._failed(z, h, "Newton")
            return
        new_real = real_mask(z_new)
        became_real = new_real.sum() > real.sum()
        # same index order after Newton; after a full solve the pair is found by its centre
        still = self._find(z_new, z[h])
        measure = smooth_distance if s.smooth else imaginary_distance
        if not became_real and still is not None and measure(z_new[still]) >= measure(z[h]):
            self._failed(z, h, "no decrease")
            s.smooth = not s.smooth
            return
        s.smooth = False
        s.newton_steps += 1
        s.pair_failures = 0
        self._record(p_new, z_new)
        s.dp_max = min(s.dp_max * 1.5, opts.dp_grow_to)
        s.trust = min(s.trust * 1.5, opts.trust)
        if became_real:
            near = self._nearest_real_pair(z_new, new_real, z[h])
            if near is not None:
                s.separating, s.separate_left = list(near), opts.separate_steps
                s.separate_target = max(2 * s.d_min, 10 * opts.crowded)

    # -- a step down from a plateau
    def _start_sacrifice(self, z: np.ndarray, real: np.ndarray) -> bool:
        """Choose the closest real pair not tried before to merge, among the `skip_after`
        closest (past them the pairs are far apart, and trying each of the thousands of
        pairs of a crowded set would only spin); False when none is left."""
        s = self.state
        r, t, _, dist, _ = self._real_pairs(z, real)
        for n in np.argsort(dist)[:self.opts.skip_after]:
            pair = sorted((int(r[n]), int(t[n])))
            if pair not in s.unmergeable:
                s.sacrificing, s.sacrifice_failures, s.dp_max = pair, 0, self.opts.dp_max
                return True
        return False

    def _sacrifice(self, p: np.ndarray, z: np.ndarray, j: np.ndarray, real: np.ndarray) -> None:
        """(2.39) reversed: bring the real pair (u, v) together, the other real pairs held by
        (2.37) once closer than it, until the pair merges. Past the fold Newton's method from
        real points cannot follow it into the complex plane, so the step that merges it ends
        in a full solve, accepted when it counts exactly two real solutions fewer."""
        s = self.state
        u, v = s.sacrificing
        if not (real[u] and real[v]):
            s.sacrificing = None
            return
        gain, distance = distance_gradient(z[u], z[v], j[u], j[v]), real_distance(z[u], z[v])
        # the others are held only once closer than the pair itself: the approach's D_min
        # holds most of them when the solutions are crowded, and no step would be left
        keep = self._keep_apart(z, j, real, skip=(u, v), d_min=distance)
        dp = lp_step(gain, keep, parameter_bounds(self.m, p, s.dp_max))
        p_new = None if dp is None else p + self._trusted(z, j, dp, exclude=(u, v))
        if p_new is None or not self._valid(p_new):
            self._sacrifice_failed()
            return
        others = real.copy()
        others[[u, v]] = False
        z_new = self._resolve(p_new, z + j @ (p_new - p), others)
        if z_new is not None and real_mask(z_new)[[u, v]].all():
            if real_distance(z_new[u], z_new[v]) >= distance:
                self._sacrifice_failed()
                return
            s.newton_steps += 1
            s.dp_max = min(s.dp_max * 1.5, self.opts.dp_grow_to)
            self._record(p_new, z_new)
            return
        centre = 0.5 * (z[u, :POSE].real + _aligned(z[u], z[v], z[v, :POSE].real))
        # a full solve only where the pair is predicted to cross the fold: elsewhere Newton's
        # failure means the step is too long
        crossing = distance + 2 * gain @ (p_new - p) <= 0
        if z_new is None and not crossing:
            self._sacrifice_failed()
            return
        fresh = z_new if z_new is not None else self._full_solve(p_new)
        if fresh is None or real_mask(fresh).sum() != real.sum() - 2:
            self._sacrifice_failed()
            return
        self._record(p_new, fresh)
        # the new complex pair waits until the others have been tried again
        s.sacrificing, s.sacrifices, s.skip_resets, s.pair_key = None, s.sacrifices + 1, 0, None
        s.skipped = [centre.tolist()]
        s.reasons["sacrificed"] = s.reasons.get("sacrificed", 0) + 1

    def _sacrifice_failed(self) -> None:
        s = self.state
        s.rejected += 1
        s.dp_max *= 0.5
        s.sacrifice_failures += 1
        if s.dp_max < self.opts.dp_min or s.sacrifice_failures >= self.opts.skip_after:
            s.unmergeable.append(list(s.sacrificing))
            # back to the pairs for another `plateau` iterations before the next attempt
            s.sacrificing, s.level_since, s.dp_max = None, s.iteration, self.opts.dp_max

    def _trusted(self, z: np.ndarray, j: np.ndarray, dp: np.ndarray, exclude: tuple[int, ...] = ()) -> np.ndarray:
        """dP shortened (same direction, so still optimal and feasible) until no solution is
        predicted to move by more than `trust` relative to its size, nor by more than a quarter
        of its distance to the nearest other solution (else Newton may land on that one): the
        LP's box (2.35) alone lets 7m - 8 parameters move at once, too far for the
        linearisation. The solutions of `exclude` (a pair meant to merge or to part) are only
        held to the second rule, with respect to the others."""
        # pose part only: near a singular wrench matrix the tensions blow up, the pose does not
        x = z[:, :POSE]
        move = np.linalg.norm(j[:, :POSE] @ dp, axis=1)
        near = pose_distance_matrix(x, x, relative=False)
        np.fill_diagonal(near, np.inf)
        ex = list(exclude)
        if len(ex) == 2:
            near[ex[0], ex[1]] = near[ex[1], ex[0]] = np.inf
        limit = np.minimum(self.state.trust * (1.0 + np.linalg.norm(x, axis=1)), 0.25 * near.min(axis=1))
        if ex:
            limit[ex] = 0.25 * near[ex].min(axis=1)
        if not len(move):
            return dp
        if (limit <= 0.0).any():
            return np.zeros_like(dp)     # two solutions coincide: no step can be trusted
        ratio = float(np.max(move / limit))
        return dp / ratio if ratio > 1.0 else dp

    def _merge(self, p_new: np.ndarray, predicted: np.ndarray, z: np.ndarray, real: np.ndarray,
               pair: tuple[int, int]) -> Optional[np.ndarray]:
        """When Newton fails: the chosen pair may have merged and split into two real solutions
        (Newton in real arithmetic near Re(X_h)); otherwise a full solve."""
        h, k = pair
        others = [i for i in range(len(z)) if i not in pair]
        out = newton(self.m, p_new, predicted[others])
        if out["converged"].all() and all_distinct(out["z"]) and imaginary_distance(z[h]) < self.opts.eps * 10:
            two = split_pair(self.m, p_new, predicted[h])
            if len(two) < 2:
                two = split_pair(self.m, p_new, z[h])
            if len(two) == 2:
                z_new = predicted.copy()
                z_new[others] = out["z"]
                z_new[h], z_new[k] = two[0], two[1]
                if self._acceptable(z_new, real):
                    return z_new
        if self.state.pair_failures < 2:
            return None             # a shorter step first; the full solve only when it keeps failing
        fresh = self._full_solve(p_new)
        if fresh is not None and real_mask(fresh).sum() >= real.sum():
            return fresh
        return None

    def _acceptable(self, z_new: np.ndarray, old_real: np.ndarray) -> bool:
        new_real = real_mask(z_new)
        return (all_distinct(z_new) and not np.any(old_real & ~new_real)
                and conjugate_pairs(z_new, new_real) is not None)

    def _separate(self, p: np.ndarray, z: np.ndarray, j: np.ndarray, real: np.ndarray) -> None:
        """(2.39): push the new real pair (u, v) apart until D_uv >= 2 D_min."""
        s = self.state
        u, v = s.separating
        s.separate_left -= 1
        if not (real[u] and real[v]) or real_distance(z[u], z[v]) >= s.separate_target:
            s.separating = None
            return
        gain = distance_gradient(z[u], z[v], j[u], j[v])
        dp = lp_step(-gain, self._keep_apart(z, j, real, skip=(u, v)), parameter_bounds(self.m, p, s.dp_max))
        if dp is None or s.separate_left == 0:
            s.separating = None
            s.unseparable.append([u, v])     # not again until the solution set changes
        if dp is None:
            return
        dp = self._trusted(z, j, dp, exclude=(u, v))   # the new pair is near-double: it moves fast
        p_new = p + dp
        z_new = self._resolve(p_new, z + j @ dp, real) if self._valid(p_new) else None
        if z_new is None or real_distance(z_new[u], z_new[v]) <= real_distance(z[u], z[v]):
            s.dp_max *= 0.5
            s.rejected += 1
            return
        s.newton_steps += 1
        self._record(p_new, z_new)

    def polish(self, steps: int) -> None:
        """Push the closest real pair apart by (2.39), `steps` times, keeping every real
        solution: the search ends on a robot whose newest real pairs are nearly double, which
        an independent solve may then take for complex ones."""
        s = self.state
        for _ in range(steps):
            p, z = np.array(s.p), s.z
            real = real_mask(z)
            pair = self._closest_real_pair(z, real)
            if pair is None:
                return
            u, v = pair
            s.d_min = max(s.d_min, 2 * real_distance(z[u], z[v]))
            s.separating, s.separate_left, s.separate_target, s.unseparable = [u, v], 2, math.inf, []
            self._separate(p, z, sensitivities(self.m, p, z), real)
        s.separating = None

    def _failed(self, z: np.ndarray, h: int, reason: str) -> None:
        """Smaller steps; after repeated failures give the pair up and go to another."""
        s = self.state
        s.rejected += 1
        s.reasons[reason] = s.reasons.get(reason, 0) + 1
        s.dp_max *= 0.5
        s.trust = max(s.trust * 0.5, 1e-4)
        s.pair_failures += 1
        if s.dp_max < self.opts.dp_min or s.pair_failures >= self.opts.skip_after:
            s.skipped.append(z[h, :POSE].real.tolist())
            s.dp_max, s.pair_failures = self.opts.dp_max, 0
            s.pair_key = None

    @staticmethod
    def _find(z: np.ndarray, target: np.ndarray) -> Optional[int]:
        """The complex solution of z nearest to target, if close."""
        d = pose_distance(z[:, :POSE], target[None, :POSE])
        d[real_mask(z)] = np.inf
        k = int(np.argmin(d))
        return k if d[k] < 0.05 else None

    def _closest_real_pair(self, z: np.ndarray, real: np.ndarray) -> Optional[tuple[int, int]]:
        r, t, _, dist, _ = self._real_pairs(z, real)
        if len(dist) == 0:
            return None
        n = int(np.argmin(dist))
        return int(r[n]), int(t[n])

    @staticmethod
    def _nearest_real_pair(z: np.ndarray, real: np.ndarray, centre: np.ndarray) -> Optional[tuple[int, int]]:
        idx = np.flatnonzero(real)
        if len(idx) < 2:
            return None
        d = pose_distance(z[idx, :POSE], np.tile(centre[:POSE].real, (len(idx), 1)))
        near = idx[np.argsort(d)[:4]]
        # the closest two of the four real solutions nearest to the merged pair
        pairs = [(a_, b_) for n_, a_ in enumerate(near) for b_ in near[n_ + 1:]]
        a_, b_ = min(pairs, key=lambda ab: real_distance(z[ab[0]], z[ab[1]]))
        return int(a_), int(b_)

    def progress_line(self) -> str:
        s = self.state
        pair = f"S={s.pair_s:.2e}" if s.pair_s is not None else "-"
        return (f"start {s.seed}: iteration {s.iteration}, real {self.real}/{EXPECTED[self.m]}"
                f" (best {s.best_real}), pair {pair}, dPmax {s.dp_max:.1e}, fallbacks {s.fallbacks}")


@dataclass
class SearchRun:
    """A finished (or stopped) run: best count and robot, and the real count per iteration."""

    m: int
    seed: int
    best_real: int
    best_p: list[float]
    history: list[int]
    iterations: int
    fallbacks: int
    note: str


def search(m: int, budget: int, seed: int = 1, start: Optional[Sequence[float]] = None,
           checkpoint: Optional[str] = None, options: Optional[SearchOptions] = None,
           progress: Optional[Callable[[str], None]] = None, time_limit: Optional[float] = None,
           polish: int = 150) -> SearchRun:
    """Run Dietmaier's algorithm for `budget` iterations (or `time_limit` seconds) from a random
    robot drawn with `seed` (or the reduced parameters `start`), then `polish` steps pushing the
    closest real pairs apart when the run ends on its best count. With `checkpoint`, the state
    is saved there now and then, and a run whose checkpoint exists resumes from it."""
    opts = options or SearchOptions()
    if budget < 0:
        raise ValueError(f"budget is {budget}, it must be nonnegative")
    if checkpoint and os.path.exists(checkpoint):
        state = load_state(checkpoint)
        if state.m != m or state.seed != seed:
            raise ValueError(f"{checkpoint}: checkpoint of another run (m={state.m}, seed={state.seed})")
    else:
        state = new_state(m, seed, start, opts)
    run = Search(state, opts)
    began, saved = time.monotonic(), time.monotonic()
    while state.iteration < budget and not state.done:
        if time_limit is not None and time.monotonic() - began > time_limit:
            state.note = "time limit"
            break
        run.step()
        now = time.monotonic()
        if checkpoint and now - saved > 10.0:
            save_state(state, checkpoint)
            saved = now
        if progress and (state.iteration % 20 == 0 or state.done):
            progress(run.progress_line())
    if checkpoint:
        save_state(state, checkpoint)
    best_p = state.best_p
    if polish:
        # on a copy: a resumed run goes on from the unpolished state, as an uninterrupted one
        copy = Search(SearchState(**json.loads(json.dumps(asdict(state)))), opts) if run.real == state.best_real \
            else _best_robot_search(m, seed, state, opts)
        if copy is not None:
            copy.polish(polish)
            if copy.real >= state.best_real:
                best_p = copy.state.p
    return SearchRun(m=m, seed=seed, best_real=state.best_real, best_p=best_p, history=state.history,
                     iterations=state.iteration, fallbacks=state.fallbacks, note=state.note)


def _best_robot_search(m: int, seed: int, state: SearchState, opts: SearchOptions) -> Optional[Search]:
    """A search at the best robot of a run that has left it, from a full solve that counts
    the run's best (its solutions were not kept): its newest real pairs are nearly double, and
    pushed apart they are what an independent solve counts. None when no solve counts it."""
    for method in ("parameter", "general"):
        z = complete_solution_set(m, state.best_p, method=method, seed=seed)
        if z is not None and int(real_mask(z).sum()) == state.best_real:
            return Search(_state_at(m, seed, np.asarray(state.best_p), z, opts), opts)
    return None


def _print_progress(line: str) -> None:
    print(line, file=sys.stderr, flush=True)


def _search_job(args: tuple) -> SearchRun:
    m, budget, seed, checkpoint, options, time_limit, verbose = args
    report = _print_progress if verbose else None
    return search(m, budget, seed=seed, checkpoint=checkpoint, options=options, progress=report, time_limit=time_limit)


def search_many(m: int, budget: int, seeds: Sequence[int], workers: int = 1, checkpoint_dir: Optional[str] = None,
                options: Optional[SearchOptions] = None, time_limit: Optional[float] = None,
                verbose: bool = False) -> list[SearchRun]:
    """Independent runs, one per seed, on `workers` processes (each run is sequential)."""
    if checkpoint_dir:
        os.makedirs(checkpoint_dir, exist_ok=True)
    jobs = [(m, budget, seed, os.path.join(checkpoint_dir, f"m{m}_seed{seed}.json") if checkpoint_dir else None,
             options, time_limit, verbose) for seed in seeds]
    if workers <= 1:
        return [_search_job(j) for j in jobs]
    with ProcessPoolExecutor(max_workers=workers) as pool:
        return list(pool.map(_search_job, jobs))


def search_chain(m: int, budget: int, seeds: Sequence[int], start: Optional[Sequence[float]] = None,
                 checkpoint_dir: Optional[str] = None, options: Optional[SearchOptions] = None,
                 time_limit: Optional[float] = None, verbose: bool = False) -> list[SearchRun]:
    """Runs one after another, one per seed, each from the best robot of the runs before it
    (the first from `start`, or its seed's random robot). A robot with many real solutions
    is a better start than a random one: a new seed takes other pairs in another order, and
    the records of m = 4 and 5 grew this way after a first run had levelled off."""
    if checkpoint_dir:
        os.makedirs(checkpoint_dir, exist_ok=True)
    report = _print_progress if verbose else None
    runs: list[SearchRun] = []
    best_real, best_p = -1, None if start is None else list(start)
    for seed in seeds:
        ck = os.path.join(checkpoint_dir, f"m{m}_chain_seed{seed}.json") if checkpoint_dir else None
        run = search(m, budget, seed=seed, start=best_p, checkpoint=ck, options=options, progress=report,
                     time_limit=time_limit)
        runs.append(run)
        if run.best_real >= best_real:
            # ties go to the newer robot: its real pairs have been pushed apart again
            best_real, best_p = run.best_real, run.best_p
    return runs


# ---- confirmation and outputs ------------------------------------------------------------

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


def confirm(m: int, p: Sequence[float], seed: int = 7, threads: Optional[int] = None) -> Confirmation:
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
        np.min(pose_distance(np.tile(x, (len(rg), 1)), poses(rg))) < 1e-6 for x in poses(rp))
    return Confirmation(real=len(rp), real_parameter=len(rp), real_general=len(rg),
                        complete=par.complete and gen.complete, agree=bool(agree),
                        paired=paired(par.solutions) and paired(gen.solutions))


@dataclass
class Fragility:
    """Real solution counts of robots perturbed from one robot by a tolerance: every
    parameter of the reduced vector (4.54) (coordinates and lengths, in units of rho_1)
    moved by a uniform random amount in [-tolerance, tolerance]."""

    real: int                   # the robot's own count
    tolerance: float
    counts: list[int]           # per perturbed robot whose solve was complete, its complex solutions paired
    incomplete: int             # perturbed robots whose solve fell short or left one unpaired (not counted)

    @property
    def kept(self) -> float:
        """Fraction of the perturbed robots with at least the robot's own count."""
        return float(np.mean(np.array(self.counts) >= self.real)) if self.counts else math.nan


def fragility(m: int, p: Sequence[float], tolerance: float, samples: int = 100, seed: int = 1,
              threads: Optional[int] = None) -> Fragility:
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


def config_text(m: int, p: Sequence[float], comment: str = "") -> str:
    """The robot of p as DGP-Solver's RobotConfig.txt, in the frame of section 3.1."""
    r = thesis_frame(m, p)

    def pts(a: np.ndarray) -> str:
        return "; ".join(", ".join(f"{v:.12g}" for v in row) for row in a)

    lines = [f"# {line}" for line in comment.splitlines()]
    lines += [
        "# B is given relative to the load point G, so G is the platform-frame origin; z is along the load.",
        f"Coordinates Points A: {pts(r.a)}",
        f"Coordinates Points B: {pts(r.b)}",
        "Coordinates Point G: 0, 0, 0",
        f"Load: {pts(r.load[None, :])}",
        f"Cable Lengths: {', '.join(f'{v:.12g}' for v in r.lengths)}",
        f"Cable Groups: {m}",
        "NCPUs:",
        "Method Type: 1",
        "NSolMiss: 1",
        "CONFIG",
        "END",
    ]
    return "\n".join(lines) + "\n"


def real_table(m: int, p: Sequence[float], seed: int = 7) -> str:
    """The real solutions of the robot of p (frame of section 3.1): G, Rodrigues parameters, tensions."""
    result = solve_taut(thesis_frame(m, p), seed=seed)
    real = result.solutions.real()
    header = ["conf", "x", "y", "z", "e1", "e2", "e3"] + [f"tau{i + 1}" for i in range(m)]
    rows = [[str(k + 1)] + [f"{v:.6f}" for v in real.position[k]] + [f"{v:.6f}" for v in real.rodrigues[k]]
            + [f"{v:.6f}" for v in real.tensions[k]] for k in range(len(real))]
    widths = [max([len(h)] + [len(r[c]) for r in rows]) for c, h in enumerate(header)]
    lines = [f"real solutions: {len(real)} of {result.found} ({result.expected} expected)"]
    lines += ["  ".join(c.rjust(w) for c, w in zip(row, widths)) for row in [header] + rows]
    return "\n".join(lines) + "\n"


def plot_history(runs: Sequence[SearchRun], path: str) -> None:
    """The number of real solutions against the iteration, one line per run."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(7, 4))
    for r in runs:
        ax.step(range(len(r.history)), r.history, where="post", label=f"seed {r.seed}")
    ax.set_xlabel("iteration")
    ax.set_ylabel("real solutions")
    m = runs[0].m if runs else 0
    ax.set_title(f"{m} cables: real solutions of {EXPECTED.get(m, '?')}")
    ax.grid(True, alpha=0.3)
    if len(runs) <= 10:
        ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)


# ---- command line ------------------------------------------------------------------------

def add_search_parser(sub: Any) -> None:
    p = sub.add_parser(
        "search", help="robots with many real equilibria (Dietmaier's algorithm)",
        description="Move a robot's parameters so that its all-taut DGP has as many real solutions as"
                    " possible (thesis sections 2.3 and 4.3); the best robot is confirmed by two"
                    " independent full solves.")
    p.add_argument("--cables", type=int, required=True, help="number of taut cables m, 2 to 6")
    p.add_argument("--budget", type=int, default=200, help="iterations per start (default 200)")
    p.add_argument("--starts", type=int, default=1, help="independent random starts (default 1)")
    p.add_argument("--seed", type=int, default=1, help="seed of the first start; start i uses seed + i")
    p.add_argument("--start", metavar="CONFIG", help="start from this robot (all its cables taut) instead")
    p.add_argument("--workers", type=int, default=1, help="starts run in parallel on this many processes")
    p.add_argument("--time-limit", type=float, help="seconds per start (stops earlier than the budget)")
    p.add_argument("--checkpoint", metavar="DIR", help="checkpoint folder: a stopped run resumes from it")
    p.add_argument("-o", "--output", metavar="DIR",
                   help="write best_robot.txt, real_solutions.txt, history.png and summary.json to DIR")
    p.add_argument("--patience", type=int, default=SearchOptions.patience,
                   help="a start stops when its best count has not grown for this many iterations"
                        f" (default {SearchOptions.patience}; 0: never)")
    p.add_argument("--pair-pool", type=int, default=SearchOptions.pair_pool, metavar="K",
                   help="draw each new complex pair among the K of shortest imaginary distance (default 1:"
                        " always the shortest, the thesis' rule); with K > 1 the seeds of a chain explore")
    p.add_argument("--sacrifices", type=int, default=SearchOptions.sacrifices, metavar="N",
                   help="when every complex pair has been given up, merge the closest real pair and go on,"
                        " at most N times per start (default 0: stop there, as the thesis' algorithm)")
    p.add_argument("--plateau", type=int, default=SearchOptions.plateau, metavar="N",
                   help="with --sacrifices: a sacrifice also starts when the real count has not changed for N"
                        f" iterations (default {SearchOptions.plateau}; the records of m = 5 came with 1000)")
    p.add_argument("--near-parallel", type=int, default=SearchOptions.parallel_samples, metavar="N",
                   help="a random start is the best of N robots near the degenerate parallel-cable robot"
                        " (base anchors = platform anchors, equal lengths) instead of a robot of section 5.2"
                        " (default 0); about 0.1 s per robot")
    p.add_argument("--parallel-height", type=float, nargs="+", default=list(PARALLEL_HEIGHT), metavar="H",
                   help="with --near-parallel: the spread of the platform anchors out of their plane, one value"
                        f" or a range LOW HIGH drawn log-uniformly per robot (default {PARALLEL_HEIGHT[0]})")
    p.add_argument("--chain", action="store_true",
                   help="run the starts one after another, each from the best robot of the ones before"
                        " (the first from --start or its random robot)")
    p.add_argument("--quiet", action="store_true", help="no progress lines")
    p.set_defaults(handler=run_search_cli)


def run_search_cli(args: argparse.Namespace) -> int:
    m = args.cables
    if m not in EXPECTED:
        raise ValueError(f"--cables: {m} cables, the search handles 2 to 6")
    if min(args.budget, args.patience, args.sacrifices, args.near_parallel) < 0 or min(
            args.starts, args.workers, args.pair_pool, args.plateau) < 1:
        raise ValueError("--budget, --patience, --sacrifices and --near-parallel must be nonnegative, --starts,"
                         " --workers, --pair-pool and --plateau at least 1")
    height = args.parallel_height * 2 if len(args.parallel_height) == 1 else args.parallel_height
    if len(height) != 2 or not 0.0 < height[0] <= height[1]:
        raise ValueError("--parallel-height takes one positive value or a range LOW HIGH with 0 < LOW <= HIGH")
    options = SearchOptions(patience=args.patience, pair_pool=args.pair_pool, sacrifices=args.sacrifices,
                            plateau=args.plateau, parallel_samples=args.near_parallel,
                            parallel_height=(height[0], height[1]))
    report = None if args.quiet else _print_progress
    if args.chain and args.workers > 1:
        raise ValueError("--chain runs its starts one after another: --workers must be 1")
    start = None
    if args.start:
        from .config import read_config

        robot = read_config(args.start).robot
        if robot.cables != m:
            raise ValueError(f"{args.start}: the robot has {robot.cables} cables, --cables is {m}")
        start = reduce_robot(robot)
    seeds = [args.seed + i for i in range(args.starts)]
    if args.chain:
        runs = search_chain(m, args.budget, seeds, start=start, checkpoint_dir=args.checkpoint, options=options,
                            time_limit=args.time_limit, verbose=report is not None)
    elif start is not None:
        ck = os.path.join(args.checkpoint, f"m{m}_start.json") if args.checkpoint else None
        if args.checkpoint:
            os.makedirs(args.checkpoint, exist_ok=True)
        runs = [search(m, args.budget, seed=args.seed, start=start, checkpoint=ck,
                       options=options, progress=report, time_limit=args.time_limit)]
    else:
        runs = search_many(m, args.budget, seeds, workers=args.workers, checkpoint_dir=args.checkpoint,
                           options=options, time_limit=args.time_limit, verbose=report is not None)
    # in a chain a later run that ties holds the same robot with its pairs pushed apart again
    best = max(reversed(runs) if args.chain else runs, key=lambda r: r.best_real)
    check = confirm(m, best.best_p)
    status = "confirmed" if check.confirmed else "NOT confirmed"
    lines = [f"{r.m} cables, seed {r.seed}: best {r.best_real} real of {EXPECTED[m]} after {r.iterations}"
             f" iterations ({r.fallbacks} full solves){', ' + r.note if r.note else ''}" for r in runs]
    lines.append(f"best robot (seed {best.seed}): {check.real} real solutions, {status} by independent"
                 f" solves (parameter homotopy {check.real_parameter}, general {check.real_general})")
    if args.output:
        os.makedirs(args.output, exist_ok=True)
        comment = (f"{m} cables: {check.real} real solutions of {EXPECTED[m]} ({status}: parameter homotopy"
                   f" {check.real_parameter}, general solve {check.real_general}); found by dgpsolver search,"
                   f" seed {best.seed}, {best.iterations} iterations")
        with open(os.path.join(args.output, "best_robot.txt"), "w", encoding="utf-8") as f:
            f.write(config_text(m, best.best_p, comment))
        with open(os.path.join(args.output, "real_solutions.txt"), "w", encoding="utf-8") as f:
            f.write(real_table(m, best.best_p))
        with open(os.path.join(args.output, "summary.json"), "w", encoding="utf-8") as f:
            json.dump({"m": m, "runs": [asdict(r) for r in runs], "best_seed": best.seed,
                       "confirmation": asdict(check)}, f, indent=1)
        plot_history(runs, os.path.join(args.output, "history.png"))
        lines.append(f"results written to {args.output}")
    print("\n".join(lines))
    return 0 if check.confirmed else 3
