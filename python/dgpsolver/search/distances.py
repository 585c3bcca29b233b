"""The distances of thesis section 2.3 on the pose part of the solutions: S_h (2.25) of a
complex solution, D_rs (2.26) between two real ones, their gradients with respect to the
parameters, (2.34) and (2.36), from the sensitivities, and the real pairs of a solution set.
"""

from __future__ import annotations

import math

import numpy as np

from .solutions import POSE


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
    return np.asarray(d @ (jr[:POSE].real - _aligned(zr, zs, js[:POSE].real)))


def imaginary_gradient(z: np.ndarray, j: np.ndarray, smooth: bool = False) -> np.ndarray:
    """Gradient of S_h: sgn(Im X_h)^T Im(J_h) of (2.34). With `smooth`, of the squared
    norm |Im X_h|^2 / 2 instead, which has no kink where a component of Im X_h vanishes."""
    weights = z[:POSE].imag if smooth else np.sign(z[:POSE].imag)
    return np.asarray(weights @ j[:POSE].imag)


def smooth_distance(z: np.ndarray) -> float:
    return float(np.sum(z[:POSE].imag ** 2) / 2)


def real_pairs(
    z: np.ndarray, real: np.ndarray, exclude: tuple[int, ...] = ()
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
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


def real_separation(z: np.ndarray, real: np.ndarray) -> float:
    """D (2.26) of the closest pair of real solutions (infinite with fewer than two)."""
    dist = real_pairs(z, real)[3]
    return float(np.min(dist)) if len(dist) else math.inf
