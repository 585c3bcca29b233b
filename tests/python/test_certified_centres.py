"""The reported solutions are the certified boxes' centres, and the boxes are per coordinate:
each reported solution of a near-singular robot lies in its own box, checked against an
independent 80-digit Newton's method on the equations in the user's units.

The robot is the 5-cable record (examples/best_5_cables.txt, whose two real roots 5.5e-5
apart have condition numbers about 1e21) scaled so that its mean cable length is 1 and
rounded to a grid on which every scaling the engine applies (the mean length, the centroid
of the base anchors, the squared lengths) is exact: the robot the certificates are about is
then exactly the one written here, and Newton's method on it finds the certified roots."""

from __future__ import annotations

import mpmath as mp
import numpy as np
import pytest
from conftest import EXAMPLES, exact_rotation
from dgpsolver import Robot, read_config, solve_taut

GRID = 2.0**-24


def dyadic_record() -> Robot:
    r = read_config(EXAMPLES / "best_5_cables.txt").robot
    scale = 1.0 / float(np.mean(r.lengths))
    lengths = np.round(r.lengths * scale / GRID) * GRID
    lengths[-1] = 5.0 - float(np.sum(lengths[:-1]))  # mean exactly 1 (every term on the grid)
    # base anchors on a grid of 5 GRID: their centroid (a sum divided by 5) is exact
    a = np.round(r.a * scale / (5 * GRID)) * (5 * GRID)
    b = np.round(r.b * scale / GRID) * GRID
    robot = Robot(a=a, b=b, g=[0.0, 0.0, 0.0], load=[0.0, 0.0, 1.0], lengths=lengths)
    assert float(np.mean(robot.lengths)) == 1.0 and robot.force_unit == 1.0
    return robot


def cross(u, v):
    return [u[1] * v[2] - u[2] * v[1], u[2] * v[0] - u[0] * v[2], u[0] * v[1] - u[1] * v[0]]


def equations(robot: Robot, v):
    """Unit quaternion, cable lengths, force balance, moment balance about G (b relative to G)."""
    x, q, tau = v[0:3], v[3:7], v[7:]
    rot = exact_rotation(q)
    f = [sum(c * c for c in q) - 1]
    force = [mp.mpf(c) for c in robot.load]
    moment = [mp.mpf(0)] * 3
    for i in range(len(tau)):
        arm = [sum(rot[r, c] * mp.mpf(robot.b[i][c]) for c in range(3)) for r in range(3)]
        d = [mp.mpf(robot.a[i][k]) - x[k] - arm[k] for k in range(3)]
        rho = mp.mpf(robot.lengths[i])
        f.append(sum(c * c for c in d) - rho * rho)
        pull = [tau[i] / rho * c for c in d]
        force = [force[k] + pull[k] for k in range(3)]
        moment = [m + c for m, c in zip(moment, cross(arm, pull))]
    return f + force + moment


def newton(robot: Robot, start: list[float], steps: int = 8) -> list:
    v = [mp.mpf(c) for c in start]
    h = mp.mpf(10) ** -45
    for _ in range(steps):
        f = equations(robot, v)
        jac = mp.matrix(len(v), len(v))
        for c in range(len(v)):
            w = list(v)
            w[c] += h
            g = equations(robot, w)
            for r in range(len(v)):
                jac[r, c] = (g[r] - f[r]) / h
        step = mp.lu_solve(jac, mp.matrix([-c for c in f]))
        v = [v[k] + step[k] for k in range(len(v))]
    return v


def test_each_reported_solution_of_a_near_singular_robot_lies_in_its_own_box():
    robot = dyadic_record()
    result = solve_taut(robot)
    assert result.proven_complete, result.verdict
    real = result.solutions.real()
    # the test is about the second tier's refined centres: some roots must need it
    assert np.max(real.condition) > 1e12
    ulp = 4 * np.finfo(float).eps  # the conversion of the centre to the user's units rounds
    mp.mp.dps = 80
    inside = []
    for k in range(len(real)):
        reported = [*real.position[k], *real.quaternion[k], *real.tensions[k]]
        refined = newton(robot, reported)
        assert max(abs(c) for c in equations(robot, refined)) < mp.mpf(10) ** -60
        if float(refined[3]) * real.quaternion[k][0] < 0:  # q and -q are one pose
            refined[3:7] = [-c for c in refined[3:7]]
        gap = np.array([float(abs(refined[c] - mp.mpf(reported[c]))) for c in range(len(reported))])
        size = np.abs(reported)
        radii = np.array(
            [real.position_radius[k]] * 3 + [real.orientation_radius[k]] * 4 + [real.tension_radius[k]] * 5
        )
        inside.append(bool(np.all(gap <= radii + ulp * size)))
        assert inside[-1], (k, real.condition[k], gap, radii)
    assert all(inside) and len(inside) == len(real)


def test_the_boxes_are_per_coordinate():
    # next to tensions of 1e5 the box of a position stays at most 1e-8 of the position's size
    robot = read_config(EXAMPLES / "best_5_cables.txt").robot
    real = solve_taut(robot).solutions.real()
    big = np.max(np.abs(real.tensions), axis=1) > 1e4
    assert np.any(big)
    position_size = 1 + np.max(np.abs(real.position[big]), axis=1)
    assert np.all(real.position_radius[big] <= 1e-8 * position_size)
    # tau_i = lambda_i rho_i: the box of lambda_i is 1e-8 of 1 + |lambda_i|
    assert np.all(real.tension_radius <= 1e-8 * (np.max(robot.lengths) + np.max(np.abs(real.tensions), axis=1)) * 1.001)


if __name__ == "__main__":  # pragma: no cover
    pytest.main([__file__, "-q"])
