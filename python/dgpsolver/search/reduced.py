"""The reduced parameterisation of thesis section 4.3.1: an all-taut m-cable robot as the
vector p of (4.54), in a base frame at A_1 with z along the load and A_2 in its xz-plane, a
platform frame at B_1 with B_2 on its x-axis and B_3 in its xy-plane, lengths in units of
rho_1 (see `dgp_core::realsearch`).
"""

from __future__ import annotations

import math

import numpy as np
import numpy.typing as npt

from .. import _core
from ..robot import Robot


def parameter_count(m: int) -> int:
    """Length of the reduced parameter vector (4.54) of an m-cable robot."""
    return int(_core.realsearch_parameter_count(m))


def reduced_robot(m: int, p: npt.ArrayLike) -> Robot:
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


def thesis_frame(m: int, p: npt.ArrayLike) -> Robot:
    """The robot of p in the frame of thesis section 3.1: platform frame at G (G = 0),
    base frame with z along the load; lengths in units of rho_1, load magnitude 1."""
    r = reduced_robot(m, p)
    return Robot(a=r.a, b=r.b - r.g, g=[0.0, 0.0, 0.0], load=r.load, lengths=r.lengths)
