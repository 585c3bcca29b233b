"""The solution set of a robot of the search, from a full solve: each solution a row
z = (x, q, lambda) in the reduced frame (position of G, unit quaternion, tensions over
lengths), and which rows are real, distinct, or pair up as complex conjugates.
"""

from __future__ import annotations

import numpy as np
import numpy.typing as npt

from ..counts import NONZERO_TENSION_COUNTS
from ..taut import solve_taut
from .reduced import reduced_robot

POSE = 7  # x (3) and q (4) at the front of a solution vector
EXPECTED = NONZERO_TENSION_COUNTS  # m -> the generic number of solutions the search counts real ones of
SAME = 1e-6  # relative pose distance below which two solutions coincide


def solution_vectors(
    m: int, p: npt.ArrayLike, method: str = "parameter-then-general", seed: int = 1, threads: int | None = None
) -> tuple[np.ndarray, bool]:
    """Every solution with nonzero tensions at p by a full solve, as rows z = (x, q, lambda)
    in the reduced frame, and whether the set is complete."""
    robot = reduced_robot(m, p)
    result = solve_taut(robot, method=method, seed=seed, threads=threads)
    s = result.solutions
    z = np.hstack([s.position, s.quaternion, s.tensions / robot.lengths])
    return z, bool(result.complete)


def complete_solution_set(
    m: int, p: npt.ArrayLike, method: str, seed: int, threads: int | None = None
) -> np.ndarray | None:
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
    return np.asarray(d / (1.0 + np.maximum(np.linalg.norm(u, axis=-1), np.linalg.norm(v, axis=-1))))


def pose_distance_matrix(u: np.ndarray, v: np.ndarray, relative: bool = True) -> np.ndarray:
    """pose_distance between every row of u and every row of v, (len(u), len(v)), from Gram
    matrices: one product instead of a difference per pair. The squared distances carry an
    error of ~1e-16 |u|^2, far below the thresholds they are compared with (1e-6, 1e-4).
    With `relative` False, the distances themselves (q ~ -q still)."""
    nu, nv = np.sum(np.abs(u) ** 2, axis=1), np.sum(np.abs(v) ** 2, axis=1)

    # einsum rather than BLAS: OpenBLAS threads on matrices this small cost more than the
    # products, up to ten times more on a busy machine
    def gram(a: np.ndarray, b: np.ndarray) -> np.ndarray:  # Re(a b^H), in real arithmetic
        return np.asarray(np.einsum("ik,jk->ij", np.hstack([a.real, a.imag]), np.hstack([b.real, b.imag])))

    position, quaternion = gram(u[:, :3], v[:, :3]), gram(u[:, 3:7], v[:, 3:7])
    rest = gram(u[:, 7:], v[:, 7:]) if u.shape[1] > 7 else 0.0
    total = nu[:, None] + nv[None, :]
    near = np.minimum(total - 2 * (position + quaternion + rest), total - 2 * (position - quaternion + rest))
    distance = np.asarray(np.sqrt(np.maximum(near, 0.0)))
    if not relative:
        return distance
    return np.asarray(distance / (1.0 + np.maximum(np.sqrt(nu)[:, None], np.sqrt(nv)[None, :])))


def all_distinct(z: np.ndarray) -> bool:
    # poses only: near a singular wrench matrix the tensions are huge and would make two
    # distinct poses look relatively close
    d = pose_distance_matrix(z[:, :POSE], z[:, :POSE])
    np.fill_diagonal(d, np.inf)
    return bool(np.all(d > SAME))


def real_mask(z: np.ndarray) -> np.ndarray:
    size = 1.0 + np.abs(z).max(axis=1)
    return np.asarray(np.all(np.abs(z.imag) <= 1e-8 * size[:, None], axis=1))


def conjugate_pairs(z: np.ndarray, real: np.ndarray) -> list[tuple[int, int]] | None:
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
        if not np.isfinite(row[b]) or row[b] > 1e-4:  # loose: huge solutions (|z| ~ 1e4) pair up only to ~1e-6
            return None
        pairs.append((int(complex_[a]), int(complex_[b])))
        used[[a, b]] = True
    return pairs
