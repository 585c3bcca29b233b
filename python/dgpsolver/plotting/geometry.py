"""What the pictures compute from a pose: rotation matrices from unit quaternions, orientation
angles, the platform anchors in the fixed frame, and a cube framing every point drawn."""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

if TYPE_CHECKING:
    from ..robot import Robot


def rotations(quaternions: np.ndarray) -> np.ndarray:
    """(K, 3, 3) rotation matrices of (K, 4) quaternions (q0 scalar first; normalised here,
    so that a quaternion rounded in a file still gives a rotation)."""
    q = np.asarray(quaternions, dtype=np.float64).reshape(-1, 4)
    q = q / np.linalg.norm(q, axis=1, keepdims=True)
    q0, q1, q2, q3 = q.T
    return np.stack(
        [
            np.stack([1 - 2 * (q2 * q2 + q3 * q3), 2 * (q1 * q2 - q0 * q3), 2 * (q1 * q3 + q0 * q2)], axis=-1),
            np.stack([2 * (q1 * q2 + q0 * q3), 1 - 2 * (q1 * q1 + q3 * q3), 2 * (q2 * q3 - q0 * q1)], axis=-1),
            np.stack([2 * (q1 * q3 - q0 * q2), 2 * (q2 * q3 + q0 * q1), 1 - 2 * (q1 * q1 + q2 * q2)], axis=-1),
        ],
        axis=1,
    )


def orientation_angles(quaternions: np.ndarray) -> np.ndarray:
    """(K, 3) angles in degrees (roll about x, pitch about y, yaw about z) with
    R = Rz(yaw) Ry(pitch) Rx(roll), each unwrapped along the sequence so that a turn through
    +-180 degrees draws as a continuous curve."""
    r = rotations(quaternions)
    roll = np.arctan2(r[:, 2, 1], r[:, 2, 2])
    pitch = np.arcsin(np.clip(-r[:, 2, 0], -1.0, 1.0))
    yaw = np.arctan2(r[:, 1, 0], r[:, 0, 0])
    angles = np.stack([roll, pitch, yaw], axis=1)
    known = np.all(np.isfinite(angles), axis=1)  # instants without a pose (a lost track) stay NaN
    angles[known] = np.unwrap(angles[known], axis=0)
    return np.asarray(np.degrees(angles))


def anchors_at(robot: Robot, position: np.ndarray, rotation: np.ndarray) -> np.ndarray:
    """(n, 3) platform anchors B_i in the fixed frame for G at `position`."""
    return np.asarray(position + (robot.b - robot.g) @ np.asarray(rotation).T)


def polygon_order(points: np.ndarray) -> np.ndarray:
    """Indices that walk the points around their centroid in their best-fit plane (in their
    order when there is no plane: fewer than three, or an unknown pose)."""
    if len(points) < 3 or not np.all(np.isfinite(points)):
        return np.arange(len(points))
    centred = points - points.mean(axis=0)
    _, _, vt = np.linalg.svd(centred)
    u, v = centred @ vt[0], centred @ vt[1]
    return np.argsort(np.arctan2(v, u))


def cube(points: np.ndarray, margin: float = 1.05) -> tuple[np.ndarray, float]:
    """Centre and half side of a cube holding every point: equal scales on the three axes."""
    points = np.asarray(points, dtype=np.float64).reshape(-1, 3)
    points = points[np.all(np.isfinite(points), axis=1)]
    if not len(points):
        return np.zeros(3), 1.0
    centre = (points.max(axis=0) + points.min(axis=0)) / 2
    half = float((points.max(axis=0) - points.min(axis=0)).max()) / 2 * margin
    return centre, half if half > 0 else 1.0


def load_points_down(load: np.ndarray) -> bool:
    """Whether the load points mainly along +z (the thesis' frame): its pictures then turn
    the z axis over, so that the load points down the page."""
    load = np.asarray(load, dtype=np.float64)
    return bool(abs(load[2]) >= np.abs(load).max() and load[2] > 0)
