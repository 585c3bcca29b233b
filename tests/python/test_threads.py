"""The result does not depend on the number of threads, and the solve lets other threads run."""

from __future__ import annotations

import threading

import numpy as np
import pytest
from conftest import thesis_robot
from dgpsolver import solve_taut
from dgpsolver.taut.solver import _FIELDS


def assert_identical(r1, r2):
    for name in (
        "group",
        "expected",
        "found",
        "expected_zero_tension",
        "found_zero_tension",
        "complete",
        "paths_tracked",
        "rounds",
        "used_general",
    ):
        assert getattr(r1, name) == getattr(r2, name), name
    for part in ("solutions", "zero_tension"):
        for field in _FIELDS:
            a, b = getattr(getattr(r1, part), field), getattr(getattr(r2, part), field)
            # bit for bit, same order
            assert a.dtype == b.dtype and a.shape == b.shape, (part, field)
            assert a.tobytes() == b.tobytes(), (part, field)


@pytest.mark.parametrize("name", ["table_5_2", "table_4_4", "table_5_4"])
def test_one_and_two_threads_identical(thesis, name):
    robot = thesis_robot(thesis[name])
    one = solve_taut(robot, threads=1)
    two = solve_taut(robot, threads=2)
    assert_identical(one, two)
    assert_identical(one, solve_taut(robot))


def test_seed_is_used(thesis):
    robot = thesis_robot(thesis["table_5_2"])
    r1, r7 = solve_taut(robot, seed=1), solve_taut(robot, seed=7)
    assert r1.found == r7.found == 24
    # another seed takes other paths to the same set of solutions
    z1 = np.hstack([r1.solutions.position, r1.solutions.quaternion])
    z7 = np.hstack([r7.solutions.position, r7.solutions.quaternion])
    for z in z1:
        assert np.abs(z7 - z).max(axis=1).min() < 1e-9
    # real solutions come first, in the same order
    assert np.allclose(r1.solutions.real().position, r7.solutions.real().position, atol=1e-9)


def test_solve_releases_the_gil(thesis):
    robot = thesis_robot(thesis["table_5_4"])
    assert_releases_the_gil(solve_taut, robot)


def test_group_solve_releases_the_gil(thesis):
    from dgpsolver import _core

    t = thesis["table_5_4"]
    robot = dict(a=t["a"], b=t["b"], g=[0, 0, 0], load=t["load"], lengths=t["rho"])
    args = (robot, [0, 1, 2, 3, 4])
    assert_releases_the_gil(_core.solve_group_equilibria, *args)


def assert_releases_the_gil(solve, *args):
    """While `solve(*args, threads=1)` runs in a thread, this thread keeps running Python code.

    Counted in loop iterations, not timed: an engine holding the GIL would let this thread
    run only at the call's start and end (a handful of iterations), one releasing it lets it
    run throughout (hundreds of thousands), whatever the machine's load."""
    worker = threading.Thread(target=solve, args=args, kwargs={"threads": 1})
    worker.start()
    iterations = 0
    while worker.is_alive():
        iterations += 1
    worker.join()
    assert iterations > 10_000, iterations
